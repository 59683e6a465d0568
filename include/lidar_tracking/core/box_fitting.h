/**
 * @file box_fitting.h
 * @brief Oriented boxes around clusters and size-based classification.
 */
#pragma once

#include <Eigen/Core>

#include <string>
#include <vector>

#include "lidar_tracking/core/clustering.h"
#include "lidar_tracking/core/ground_grid.h"
#include "lidar_tracking/object_class.h"
#include "lidar_tracking/point_types.h"

namespace lidar_tracking
{
/// An oriented box fitted to one cluster.
struct FittedBox
{
  Eigen::Vector3f center = Eigen::Vector3f::Zero();      ///< box centre
  Eigen::Vector3f dimensions = Eigen::Vector3f::Zero();  ///< length (along yaw), width, height
  float yaw = 0.0f;                                      ///< heading, in (-pi/2, pi/2] (180 deg ambiguous)
  Eigen::Vector3f centroid = Eigen::Vector3f::Zero();    ///< mean of the points
  std::vector<Eigen::Vector2f> footprint;                ///< convex hull in x-y, counter-clockwise
  float min_z = 0.0f;                                    ///< box bottom: the lowest point, or the local ground (standOnGround)
  float lowest_z = 0.0f;                                 ///< the lowest point
  bool ground_far = false;  ///< min_z is ground found only by standOnGround's wider fallback search
  /// The box's top: its highest point.
  float top() const { return min_z + dimensions.z(); }
  /// Height of the points themselves (highest minus lowest), whatever the box's bottom.
  float pointsHeight() const { return top() - lowest_z; }
  uint32_t num_points = 0;
  /// Extent along the box's length of the points in its lowest base_band metres, over the
  /// length: about 1 for a car (its body spans it just above the wheels), small for a tree whose
  /// trunk is all that reaches down below a canopy slice. 1 when not computed.
  float base_fraction = 1.0f;
  /// Share of the points higher than kHighBand above the lowest point: most of a car's, few of
  /// a flat strip of ground left in the cloud with a pole's points at one end. 1 when not computed.
  float high_fraction = 1.0f;
};

/// Height band above a box's lowest point that FittedBox::base_fraction looks at (m).
constexpr float kBaseBand = 0.8f;
/// Height above a box's lowest point over which FittedBox::high_fraction counts points (m).
constexpr float kHighBand = 0.3f;

/**
 * @brief Search-based rectangle fitting on the bird's-eye points: of the headings in
 * [0, 90) deg (step `angle_step_deg`) the one whose rectangle hugs the points best (the
 * closeness criterion: points near two perpendicular edges, as an L-shaped view of a car is)
 * wins; the box spans the points' extent along that heading, z from min to max.
 */
FittedBox fitBox(const Cloud& cloud, const std::vector<int>& indices, float angle_step_deg = 1.0f);

namespace detail
{
/**
 * @brief Convex hull (Andrew's monotone chain), counter-clockwise from the lowest-x point,
 * strict vertices only. With @p drop_interior, points that cannot be vertices are dropped before
 * the sort: those well inside the polygon of the extreme points in eight directions
 * (Akl-Toussaint), then, quickhull-style, those well inside triangles of hull vertices; the
 * hull is the same. Without it, the plain chain over every point.
 */
std::vector<Eigen::Vector2f> convexHull(std::vector<Eigen::Vector2f> pts, bool drop_interior = true);

/// fitBox() of a cluster whose hull is known to lie within the union of two hulls (two
/// fragments being joined): the hull comes from their vertices instead of every point.
FittedBox fitBoxWithHulls(const Cloud& cloud, const std::vector<int>& indices, const std::vector<Eigen::Vector2f>& hull_a,
                          const std::vector<Eigen::Vector2f>& hull_b, float angle_step_deg);

/// Closeness scores of @p headings headings (a multiple of 16; cosines and sines given): at each,
/// the rectangle spans the extent points ex, ey along the heading and its normal, and each
/// point x, y scores 1 / max(distance to the nearest edge, 0.05 m).
void closenessScores(const float* ex, const float* ey, std::size_t n_extent, const float* x, const float* y,
                     std::size_t n, const float* cos, const float* sin, std::size_t headings, float* score);

/// Extents of points along a box's axes (cosine c, sine s of its heading): of all of them, of those
/// below base_top (the base), and how many lie above high.
struct AxisExtents
{
  float lo[2], hi[2], base_lo[2], base_hi[2];
  std::size_t high;
};

/// axisExtents of the points x, y, z [0, n): along (c, s) and (-s, c), each point's coordinate
/// rounded as c * x + s * y and -s * x + c * y are.
AxisExtents axisExtents(const float* x, const float* y, const float* z, std::size_t n, float c, float s, float base_top,
                        float high);

/// Maxima over the points x, y [0, n) of x, x + y, y, y - x and of their negatives, into best[8],
/// and the index of the first point reaching each maximum, into first[8].
void extremeScores(const float* x, const float* y, std::size_t n, float* best, int32_t* first);

/// Per point of x, y [0, n) (arrays padded to a multiple of 8): -1 unless it lies inside every
/// edge k of a convex polygon, nx[k] * (x - ox) + ny[k] * (y - oy) > off[k] (normals inwards).
void outsidePolygon(const float* x, const float* y, std::size_t n, float ox, float oy, const float* nx, const float* ny,
                    const float* off, int m, int32_t* outside);
}  // namespace detail

/// Size bounds of one class; a box fits when each dimension lies within its bounds.
struct ClassBounds
{
  float min_length, max_length, min_width, max_width, min_height, max_height;
  bool fits(const Eigen::Vector3f& d) const
  {
    return d.x() >= min_length && d.x() <= max_length && d.y() >= min_width && d.y() <= max_width &&
           d.z() >= min_height && d.z() <= max_height;
  }
};

struct ClassifierConfig
{
  // Defaults from typical road-user sizes; length >= width always holds for fitted boxes.
  /// A car's points are at most 2.1 m tall (a taller van is a truck by size); clutter of a
  /// car's footprint and 2.2-2.4 m height (a booth, a tree's trunk and canopy) was a car with
  /// 2.4 m. A truck from 4.5 m long: a 5.3 m van seen a little short (4.5-5 m) was unknown
  /// with 5 m.
  ClassBounds car{ 2.0f, 6.0f, 1.0f, 2.6f, 0.9f, 2.1f };
  ClassBounds truck{ 4.5f, 12.0f, 1.9f, 3.0f, 1.8f, 4.5f };
  ClassBounds bus{ 9.0f, 20.0f, 2.2f, 3.2f, 2.5f, 4.5f };
  /// A cyclist is often seen only in part (rider and rear wheel): 0.9 m is enough length.
  ClassBounds cyclist{ 0.9f, 2.3f, 0.3f, 1.2f, 1.0f, 2.2f };
  /// A person's footprint is at least about shoulder depth (0.3 m) along its longer side (thinner
  /// clusters are poles and posts) and at most a long stride (0.9 m).
  ClassBounds pedestrian{ 0.3f, 0.9f, 0.1f, 1.2f, 0.9f, 2.2f };
  bool keep_unknown = true;  ///< publish clusters that fit no class as CLASS_UNKNOWN
  /// Fragment joining also joins two unknown fragments whose joined box is no larger than the
  /// largest car (it stays unknown unless it then fits a class): a far parked car seen side-on
  /// through its windows breaks into slivers that fit no class alone or together.
  bool join_unknown_fragments = true;
  /// Two such unknown fragments, each at least this long (m), also join when their joined box has
  /// a pedestrian's or cyclist's size, and it stays unknown (0 = off). A far parked car's end is
  /// its face and, over the trunk, the line of its roof 1-1.5 m behind, or its face and a sliver
  /// of its side: two thin pieces 0.8-1.5 m long, a cyclist's size together. A person's pieces
  /// are shorter (a pedestrian is at most 0.9 m long whole).
  float fragment_pair_min_length = 0.8f;
  /// Two unknown fragments of which the farther is seen behind the nearer (wholly beyond it in
  /// range, at least half of its bearing interval inside the nearer's) also join across a gap
  /// of up to this much (m; 2.0 took the hilly street's parked-car split 0.065 -> 0.050): the
  /// space between them lies in the nearer's shadow, so the gap says nothing of whether they are
  /// one object (a parked car's trunk and, behind its dark rear window, its roof). The joined box
  /// must still be no larger than the largest car. 0 = off.
  float merge_gap_shadow = 2.0f;
  /// The shadow gap grows with range: at most max(merge_gap_shadow, this times the nearer
  /// fragment's range), m per m. 0 = merge_gap_shadow at any range.
  float merge_gap_shadow_range_factor = 0.07f;
  /// With the shadow join on, a pedestrian- or cyclist-sized fragment at least this far off
  /// (its nearest corner, m) that lies wholly behind an unknown fragment, within the shadow gap
  /// and at least half inside its bearings, joins as an unknown fragment would, and keeps its
  /// class when it joins nothing: a far car seen end-on shows its face, then (over the hood the
  /// beams miss) its windshield, a cyclist's size alone, then its roof. 0 = off.
  float shadowed_person_min_range = 25.0f;
  /// With shadowed_person_min_range on, such a piece that far off seen in front of a roof line
  /// (one ring's returns off a far car's roof: a strip at most 0.15 m high and 0.3 m wide, its top
  /// within 0.3 m of the piece's, wholly beyond it and within its bearings) takes part as an
  /// unknown fragment too: a far car seen end-on, its face or windshield a cyclist's size, the
  /// rings over its roof 1.5-2 m apart.
  bool person_before_roof_line = true;
  /// A hedge, a fence or a wall seen behind parked cars, trees and poles breaks into pieces along
  /// its line. Two thin pieces (at most line_join_max_width wide, at least twice as long and 1 m;
  /// a person-sized piece only with a line of another class 3 m long) on one line (axes within 8
  /// deg, the shorter's centre within 0.5 m of the longer's axis, plus 0.05 m a metre along it
  /// when neither is of a person's size, tops within 0.4 m + 0.15 per metre between their centres,
  /// or the tops of their facing ends within 0.4 m + 0.15 per metre between those ends plus 2 m:
  /// a hedge along a climb, its box's top its uphill end's) join
  /// when the gap between them is at most line_join_max_gap (m) and hidden behind other boxes
  /// off the line, as seen from the sensor; the joined box is classified again and must still be
  /// thin and no person. 0 = off.
  float line_join_max_gap = 8.0f;
  float line_join_max_width = 1.5f;
  /// A line piece of no class longer than the largest car (car.max_length) and at least four
  /// times as long as it is wide may be up to this wide (m; at most line_join_max_width = no
  /// wider than the others): on a slope, the ground points at a hedge's foot that the ground
  /// stage leaves tilt its box by 10 deg or more, 1.7 m wide for a 0.9 m hedge. No car-sized box
  /// is such a piece, nor a car's box lengthened by a fragment of the next car.
  float line_join_long_max_width = 2.5f;
  /// With line joins on, a stub (a piece of no class or a person's, no side longer than
  /// line_join_max_width and too short for a line piece: a hedge's end face seen along it, a
  /// stretch seen between two occluders) joins a line piece of no class the same way; never
  /// another stub, nor a car's side (an end face of the car parked behind it would lengthen it).
  bool line_join_stubs = true;
  /// A vehicle's end cut off by an occluder's shadow (a post or a tree trunk between the sensor
  /// and the car): the end is a box of its own, often of a person's size, beside the vehicle's
  /// box. A piece of no vehicle class, at most kHiddenEndMaxLength (2.5 m) long and no fragment
  /// that absorb_margin would give the vehicle, that lies within a car's or truck's box's width
  /// (plus 0.3 m) beyond one of its ends, its top at most 0.2 m above the vehicle's (a person's
  /// size: also at most 0.2 m below; an unknown piece may be a bonnet), joins it when the gap between them
  /// along its axis is at most this (m) and hidden from the sensor by nearer boxes off the axis
  /// (as for line joins) and the joined box is a car or truck, or within the vehicle envelope (a
  /// van: taller than a car, narrower than a truck; it keeps the class). 0 = off.
  float hidden_end_max_gap = 1.5f;
  /// A car, truck or bus needs a base_fraction of at least this (0 = no test): a tree seen
  /// through its trunk and the underside of its canopy has a car's size but no base.
  float vehicle_min_base_fraction = 0.3f;
  /// Boxes at least this long need no base (m; 0 = every vehicle box needs one): a bus or a
  /// truck behind a row of parked cars shows only its upper body, and no tree is that long.
  float vehicle_base_max_length = 8.0f;
  /// A car, truck or bus needs points spanning at least this height (m): a box standing on the
  /// ground (standOnGround) is as tall as a car even when all it shows is a flat patch of roof
  /// seen over an occluder, which says nothing of where the car is.
  float vehicle_min_points_height = 0.25f;
  /// A vehicle box needs this share of its points higher than kHighBand (0.3 m) above its lowest
  /// point (FittedBox::high_fraction; 0 = off): far off on a hill, rows of ground left in the
  /// cloud and a pole's few points at one end of them have a car's box, height and base.
  float vehicle_min_high_fraction = 0.3f;
  /// A pedestrian or cyclist box needs its points to span at least this height (m): standing on
  /// the ground, a car's window pillar (0.4 m of points under its roof) has a person's size.
  float person_min_points_height = 0.7f;
  /// People standing closer together than the clustering tolerance form one cluster, too long
  /// for a pedestrian: it is cut between two heads whose height profile between them dips at
  /// least this much (m) below the lower head, when every part is a pedestrian (0 = off).
  float person_group_min_dip = 0.25f;
  /// Beyond the range where the clustering's range-adaptive threshold exceeds its tolerance, a
  /// vehicle 0.5-1 m from a tree, a hedge or a bollard is one cluster with it, too large for
  /// any class. With split_merged_vehicles, an unknown cluster larger than a car (longer,
  /// wider or taller) but no longer than the longest bus, of split_min_points to
  /// split_max_points points, beyond that range, is clustered again with split_clustering's
  /// fixed tolerance (its range_factor ignored, its scan-line join kept), and the split is kept
  /// when one part is a car, truck or bus by its own box. The clustering nodelet copies its own
  /// ClusterConfig into split_clustering. On by default since the twenty-sixth session: vehicle
  /// MOTA on the simulator's bags up to +0.024, about 0.8 ms a KITTI sweep (README).
  bool split_merged_vehicles = true;
  int split_min_points = 40, split_max_points = 3000;
  ClusterConfig split_clustering;
  /// A pedestrian box whose highest points lie within this angle (deg) of the sweep's highest
  /// elevation above the sensor (the cloud's origin), its top beam, is cut off by the field of
  /// view and becomes unknown: at close range a tree trunk or a pole seen up to the top beam has
  /// a person's size. Only when at least 100 returns in 4 or more 5-deg sectors around the
  /// sensor lie on that beam (structure, not one tall person's head in the open). 0 = off.
  float person_fov_margin_deg = 0.2f;
  /// A car close to the sensor and higher up (uphill of it) rises above the top beam: its
  /// points stop at that beam and its box is lower than a car's min_height, 0.5-0.9 m for a
  /// 4 x 1.8 m car. With top_cut_as_car an unknown box whose points reach the top beam (the
  /// same test, margin and support as person_fov_margin_deg) and that would be a car were it
  /// min_height tall becomes a car (its box keeps the height it has: the real one is unknown).
  /// Off too when person_fov_margin_deg is 0 (no top-beam test).
  bool top_cut_as_car = true;
  /// The same for a bus: an unknown box whose points reach the top beam and that would be a bus
  /// at the bus's min height becomes one. A bus passing 16 m from a sensor 1.7 m up shows 2.4 of
  /// its 3.1 m (the top beam 2 deg up): 12.5 m long, it was too long for a truck and too low for
  /// a bus, unknown for 14 sweeps. (Not for trucks: a row of parked cars uphill, 6-11 m long and
  /// 1-1.7 m tall, would be a truck at the truck's min height.)
  bool top_cut_as_bus = true;
  int top_cut_min_points = 200;  ///< top_cut_as_car: the box has at least this many points
  /// A vehicle seen end-on shows only its rear or front: a box as wide as a car (1.4 m up to the
  /// car's max width) but at most end_face_max_depth deep, no taller than end_face_max_height,
  /// whose points span at least a car's min_height (a face, not a roof line over the ground),
  /// with a vehicle base, whose long side faces the sensor (within 30 deg of square to the ray
  /// from the cloud's origin). With end_face_as_car such a box becomes a car whose heading is
  /// along the ray, end_face_length long: the visible face stays where it is and the box
  /// extends away from the sensor (a typical car's length; the rest of the car is hidden).
  bool end_face_as_car = true;
  float end_face_max_depth = 0.8f;
  float end_face_max_height = 1.6f;
  float end_face_length = 4.0f;
  /// A face taller than end_face_max_height (up to the car's max height: an SUV's or a van's
  /// rear) is still a car's end face when its points within 0.25 m of its top cover at least
  /// this share of its width, counting no gap wider than 0.4 m between neighbours along it: a
  /// car's roof edge runs across its whole face, a cyclist's rider or two people's heads cover
  /// a small part. Applies to end_face_as_car and stepped_end_max_depth. 0 = off.
  float end_face_flat_top_fraction = 0.7f;
  /// From end_face_far_range (m, from the cloud's origin; 0 = never) an end face needs only
  /// end_face_far_min_points_height of points (instead of a car's min height) and a base
  /// fraction of end_face_far_min_base_fraction (instead of vehicle_min_base_fraction): 30 m out
  /// a car's 1.4 m face is crossed by three or four rings (its points span 0.7-0.8 m), and in a
  /// parked row the car in front hides the lower part of the next one's face.
  float end_face_far_range = 30.0f;
  float end_face_far_min_points_height = 0.7f;
  float end_face_far_min_base_fraction = 0.1f;
  /// A truck, bus or van seen end-on shows only its rear or front, a face too tall for a car: an
  /// unknown box of a truck's width (truck.min_width to truck.max_width) across, at most
  /// end_face_max_depth deep, truck_face_min_height up to truck.max_height tall, whose points
  /// span at least a truck's min_height, with a vehicle base, its long side facing the sensor
  /// (within 30 deg of square to the ray). Such a box becomes a truck along the ray,
  /// truck_face_length long, extending away from the sensor as end_face_as_car does. 0 = off.
  float truck_face_length = 8.0f;
  float truck_face_min_height = 2.5f;
  /// A car with a pole, a sign post or a tree trunk beside it, closer than the clustering
  /// tolerance, is one cluster too tall for a car. When the points of such an unknown box (at
  /// most a car's max length + 1 m long) higher than a car's max height above its bottom lie
  /// within this width of each other along both of the box's axes (m), the points under them
  /// are split off and the rest becomes its own box, kept when it is a car, truck or bus by
  /// size (or an end face or a grazing side). 0 = off.
  float pole_split_max_width = 0.5f;
  /// split_merged_vehicles also splits a cluster no longer than a car into a pole (a part
  /// pole_split_max_width wide, at least 1 m tall, its top 0.5 m above the rest's) and pieces no
  /// taller than a car: a far car's low face and the tree trunk beside it, joined by the
  /// range-adaptive threshold.
  bool split_pole_from_piece = true;
  /// A car seen end-on a little way off shows its rear face and, over the trunk, its rear window
  /// and roof, two unknown fragments joined into a box deeper than end_face_max_depth. Such a
  /// joined box, a car's width across the ray and at most this deep along it (m), whose farther
  /// part stands higher than the nearer, becomes a car along the ray as end_face_as_car makes
  /// one (end_face_max_height, end_face_length). 0 = off.
  float stepped_end_max_depth = 2.0f;
  /// stepped_end_max_depth for one unknown cluster too (farther off, the trunk's gap is within
  /// the clustering's range-adaptive tolerance): its points within 0.5 m of its nearest along the
  /// ray are the face, the rest the roof.
  bool stepped_end_one_cluster = true;
  /// A car ahead of or behind the sensor, beside its line of sight, shows its near side at a
  /// grazing angle and a sliver of its end: a box grazing_side_min_length to a car's max length
  /// long but thinner than a car's min width, of a car's height, whose points span at least
  /// 0.8 m with a vehicle base, whose long side lies within 30 deg of the ray from the cloud's
  /// origin, within grazing_side_max_range of it. With grazing_side_as_car such a box becomes a
  /// car grazing_side_width wide: the seen side stays and the box extends away from the ray.
  /// A wall or a fence seen along the ray 30-50 m out has that shape too (and its visible end
  /// slides with the ego: a false moving car), which the tracker's off-road check removes where a
  /// drivable-area map is given (25 m was the limit before that check).
  bool grazing_side_as_car = true;
  float grazing_side_max_range = 80.0f;
  float grazing_side_min_length = 3.0f;
  float grazing_side_width = 1.8f;
  /// Unknown fragments of at most absorb_max_points points and absorb_max_extent metres whose
  /// centre is within absorb_margin of a vehicle box (heights overlapping) join that vehicle's
  /// cluster; its box stays as fitted. 0 = off.
  float absorb_margin = 1.0f;
  int absorb_max_points = 40;
  float absorb_max_extent = 1.0f;
  /// Beyond this range (of the nearest point of a box's bounding rectangle) every box that is no such fragment
  /// itself and no pedestrian takes them: a far parked car comes as a cyclist-sized or unknown
  /// piece with slivers of its edges and corners beside it. (A pedestrian does not: in a group,
  /// the next person cut to a sliver would join it.) 0 = vehicles (and lines) only.
  float absorb_far_min_range = 20.0f;
  /// The margin grows with the target box's range: max(absorb_margin, this * range). 0 = fixed.
  float absorb_margin_range_factor = 0.08f;
  /// Beyond absorb_margin of a vehicle, and for the far boxes of the other classes, only
  /// fragments at most this wide join (m): the slivers of a car's edges are a column or two of
  /// points; a person cut to a fragment is wider.
  float absorb_far_max_width = 0.15f;
  /// With absorb_margin on, an unknown piece of any size whose footprint lies wholly inside a car,
  /// truck or bus box (grown by 0.2 m), heights overlapping, joins its cluster too, the box
  /// staying: a car's far side or roof cut off from its near side, inside the car box the end-face
  /// or grazing-side rules made of the near one.
  bool absorb_inside = true;
  /// With a ground grid (detectObjects), a box's bottom is the local ground: the median ground
  /// height of the grid cells within this distance of its footprint (m).
  float ground_search_radius = 2.0f;
  /// When no grid cell lies within ground_search_radius (the ground behind a parked car or under
  /// a far tree is hidden), the wider search that finds the box's ground instead (m; 0 = none).
  float ground_fallback_radius = 6.0f;
};

/**
 * @brief Extends @p box down to the local ground when @p ground knows it within @p radius of the
 * box's footprint and it lies below the box's lowest point: the height is then measured from the
 * ground the object stands on (min_z, centre and height change; the footprint does not). A box
 * without ground near it keeps its points' z extent. When no cell lies within @p radius at all, the
 * search is repeated within @p fallback_radius (when larger). True when the box changed.
 */
bool standOnGround(FittedBox& box, const GroundHeightGrid& ground, float radius, float fallback_radius = 0.0f);

/// The class whose bounds the box fits (most specific first), or kClassUnknown; and a confidence.
uint8_t classify(const FittedBox& box, const ClassifierConfig& cfg, float& confidence);
}  // namespace lidar_tracking

namespace lidar_tracking
{
/// One cluster's box and class.
struct ClassifiedBox
{
  FittedBox box;
  uint8_t label = kClassUnknown;
  float confidence = 0.0f;
};

/**
 * @brief Fits and classifies a box per cluster, then joins fragments: two clusters whose
 * footprints (convex hulls) are within @p merge_gap m of each other and whose height ranges
 * overlap are merged when neither is a pedestrian or cyclist, at most one is already a vehicle,
 * and the merged box fits a vehicle class (car, truck, bus), or (join_unknown_fragments) both are
 * unknown and the merged box is no larger than the largest car and fits no person class (unless
 * both are at least cfg.fragment_pair_min_length long: then it stays unknown). Pairs are tried
 * closest first.
 * A car seen through sparse rings breaks up into roof, trunk and side slabs more than the
 * clustering tolerance apart; this puts it back together. @p clusters is updated (merged
 * clusters concatenated, in order of their smallest point index) and @p out holds one entry per
 * resulting cluster. merge_gap <= 0 disables the merging. With @p merge_gap_range_factor > 0 the gap
 * grows with range as the clustering threshold does: max(merge_gap, factor * range of the nearer
 * box's nearest corner), since a far car's slabs lie farther apart. Two unknown fragments, one
 * wholly beyond the other and within its bearings (in its shadow), may also join across
 * cfg.merge_gap_shadow (growing with range by cfg.merge_gap_shadow_range_factor) when both are
 * still unknown and the result is no larger than a car; a far person-sized fragment behind an
 * unknown one, or in front of a roof line, takes part as an unknown (cfg.shadowed_person_min_range,
 * cfg.person_before_roof_line). Then
 * thin pieces of one line (a hedge, fence or wall cut by what stands in front of it) join across
 * a gap hidden from the sensor (cfg.line_join_max_gap). With @p ground (the ground
 * stage's grid of the same sweep, same frame) every box stands on the local ground before it is
 * classified (standOnGround, within cfg.ground_search_radius); without it, heights are the
 * points' z extent.
 */
void detectObjects(const Cloud& cloud, Clusters& clusters, const ClassifierConfig& cfg, float angle_step_deg,
                   float merge_gap, std::vector<ClassifiedBox>& out, float merge_gap_range_factor = 0.0f,
                   const GroundHeightGrid* ground = nullptr);
}  // namespace lidar_tracking

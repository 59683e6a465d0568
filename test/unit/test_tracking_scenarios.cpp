/**
 * @file test_tracking_scenarios.cpp
 * @brief Scripted detection sequences through MultiObjectTracker: life cycle, ids, crossing
 *        targets, occlusion, static object, heading flip, partial view, time handling.
 */
#include "lidar_tracking/tracking/multi_object_tracker.h"

#include <gtest/gtest.h>

#include <set>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>

using namespace lidar_tracking;

namespace
{
constexpr double kDt = 0.1;

Detection car(double x, double y, double yaw, double l = 4.5, double w = 1.8)
{
  Detection d;
  d.center = Eigen::Vector3d(x, y, 0.8);
  d.dimensions = Eigen::Vector3d(l, w, 1.5);
  d.yaw = yaw;
  d.label = kClassCar;
  d.confidence = 0.9f;
  d.num_points = 200;
  return d;
}

/// A tracker with @p cfg that has seen a car parked 30 m ahead and 5 m beside @p sensor for
/// @p sweeps sweeps; @p k is then the next sweep's index.
MultiObjectTracker trackParkedCar(const TrackerConfig& cfg, int sweeps, const Eigen::Vector3d& sensor, int& k)
{
  MultiObjectTracker trk(cfg);
  for (k = 0; k < sweeps; ++k)
    trk.update(k * kDt, { car(30, 5, 0) }, sensor);
  return trk;
}

/// Two cars crossing; returns true when both keep one id each from confirmation to the end.
void runCrossing(double angle_b, double lateral_offset, unsigned seed)
{
  MultiObjectTracker trk;
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, 0.1);
  const double v = 10.0;
  const Eigen::Vector2d da(1, 0), db(std::cos(angle_b), std::sin(angle_b));
  // Both reach the crossing point (offset by lateral_offset) at t = 3 s.
  std::map<int, uint32_t> id_of;  // target -> id
  for (int k = 0; k <= 60; ++k)
  {
    const double t = k * kDt;
    const Eigen::Vector2d pa = (t - 3.0) * v * da;
    const Eigen::Vector2d pb = Eigen::Vector2d(0, lateral_offset) + (t - 3.0) * v * db;
    std::vector<Detection> dets = {car(pa.x() + n(rng), pa.y() + n(rng), 0.0),
                                   car(pb.x() + n(rng), pb.y() + n(rng), angle_b)};
    const auto out = trk.update(100.0 + t, dets);
    for (const auto& o : out)
    {
      const int target = (o.center.head<2>() - pa).norm() < (o.center.head<2>() - pb).norm() ? 0 : 1;
      // Away from the crossing the nearest target is unambiguous; there the id must not change.
      if ((pa - pb).norm() < 3.0)
        continue;
      if (!id_of.count(target))
        id_of[target] = o.id;
      EXPECT_EQ(id_of[target], o.id) << "target " << target << " t " << t << " seed " << seed << " angle " << angle_b;
    }
  }
  EXPECT_EQ(id_of.size(), 2u);
  EXPECT_NE(id_of[0], id_of[1]);
}
}  // namespace

TEST(TrackerScenario, ConfirmedAfterConfirmHits)
{
  MultiObjectTracker trk;
  for (int k = 0; k < 5; ++k)
  {
    EXPECT_TRUE(trk.update(k * kDt, {car(10 + k, 0, 0)}).empty()) << k;
    EXPECT_EQ(trk.numTracks(), 1u);
  }
  const auto out = trk.update(5 * kDt, {car(15, 0, 0)});
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].id, 1u);
  EXPECT_EQ(out[0].state, kTrackConfirmed);
  EXPECT_EQ(out[0].hits, 6u);
  EXPECT_EQ(out[0].label, kClassCar);
  EXPECT_NEAR(out[0].age, 0.5, 1e-9);
}

TEST(TrackerScenario, CarOnTheDrivableAreaIsConfirmedSooner)
{
  // Every detection a car on a drivable-area map: confirmed at map_confirm_hits (3). Without
  // the map flag, or when its first detection was off the map, at confirm_hits (6); with
  // map_confirm_hits 0 (off) at confirm_hits too. (map_alone_hits off here: the next test.)
  auto hitsToConfirm = [](bool on_map_first, bool on_map_later, int map_hits = 3) {
    TrackerConfig cfg;
    cfg.map_confirm_hits = map_hits;
    cfg.map_alone_hits = 0;
    MultiObjectTracker trk(cfg);
    for (int k = 0; k < 10; ++k)
    {
      Detection d = car(10 + k, 0, 0);
      d.on_drivable_area = k == 0 ? on_map_first : on_map_later;
      const auto out = trk.update(k * kDt, { d });
      if (!out.empty())
        return static_cast<int>(out[0].hits);
    }
    return -1;
  };
  EXPECT_EQ(hitsToConfirm(true, true), 3);
  EXPECT_EQ(hitsToConfirm(false, false), 6);
  EXPECT_EQ(hitsToConfirm(false, true), 6);
  EXPECT_EQ(hitsToConfirm(true, false), 6);
  EXPECT_EQ(hitsToConfirm(true, true, 0), 6);
  EXPECT_EQ(hitsToConfirm(true, true, TrackerConfig().map_confirm_hits), 3);  // the default
}

TEST(TrackerScenario, ACarAloneOnTheDrivableAreaIsConfirmedAtItsSecondHit)
{
  // A car on the map with no other track near it is confirmed at map_alone_hits (2). Next to a
  // tracked car (a second box on the same car: a view that split, a shifted box), or seen with
  // fewer than map_alone_min_points points in a detection (three people crossing far out,
  // one car box for two sweeps), it waits for map_confirm_hits (3); off the map, for
  // confirm_hits (6).
  const auto hitsToConfirm = [](const Detection& probe, const std::vector<Detection>& others, int alone_hits = 2) {
    TrackerConfig cfg;
    cfg.map_alone_hits = alone_hits;
    MultiObjectTracker trk(cfg);
    int k = 0;
    for (; k < 10 && !others.empty(); ++k)  // the others' tracks first, confirmed
      trk.update(k * kDt, others);
    for (int hit = 0; hit < 10; ++hit, ++k)
    {
      std::vector<Detection> dets = others;
      dets.push_back(probe);
      for (const TrackOutput& o : trk.update(k * kDt, dets))
        if ((o.center.head<2>() - probe.center.head<2>()).norm() < 0.5)
          return static_cast<int>(o.hits);
    }
    return -1;
  };
  const auto onMap = [](Detection d, uint32_t points = 200) {
    d.on_drivable_area = true;
    d.num_points = points;
    return d;
  };
  const TrackerConfig defaults;
  EXPECT_EQ(defaults.map_alone_hits, 2);
  EXPECT_EQ(hitsToConfirm(onMap(car(30, 2, 0)), {}), 2);
  EXPECT_EQ(hitsToConfirm(onMap(car(30, 2, 0)), {}, 0), 3);  // off
  EXPECT_EQ(hitsToConfirm(car(30, 2, 0), {}), 6);           // no map
  // Points: at the minimum and one short of it.
  const auto min_points = static_cast<uint32_t>(defaults.map_alone_min_points);
  EXPECT_EQ(hitsToConfirm(onMap(car(30, 2, 0), min_points), {}), 2);
  EXPECT_EQ(hitsToConfirm(onMap(car(30, 2, 0), min_points - 1), {}), 3);
  // A tracked car (4.5 x 1.8 m, like the probe) centred 5.5 m from the probe: the two boxes'
  // half diagonals (2.42 m each) plus map_alone_margin (1 m) reach that far; 8 m away they do not.
  EXPECT_EQ(hitsToConfirm(onMap(car(30, 2, 0)), { onMap(car(35.5, 2, 0)) }), 3);
  EXPECT_EQ(hitsToConfirm(onMap(car(30, 2, 0)), { onMap(car(38, 2, 0)) }), 2);
  // A car alone whose two boxes lie 1.4 m apart: 14 m/s by them, too fast for map_alone_max_speed
  // (3 m/s): it waits for map_confirm_hits. (Driving on at that speed it is confirmed then.)
  const auto hitsWhileMoving = [](double step, double max_speed) {
    TrackerConfig cfg;
    cfg.map_alone_max_speed = max_speed;
    MultiObjectTracker trk(cfg);
    for (int k = 0; k < 10; ++k)
    {
      Detection d = car(30 + step * k, 2, 0);
      d.on_drivable_area = true;
      const auto out = trk.update(k * kDt, { d });
      if (!out.empty())
        return static_cast<int>(out[0].hits);
    }
    return -1;
  };
  EXPECT_DOUBLE_EQ(defaults.map_alone_max_speed, 3.0);
  EXPECT_EQ(hitsWhileMoving(1.4, 3.0), 3);
  EXPECT_EQ(hitsWhileMoving(1.4, 0.0), 2);   // off
  EXPECT_EQ(hitsWhileMoving(0.05, 3.0), 2);  // a still car's boxes
}

TEST(TrackerScenario, AStillTentativeCarOnTheDrivableAreaSurvivesScatteredMisses)
{
  // A far parked car on the drivable area is a car box in scattered sweeps, a face or a sliver
  // between them. Its tentative track lives through map_tentative_max_misses - 1 (2) misses in a
  // row and is confirmed at its 3rd hit (map_confirm_hits; map_alone_hits off here); at the 3rd
  // miss in a row it goes. Off the map, or with the rule off, it goes at its first miss
  // (tentative_max_misses) and the next box starts a new track.
  enum Seen { kHit, kMiss };
  const auto run = [](const std::vector<Seen>& seq, bool on_map, int rule, std::set<uint32_t>* ids) {
    TrackerConfig cfg;
    cfg.map_alone_hits = 0;
    cfg.map_tentative_max_misses = rule;
    cfg.publish_tentative = true;
    MultiObjectTracker trk(cfg);
    int confirmed_at = -1;
    for (std::size_t k = 0; k < seq.size(); ++k)
    {
      Detection d = car(40, 3, 0);
      d.on_drivable_area = on_map;
      std::vector<Detection> dets;
      if (seq[k] == kHit)
        dets.push_back(d);
      for (const TrackOutput& o : trk.update(static_cast<double>(k) * kDt, dets))
      {
        ids->insert(o.id);
        if (o.state != kTrackTentative && confirmed_at < 0)
          confirmed_at = static_cast<int>(k);
      }
    }
    return confirmed_at;
  };
  const std::vector<Seen> scattered = { kHit, kMiss, kMiss, kHit, kMiss, kHit, kHit };
  std::set<uint32_t> ids;
  EXPECT_EQ(run(scattered, true, 3, &ids), 5);  // the 3rd hit
  EXPECT_EQ(ids.size(), 1u);
  ids.clear();
  EXPECT_EQ(run(scattered, true, 0, &ids), -1);  // off: every box a new track, none reaches 3 hits
  EXPECT_EQ(ids.size(), 3u);
  ids.clear();
  EXPECT_EQ(run(scattered, false, 3, &ids), -1);  // no map
  ids.clear();
  EXPECT_EQ(run({ kHit, kHit, kMiss, kMiss, kMiss, kHit }, true, 3, &ids), -1);  // 3 misses in a row
  EXPECT_EQ(ids.size(), 2u);
  EXPECT_EQ(TrackerConfig().map_tentative_max_misses, 3);  // the default

  // A second car box on a confirmed parked car, 1.5 m off (too far for a still track's gate),
  // centred inside the car's box: its tentative track goes at its first miss, as any
  // tentative track does.
  const Eigen::Vector3d sensor(0, 0, 1.7);
  MultiObjectTracker trk;
  int k = 0;
  for (; k < 10; ++k)
  {
    Detection d = car(20, 0, 0);
    d.on_drivable_area = true;
    trk.update(k * kDt, { d }, sensor);
  }
  ASSERT_EQ(trk.numTracks(), 1u);
  Detection shifted = car(21.5, 0.4, 0);
  shifted.on_drivable_area = true;
  trk.update(k++ * kDt, { shifted }, sensor);
  ASSERT_EQ(trk.numTracks(), 2u);  // the car's track coasts, the box starts a tentative one
  Detection whole = car(20, 0, 0);
  whole.on_drivable_area = true;
  trk.update(k++ * kDt, { whole }, sensor);
  EXPECT_EQ(trk.numTracks(), 1u);
}

TEST(TrackerScenario, ACarBoxOverlappingATrackedCarGetsNoMapRules)
{
  // A car drives at 10 m/s on the drivable area, tracked. For three sweeps its rear is joined
  // with a parked van's face beside it into one crosswise car box (4.6 x 1.0 m across the lane),
  // centred 1.8 m behind and 2 m beside the car's centre, overlapping the car's box, and stays
  // there (the van's face); the car's own box is missing. The crosswise box's track would be confirmed at map_confirm_hits (3);
  // born on a box overlapping a confirmed vehicle's by more than map_birth_overlap_depth it waits
  // for confirm_hits (6) and dies at its first miss. Off (negative), it is confirmed at its 3rd hit.
  const auto crosswiseState = [](double depth, bool* alive) {
    TrackerConfig cfg;
    cfg.map_birth_overlap_depth = depth;
    cfg.publish_tentative = true;
    MultiObjectTracker trk(cfg);
    const auto onMap = [](Detection d) {
      d.on_drivable_area = true;
      return d;
    };
    int k = 0;
    for (; k < 10; ++k)
      trk.update(k * kDt, { onMap(car(10.0 * k * kDt, 0, 0)) });
    int state = -1;
    uint32_t cross_id = 0;
    const Detection cross = onMap(car(10.0 * k * kDt - 1.8, -2.0, M_PI_2, 4.6, 1.0));
    for (int n = 0; n < 3; ++n, ++k)
    {
      const auto out = trk.update(k * kDt, { cross });
      EXPECT_EQ(out.size(), 2u);  // the car's track coasts; the box has its own
      for (const TrackOutput& o : out)
        if (std::abs(o.center.y() + 2.0) < 0.5)
          state = o.state, cross_id = o.id;
    }
    const auto out = trk.update(k * kDt, { onMap(car(10.0 * k * kDt, 0, 0)) });
    *alive = std::any_of(out.begin(), out.end(), [&](const TrackOutput& o) { return o.id == cross_id; });
    return state;
  };
  EXPECT_DOUBLE_EQ(TrackerConfig().map_birth_overlap_depth, 0.3);
  bool alive = true;
  EXPECT_EQ(crosswiseState(0.3, &alive), kTrackTentative);
  EXPECT_FALSE(alive);
  EXPECT_EQ(crosswiseState(-1.0, &alive), kTrackConfirmed);
  EXPECT_TRUE(alive);
  // Overlap by more than 1.5 m along every axis: not this box (0.95 m along the car's length).
  EXPECT_EQ(crosswiseState(1.5, &alive), kTrackConfirmed);
}

TEST(TrackingTypes, BoxesOverlapBySeparatingAxes)
{
  const Eigen::Vector2d o(0, 0);
  // Two 4 x 2 boxes side by side: 1.9 m apart centre to centre overlap by 0.1 m, 2.1 m do not.
  EXPECT_TRUE(boxesOverlap(o, 0, 4, 2, Eigen::Vector2d(0, 1.9), 0, 4, 2));
  EXPECT_FALSE(boxesOverlap(o, 0, 4, 2, Eigen::Vector2d(0, 2.1), 0, 4, 2));
  EXPECT_FALSE(boxesOverlap(o, 0, 4, 2, Eigen::Vector2d(0, 1.9), 0, 4, 2, 0.2));  // by less than 0.2
  // A 2 x 2 box turned 45 deg, a corner pointing at the first box's end (x = 2): the corner
  // reaches 1.414 m from its centre, so centred at x = 3.5 it stops short, at 3.3 it reaches in.
  EXPECT_FALSE(boxesOverlap(o, 0, 4, 2, Eigen::Vector2d(3.5, 0), M_PI_4, 2, 2));
  EXPECT_TRUE(boxesOverlap(o, 0, 4, 2, Eigen::Vector2d(3.3, 0), M_PI_4, 2, 2));
  // Crossing boxes (a plus sign) overlap; the test is symmetric.
  EXPECT_TRUE(boxesOverlap(o, 0, 6, 1, o, M_PI_2, 6, 1, 0.5));
  EXPECT_EQ(boxesOverlap(o, 0.3, 4, 2, Eigen::Vector2d(2.5, 1.5), -0.4, 3, 1),
            boxesOverlap(Eigen::Vector2d(2.5, 1.5), -0.4, 3, 1, o, 0.3, 4, 2));
}

TEST(TrackerScenario, AParkedVanIsConfirmedAtMapConfirmHits)
{
  // A parked van is a truck by size (5.5 x 2.0 x 2.2 m). A still truck track on the drivable
  // area whose boxes keep one length (within map_van_length_tolerance, 0.3 m, of the first) and
  // are at most map_van_max_length (6.5 m) long is confirmed at map_confirm_hits (3); two parked
  // cars seen as one box, whose length changes with the view, or a longer box, or the rule off,
  // or off the map, wait for confirm_hits (6).
  const auto hitsToConfirm = [](const std::vector<double>& lengths, bool on_map, double max_length = 6.5) {
    TrackerConfig cfg;
    cfg.map_van_max_length = max_length;
    MultiObjectTracker trk(cfg);
    for (std::size_t k = 0; k < lengths.size(); ++k)
    {
      Detection d = car(25, -4, 0, lengths[k], 2.0);
      d.dimensions.z() = 2.2;
      d.label = kClassTruck;
      d.on_drivable_area = on_map;
      const auto out = trk.update(static_cast<double>(k) * kDt, { d });
      if (!out.empty())
        return static_cast<int>(out[0].hits);
    }
    return -1;
  };
  const std::vector<double> steady(10, 5.5);
  EXPECT_EQ(hitsToConfirm(steady, true), 3);
  EXPECT_EQ(hitsToConfirm({ 5.5, 5.7, 5.3, 5.5, 5.5, 5.5, 5.5 }, true), 3);
  EXPECT_EQ(hitsToConfirm({ 5.5, 5.5, 6.2, 5.5, 5.5, 5.5, 5.5 }, true), 6);  // its length jumped
  EXPECT_EQ(hitsToConfirm(std::vector<double>(10, 6.8), true), 6);           // too long for a van
  EXPECT_EQ(hitsToConfirm(steady, false), 6);                               // no map
  EXPECT_EQ(hitsToConfirm(steady, true, 0.0), 6);                           // off
  EXPECT_DOUBLE_EQ(TrackerConfig().map_van_max_length, 6.5);                // the default
}

TEST(TrackerScenario, AStillCarTakesItsBoxMergedWithAPole)
{
  // A parked car's track (4.5 x 1.8 m, 30 m ahead and 5 m beside the sensor); then, for ten
  // sweeps, the car's cluster joined with a pole beside its near corner: a 5.3 x 2.4 m
  // truck-sized box reaching 0.75 m nearer and 0.6 m farther out, too far off for a still
  // track's gate. With still_merged_views the box, larger than the car's and holding its centre
  // and no other track's, is a view of the car: its track keeps its id and position and is the
  // only one. Without it the car's track coasts and the box starts a second, truck track.
  const Eigen::Vector3d sensor(0, 0, 1.7);
  const auto run = [&](bool rule, uint32_t* id, Eigen::Vector2d* position) {
    TrackerConfig cfg;
    cfg.still_merged_views = rule;
    int k = 0;
    MultiObjectTracker trk = trackParkedCar(cfg, 10, sensor, k);
    *id = trk.tracks()[0].id();
    std::size_t most = 0;
    for (int g = 0; g < 10; ++g, ++k)
    {
      Detection merged = car(29.625, 4.7, 0, 5.25, 2.4);
      merged.dimensions.z() = 2.4;
      merged.label = kClassTruck;
      most = std::max(most, trk.update(k * kDt, { merged }, sensor).size());
    }
    *position = trk.tracks()[0].filter().position();
    EXPECT_EQ(trk.tracks()[0].id(), *id);
    return std::max(most, trk.numTracks());
  };
  uint32_t id = 0;
  Eigen::Vector2d p;
  EXPECT_EQ(run(true, &id, &p), 1u);
  EXPECT_LT((p - Eigen::Vector2d(30, 5)).norm(), 0.1);
  EXPECT_EQ(run(false, &id, &p), 2u);
  EXPECT_TRUE(TrackerConfig().still_merged_views);  // the default

  // A box holding two parked cars' centres (the pair seen as one, off both gates) is neither's
  // view: both cars' tracks coast, and the box starts a tentative track of its own.
  for (const bool rule : { true, false })
  {
    TrackerConfig cfg;
    cfg.still_merged_views = rule;
    MultiObjectTracker trk(cfg);
    int k = 0;
    for (; k < 10; ++k)
      trk.update(k * kDt, { car(30, 5, 0), car(35.5, 5, 0) }, sensor);
    ASSERT_EQ(trk.numTracks(), 2u);
    Detection pair = car(32.4, 4.6, 0, 10.0, 2.4);
    pair.label = kClassTruck;
    trk.update(k * kDt, { pair }, sensor);
    EXPECT_EQ(trk.numTracks(), 3u) << rule;
    for (const Track& t : trk.tracks())
      if (t.state() != kTrackTentative)
      {
        EXPECT_EQ(t.state(), kTrackCoasting) << rule;
      }
  }
}

TEST(TrackerScenario, TwoStillTracksOnOneCarBecomeOne)
{
  // One parked car tracked twice: a second track born on a box 1.2 m off the first (outside a
  // still track's gate), both confirmed, then both fed boxes of the same car. Their boxes hold
  // each other's centre, which two parked cars' boxes cannot: the track seen less often goes.
  // Two cars parked nose to tail 5 m apart keep both tracks; so do two tracks with the rule off.
  const auto run = [](double second_x, bool rule) {
    TrackerConfig cfg;
    cfg.merge_still_duplicates = rule;
    cfg.still_merged_views = false;
    MultiObjectTracker trk(cfg);
    int k = 0;
    for (; k < 12; ++k)
      trk.update(k * kDt, { car(30, 5, 0) });
    for (int g = 0; g < 8; ++g, ++k)  // the second track, confirmed on its own boxes
      trk.update(k * kDt, { car(30, 5, 0), car(second_x, 5, 0) });
    std::set<uint32_t> ids;
    for (int g = 0; g < 3; ++g, ++k)
      for (const TrackOutput& o : trk.update(k * kDt, { car(30, 5, 0), car(second_x, 5, 0) }))
        ids.insert(o.id);
    return ids;
  };
  const auto merged = run(31.2, true);
  ASSERT_EQ(merged.size(), 1u);
  EXPECT_EQ(*merged.begin(), 1u);  // the first, seen more often, keeps its id
  EXPECT_EQ(run(31.2, false).size(), 2u);
  EXPECT_EQ(run(35.0, true).size(), 2u);
  EXPECT_TRUE(TrackerConfig().merge_still_duplicates);  // the default
}

TEST(TrackerScenario, ACarTrackDoesNotStretchOverTwoParkedCars)
{
  // A parked car 30 m ahead, 5 m beside the sensor; then its box joins the car parked behind it
  // into one 8.8 m box that shares the car's near end. The car's track stays a car's size
  // (car_max_length 6 m) and its centre within a metre of the car's; with no limit the box
  // stretches over both cars and its centre moves 2 m back.
  const Eigen::Vector3d sensor(0, 0, 1.7);
  const auto run = [&](double max_length) {
    TrackerConfig cfg;
    cfg.car_max_length = max_length;
    cfg.still_merged_views = false;
    int k = 0;
    MultiObjectTracker trk = trackParkedCar(cfg, 10, sensor, k);
    for (int g = 0; g < 10; ++g, ++k)
      trk.update(k * kDt, { car(27.75 + 4.4, 5, 0, 8.8, 1.8) }, sensor);
    EXPECT_EQ(trk.numTracks(), 1u);
    const Track& t = trk.tracks()[0];
    EXPECT_EQ(t.label(), kClassCar);
    return std::make_pair(t.dimensions().x(), (t.filter().position() - Eigen::Vector2d(30, 5)).norm());
  };
  const auto capped = run(6.0), free = run(0.0);
  EXPECT_LE(capped.first, 6.0 + 1e-9);
  EXPECT_LT(capped.second, 1.0);
  EXPECT_GT(free.first, 8.0);
  EXPECT_GT(free.second, 1.8);
  EXPECT_DOUBLE_EQ(TrackerConfig().car_max_length, 6.0);  // the default
  EXPECT_DOUBLE_EQ(TrackerConfig().car_max_width, 2.6);
}

TEST(TrackerScenario, MovingTruckOnTheDrivableAreaIsConfirmedSooner)
{
  // A truck on the drivable area is confirmed at map_confirm_hits only once it has moved
  // map_confirm_moving_travel from where it was born: at 10 m/s, 1 m by its 3rd hit. A still
  // one (two parked cars seen as one 9 m box look the same) waits for confirm_hits, and so does
  // a track whose detections were a car and then a truck.
  auto hitsToConfirm = [](double speed, double travel, bool first_a_car = false) {
    TrackerConfig cfg;
    cfg.map_confirm_moving_travel = travel;
    MultiObjectTracker trk(cfg);
    for (int k = 0; k < 10; ++k)
    {
      Detection d = car(10 + speed * k * kDt, 0, 0, 9.0, 2.5);
      d.dimensions.z() = 3.0;
      d.label = first_a_car && k == 0 ? kClassCar : kClassTruck;
      d.on_drivable_area = true;
      const auto out = trk.update(k * kDt, { d });
      if (!out.empty())
        return static_cast<int>(out[0].hits);
    }
    return -1;
  };
  EXPECT_EQ(hitsToConfirm(10.0, 1.0), 3);
  EXPECT_EQ(hitsToConfirm(0.0, 1.0), 6);
  EXPECT_EQ(hitsToConfirm(10.0, 0.0), 6);  // off
  EXPECT_EQ(hitsToConfirm(10.0, 1.0, true), 6);
  EXPECT_EQ(hitsToConfirm(10.0, TrackerConfig().map_confirm_moving_travel), 3);  // the default
}

TEST(TrackerScenario, AnApproachingBusWhoseBoxGrowsIsConfirmedSooner)
{
  // A bus drives towards the sensor at 6 m/s, coming into view front first: its box's near end
  // moves 0.6 m a sweep while the box grows 1.2 m a sweep behind it, so the box's centre stands
  // still. Its sensor-nearest corner has moved 1.2 m by the 3rd hit: confirmed then. Without the
  // sensor position (no near corner) only the centre counts, and it waits for confirm_hits.
  auto hitsToConfirm = [](bool with_sensor) {
    MultiObjectTracker trk{ TrackerConfig() };
    const Eigen::Vector3d sensor(0, 0, 1.73);
    for (int k = 0; k < 10; ++k)
    {
      const double near = 50.0 - 0.6 * k, length = std::min(4.0 + 1.2 * k, 11.0);
      Detection d = car(near + 0.5 * length, 1.75, 0, length, 2.5);
      d.dimensions.z() = 3.0;
      d.label = kClassTruck;
      d.on_drivable_area = true;
      const auto out = with_sensor ? trk.update(k * kDt, { d }, sensor) : trk.update(k * kDt, { d });
      if (!out.empty())
        return static_cast<int>(out[0].hits);
    }
    return -1;
  };
  EXPECT_EQ(hitsToConfirm(true), 3);
  EXPECT_EQ(hitsToConfirm(false), 6);
}

TEST(TrackerScenario, AMovingBusOnTheMapSurvivesAMissBeforeItIsConfirmed)
{
  // A bus 50 m out drives at 6 m/s towards the sensor: a bus box in sweeps 0 and 1, none in
  // sweep 2 (its side alone, a line of no class), a bus box again from sweep 3. Its tentative
  // track, already moving, lives through the miss (map_moving_tentative_max_misses 2) and is
  // confirmed at its 3rd hit (sweep 3, 1.8 m from its birth) under its first id; with the rule
  // off it dies at the miss and a new track is confirmed two sweeps later. Two parked cars seen
  // as one still 9 m "truck" get no such extra life.
  struct Result
  {
    int first_confirmed_sweep = -1;
    uint32_t id = 0;
  };
  auto run = [](int max_misses, double speed) {
    TrackerConfig cfg;
    cfg.map_moving_tentative_max_misses = max_misses;
    MultiObjectTracker trk(cfg);
    const Eigen::Vector3d sensor(0, 0, 1.73);
    Result r;
    for (int k = 0; k < 12; ++k)
    {
      std::vector<Detection> dets;
      if (k != 2)
      {
        Detection d = car(56.0 - speed * k * kDt, 1.75, 0, speed > 0 ? 12.0 : 9.0, 2.5);
        d.dimensions.z() = 3.2;
        d.label = speed > 0 ? kClassBus : kClassTruck;
        d.on_drivable_area = true;
        dets.push_back(d);
      }
      const auto out = trk.update(k * kDt, dets, sensor);
      if (!out.empty() && r.first_confirmed_sweep < 0)
        r = Result{ k, out[0].id };
    }
    return r;
  };
  const Result on = run(2, 6.0), off = run(0, 6.0), still = run(2, 0.0);
  EXPECT_EQ(on.first_confirmed_sweep, 3);
  EXPECT_EQ(on.id, 1u);
  EXPECT_EQ(off.first_confirmed_sweep, 5);
  EXPECT_EQ(off.id, 2u);
  EXPECT_EQ(still.first_confirmed_sweep, 8);
  EXPECT_EQ(still.id, 2u);
  EXPECT_EQ(TrackerConfig().map_moving_tentative_max_misses, 2);  // the default
}

// A parked car whose box centre wanders 0.15 m back and forth along its axis (its views change):
// the filter reports up to a few tenths of a m/s. With stationary_max_travel 2 m the still track,
// never 2 m from where it was born, reports zero velocity; a car driving at 5 m/s still
// reports its speed.
TEST(TrackerScenario, AStationaryTrackReportsZeroVelocity)
{
  auto speeds = [](double max_travel) {
    TrackerConfig cfg;
    cfg.stationary_max_travel = max_travel;
    MultiObjectTracker trk(cfg);
    double parked = 0, moving = 0;
    for (int k = 0; k < 60; ++k)
    {
      const double wander = 0.15 * std::sin(0.2 * k);
      for (const auto& o : trk.update(k * kDt, { car(20 + wander, -6, 0), car(5 + 5.0 * k * kDt, 3, 0) }))
        if (o.center.y() < 0)
          parked = k > 20 ? std::max(parked, o.velocity.head<2>().norm()) : 0.0;  // the worst, once settled
        else
          moving = o.velocity.head<2>().norm();
    }
    return std::make_pair(parked, moving);
  };
  const auto off = speeds(0.0), on = speeds(2.0);
  EXPECT_GT(off.first, 0.02);
  EXPECT_EQ(on.first, 0.0);
  EXPECT_NEAR(on.second, 5.0, 0.3);
  EXPECT_NEAR(off.second, on.second, 1e-9);
}

TEST(TrackerScenario, PublishTentativeAndTentativeDiesAtFirstMiss)
{
  TrackerConfig cfg;
  cfg.publish_tentative = true;
  MultiObjectTracker trk(cfg);
  auto out = trk.update(0.0, {car(10, 0, 0)});
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].state, kTrackTentative);
  out = trk.update(0.1, {});
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(trk.numTracks(), 0u);
}

TEST(TrackerScenario, CrossingTargetsKeepIds)
{
  for (unsigned seed = 1; seed <= 10; ++seed)
  {
    runCrossing(M_PI / 2, 0.0, seed);   // perpendicular, through the same point
    runCrossing(0.35, 0.0, seed);       // shallow 20 degree crossing
    runCrossing(M_PI, 2.0, seed);       // oncoming, passing 2 m apart
  }
}

TEST(TrackerScenario, OcclusionShorterThanMaxMissesKeepsId)
{
  MultiObjectTracker trk;
  const TrackerConfig cfg = trk.config();
  int k = 0;
  for (; k < 20; ++k)
    trk.update(k * kDt, {car(10 * k * kDt, 5, 0)});
  // max_misses - 1 sweeps without a detection: coasting prediction.
  for (int g = 0; g < cfg.max_misses - 1; ++g, ++k)
  {
    const auto out = trk.update(k * kDt, {});
    ASSERT_EQ(out.size(), 1u);
    EXPECT_EQ(out[0].state, kTrackCoasting);
    EXPECT_EQ(out[0].consecutive_misses, static_cast<uint32_t>(g + 1));
    EXPECT_NEAR(out[0].center.x(), 10 * k * kDt, 0.2);  // predicted along the motion
  }
  const auto out = trk.update(k * kDt, {car(10 * k * kDt, 5, 0)});
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].id, 1u);
  EXPECT_EQ(out[0].state, kTrackConfirmed);
  EXPECT_EQ(out[0].consecutive_misses, 0u);
}

TEST(TrackerScenario, DeletedAfterMaxMisses)
{
  // Deleted from the live tracks (and the output) at the max_misses-th miss. With the lost-track
  // memory off (lost_max_age, lost_moving_max_age 0) the object coming back is a new track with
  // a new id; with it on, LostMovingVehicleIsRevivedAtItsPrediction covers the comeback.
  for (const bool memory : { true, false })
  {
    TrackerConfig cfg;
    if (!memory)
      cfg.lost_max_age = cfg.lost_moving_max_age = 0.0;
    MultiObjectTracker trk(cfg);
    int k = 0;
    for (; k < 20; ++k)
      trk.update(k * kDt, {car(10 * k * kDt, 5, 0)});
    for (int g = 0; g < cfg.max_misses; ++g, ++k)
      trk.update(k * kDt, {});
    EXPECT_EQ(trk.numTracks(), 0u);
    EXPECT_TRUE(trk.update(k * kDt, {}).empty());
    ++k;
    if (memory)
      continue;
    trk.update(k * kDt, {car(10 * k * kDt, 5, 0)});
    ASSERT_EQ(trk.numTracks(), 1u);
    EXPECT_EQ(trk.tracks()[0].id(), 2u);
  }
}

TEST(TrackerScenario, StillTrackCoastsLongerThanAMovingOne)
{
  // A parked car and a moving car, both hidden for max_misses .. still_max_misses - 1 sweeps:
  // the parked one keeps its id, the moving one is deleted at max_misses.
  MultiObjectTracker trk;
  const TrackerConfig cfg = trk.config();
  ASSERT_GT(cfg.still_max_misses, cfg.max_misses);
  int k = 0;
  for (; k < 30; ++k)
    trk.update(k * kDt, {car(20, -8, 0), car(10 * k * kDt, 5, 0)});
  uint32_t parked_id = 0;
  for (const auto& t : trk.tracks())
    if (t.filter().velocity().norm() < cfg.still_speed)
      parked_id = t.id();
  ASSERT_NE(parked_id, 0u);
  for (int g = 0; g < cfg.still_max_misses - 1; ++g, ++k)
  {
    const auto out = trk.update(k * kDt, {});
    EXPECT_EQ(out.size(), g + 1 < cfg.max_misses ? 2u : 1u) << "miss " << g + 1;
  }
  const auto out = trk.update(k * kDt, {car(20, -8, 0)});
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].id, parked_id);
  EXPECT_EQ(out[0].state, kTrackConfirmed);
  EXPECT_LT(Eigen::Vector2d(out[0].velocity.x(), out[0].velocity.y()).norm(), 0.2);
}

namespace
{
struct SpeedStats
{
  double rms = 0, p95 = 0, max = 0;
};

/// A parked car seen for 20 s: centre noise 0.15 m, heading noise 0.1 rad with pi flips, box
/// length / width noise size_std; speed statistics after 3 s over 10 seeds.
SpeedStats parkedCar(MotionModel model, double size_std)
{
  TrackerConfig cfg;
  cfg.model = model;
  std::vector<double> speeds;
  for (unsigned seed = 0; seed < 10; ++seed)
  {
    std::mt19937 rng(seed);
    std::normal_distribution<double> n(0.0, 1.0);
    MultiObjectTracker trk(cfg);
    for (int k = 0; k < 200; ++k)
    {
      const Detection d = car(15 + 0.15 * n(rng), -4 + 0.15 * n(rng),
                              1.0 + 0.1 * n(rng) + (k % 3 ? 0 : M_PI), 4.5 + size_std * n(rng),
                              1.8 + 0.5 * size_std * n(rng));
      const auto out = trk.update(k * kDt, {d}, Eigen::Vector3d(0, 0, 1.7));
      if (k * kDt >= 3.0)
        for (const auto& o : out)
          speeds.push_back(o.velocity.norm());
    }
  }
  std::sort(speeds.begin(), speeds.end());
  SpeedStats s;
  for (double v : speeds)
    s.rms += v * v;
  s.rms = std::sqrt(s.rms / speeds.size());
  s.p95 = speeds[speeds.size() * 95 / 100];
  s.max = speeds.back();
  return s;
}
}  // namespace

TEST(TrackerScenario, StaticObjectWithNoiseIsStill)
{
  const SpeedStats clean = parkedCar(TrackerConfig{}.model, 0.0);
  const SpeedStats sized = parkedCar(TrackerConfig{}.model, 0.3);
  const SpeedStats ctrv = parkedCar(MotionModel::CTRV, 0.0);
  std::printf("parked car speed (m/s): default rms %.3f p95 %.3f max %.3f | with 0.3 m size noise "
              "rms %.3f p95 %.3f max %.3f | CTRV alone rms %.3f p95 %.3f max %.3f\n",
              clean.rms, clean.p95, clean.max, sized.rms, sized.p95, sized.max, ctrv.rms,
              ctrv.p95, ctrv.max);
  // Over 1700 sweeps the single worst one is a noise tail; the bulk is what a planner sees.
  EXPECT_LT(clean.rms, 0.1);
  EXPECT_LT(clean.p95, 0.1);
  EXPECT_LT(sized.rms, 0.1);
  EXPECT_LT(sized.p95, 0.2);
}

TEST(TrackerScenario, HeadingFlipsToVelocityDirection)
{
  for (MotionModel m : {MotionModel::CTRV, MotionModel::ConstantVelocity,
                        MotionModel::ConstantAcceleration})
  {
    TrackerConfig cfg;
    cfg.model = m;
    MultiObjectTracker trk(cfg);
    std::vector<TrackOutput> out;
    // Moving toward -x while the detector always says yaw = 0 (the pi-ambiguous twin).
    for (int k = 0; k < 30; ++k)
      out = trk.update(k * kDt, {car(30 - 8 * k * kDt, 2, 0.0)});
    ASSERT_EQ(out.size(), 1u);
    EXPECT_NEAR(std::abs(MotionFilter::wrapAngle(out[0].yaw)), M_PI, 0.05) << static_cast<int>(m);
    EXPECT_NEAR(out[0].velocity.x(), -8.0, 0.2) << static_cast<int>(m);
  }
}

namespace
{
/// A car at 10 m/s along +x at y = 8 seen from the origin: for the first 2 s only its near
/// (rear-right) part is visible (2.0 x 1.2 m of 4.5 x 1.8 m), then the full box. Returns the
/// largest deviation of the reported velocity from the truth while confirmed.
double partialToFullSpike(bool give_sensor, double noise, unsigned seed)
{
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  MultiObjectTracker trk;
  const Eigen::Vector3d sensor(0, 0, 1.7);
  double worst = 0;
  for (int k = 0; k < 60; ++k)
  {
    const double t = k * kDt;
    const Eigen::Vector2d c(5 + 10 * t, 8);
    const bool partial = t < 2.0;
    const double l = partial ? 2.0 : 4.5, w = partial ? 1.2 : 1.8;
    // The visible corner (rear-right, toward the sensor) is where both boxes agree.
    const Eigen::Vector2d det_c = c + Eigen::Vector2d(-(4.5 - l) / 2, -(1.8 - w) / 2);
    const Detection d = car(det_c.x() + noise * n(rng), det_c.y() + noise * n(rng),
                            0.05 * noise * n(rng), l + noise * n(rng), w + noise * n(rng));
    const auto out = give_sensor ? trk.update(t, {d}, sensor) : trk.update(t, {d});
    if (out.size() == 1 && t > 1.0)
      worst = std::max(worst, (out[0].velocity.head<2>() - Eigen::Vector2d(10, 0)).norm());
    if (t > 5.0 && out.size() == 1)
    {
      // Full size learned, centre back on the true centre.
      EXPECT_NEAR(out[0].dimensions.x(), 4.5, 0.35);
      EXPECT_NEAR(out[0].center.x(), c.x(), 0.3);
    }
  }
  return worst;
}
}  // namespace

TEST(TrackerScenario, PartialToFullViewHasNoVelocitySpike)
{
  const double with_sensor = partialToFullSpike(true, 0.0, 1);
  const double without_sensor = partialToFullSpike(false, 0.0, 1);
  double noisy = 0;
  for (unsigned s = 1; s <= 5; ++s)
    noisy = std::max(noisy, partialToFullSpike(true, 0.05, s));
  std::printf("partial->full max velocity error: sensor %.3f, no sensor %.3f, noisy %.3f m/s\n",
              with_sensor, without_sensor, noisy);
  EXPECT_LT(with_sensor, 0.1);
  EXPECT_LT(without_sensor, 0.4);
  EXPECT_LT(noisy, 0.6);
}

TEST(TrackerScenario, BackwardsStampResets)
{
  MultiObjectTracker trk;
  for (int k = 0; k < 10; ++k)
  {
    trk.update(50 + k * kDt, {car(k, 0, 0), car(k, 10, 0)});
    EXPECT_FALSE(trk.lastUpdateWasReset());
  }
  EXPECT_EQ(trk.numTracks(), 2u);
  trk.update(10.0, {car(0, 0, 0)});  // the bag looped
  EXPECT_TRUE(trk.lastUpdateWasReset());
  EXPECT_EQ(trk.lastResetReason(), ResetReason::StampBackwards);
  ASSERT_EQ(trk.numTracks(), 1u);
  EXPECT_EQ(trk.tracks()[0].id(), 3u);  // ids are never reused
  trk.update(10.1, {car(0.1, 0, 0)});
  EXPECT_FALSE(trk.lastUpdateWasReset());
  EXPECT_EQ(trk.tracks()[0].id(), 3u);
}

TEST(TrackerScenario, HugeTimeGapDropsTracks)
{
  MultiObjectTracker trk;
  for (int k = 0; k < 10; ++k)
    trk.update(k * kDt, {car(k, 0, 0)});
  // Just under max_dt: a long prediction, but the track survives and matches.
  trk.update(0.9 + 0.95, {car(18.5, 0, 0)});
  EXPECT_FALSE(trk.lastUpdateWasReset());
  ASSERT_EQ(trk.numTracks(), 1u);
  EXPECT_EQ(trk.tracks()[0].id(), 1u);
  // Above max_dt: dropped, the detection starts a new track.
  trk.update(1.85 + 5.0, {car(60, 0, 0)});
  EXPECT_TRUE(trk.lastUpdateWasReset());
  EXPECT_EQ(trk.lastResetReason(), ResetReason::TimeGap);
  ASSERT_EQ(trk.numTracks(), 1u);
  EXPECT_EQ(trk.tracks()[0].id(), 2u);
}

TEST(TrackerScenario, EqualStampDoesNotPredict)
{
  MultiObjectTracker trk;
  std::vector<TrackOutput> out;
  for (int k = 0; k < 10; ++k)
    out = trk.update(k * kDt, {car(10 * k * kDt, 0, 0)});
  ASSERT_EQ(out.size(), 1u);
  const double x_before = out[0].center.x();
  out = trk.update(0.9, {});  // same stamp again, no detection: no motion, one miss
  EXPECT_FALSE(trk.lastUpdateWasReset());
  ASSERT_EQ(out.size(), 1u);
  EXPECT_DOUBLE_EQ(out[0].center.x(), x_before);
  EXPECT_EQ(out[0].state, kTrackCoasting);
}

TEST(TrackerScenario, VehicleAndPedestrianNeverAssociate)
{
  TrackerConfig cfg;
  cfg.track_unknown = true;  // the unknown detection below must reach the association
  cfg.vehicle_partial_views = false;  // strict classes (the default's exception: next test)
  MultiObjectTracker trk(cfg);
  for (int k = 0; k < 10; ++k)
    trk.update(k * kDt, {car(10, 0, 0)});
  Detection ped = car(10.2, 0, 0, 0.6, 0.6);
  ped.label = kClassPedestrian;
  trk.update(1.0, {ped});
  ASSERT_EQ(trk.lastAssignment().matches.size(), 0u);
  EXPECT_EQ(trk.numTracks(), 2u);  // coasting car + tentative pedestrian
  // Unknown and truck are compatible with a car track.
  Detection unk = car(10, 0, 0);
  unk.label = kClassUnknown;
  trk.update(1.1, {unk});
  EXPECT_EQ(trk.lastAssignment().matches.size(), 1u);
  EXPECT_TRUE(labelsCompatible(kClassCar, kClassBus));
  EXPECT_TRUE(labelsCompatible(kClassCyclist, kClassPedestrian));
  EXPECT_FALSE(labelsCompatible(kClassTruck, kClassCyclist));
}

// A still pedestrian track on a far parked car's corner (a person by size in its first sweeps):
// when the car is then seen whole, a car box holding the pedestrian track's centre that the
// pedestrian track cannot take, that track is deleted (drop_people_in_vehicles). Off, it coasts
// on. A walking pedestrian missed inside a car box (its cluster joined with something for a
// sweep) is kept.
TEST(TrackerScenario, AStillPersonTrackInsideACarBoxIsDropped)
{
  auto run = [](bool drop, double walk) {
    SCOPED_TRACE(walk);
    TrackerConfig cfg;
    cfg.drop_people_in_vehicles = drop;
    MultiObjectTracker trk(cfg);
    Detection ped = car(31.5, 0.5, 0.0, 0.6, 0.5);
    ped.label = kClassPedestrian;
    for (int k = 0; k < 30; ++k)
    {
      ped.center.x() = 31.5 + walk * k * kDt;  // walking along its box's heading
      trk.update(k * kDt, {ped});
    }
    EXPECT_EQ(trk.numTracks(), 1u);
    EXPECT_NE(trk.tracks()[0].state(), kTrackTentative);
    EXPECT_EQ(trk.tracks()[0].isStill(TrackerConfig()), walk == 0.0);
    trk.update(3.0, {car(30.0 + walk * 3.0, 0.5, 0.0)});  // holds the person's centre, 1.5 m off its own
    std::size_t people = 0;
    for (const Track& t : trk.tracks())
      people += isPersonClass(t.label()) ? 1 : 0;
    return people;
  };
  EXPECT_EQ(run(true, 0.0), 0u);
  EXPECT_EQ(run(false, 0.0), 1u);
  EXPECT_EQ(run(true, 1.5), 1u);
}

TEST(TrackerScenario, VehicleTrackTakesItsOwnPartialViewOnly)
{
  // A parked car, then only a cyclist-sized slice of it (its rear face, 1.7 x 0.5 m, inside the
  // car's box): the car's track takes it, stays a car and does not move. The same slice 3 m
  // beside the car is somebody else: no match, a new tentative track.
  MultiObjectTracker trk;
  for (int k = 0; k < 10; ++k)
    trk.update(k * kDt, {car(10, 0, 0)});
  const Eigen::Vector3d before = trk.tracks()[0].output(0.9).center;
  Detection face = car(8.0, 0, M_PI_2, 1.7, 0.5);
  face.label = kClassCyclist;
  for (int k = 10; k < 20; ++k)
  {
    const auto out = trk.update(k * kDt, {face});
    ASSERT_EQ(trk.lastAssignment().matches.size(), 1u) << "sweep " << k;
    ASSERT_EQ(out.size(), 1u);
    EXPECT_EQ(out[0].label, kClassCar);
    EXPECT_EQ(out[0].state, kTrackConfirmed);
    EXPECT_LT((out[0].center - before).head<2>().norm(), 0.05);
  }
  Detection beside = face;
  beside.center.y() = 3.0;
  trk.update(2.0, {beside});
  EXPECT_EQ(trk.lastAssignment().matches.size(), 0u);
  EXPECT_EQ(trk.numTracks(), 2u);
}

TEST(TrackerScenario, MovingVehicleKeepsItsSizeAndHeadingThroughItsRearFace)
{
  // A car driving east at 8 m/s, then seen only by its rear face (1.7 x 0.4 m, yawed 90 deg,
  // cyclist-sized): the track follows it but keeps the car's length and heading.
  MultiObjectTracker trk;
  int k = 0;
  for (; k < 20; ++k)
    trk.update(k * kDt, {car(8 * k * kDt, 3, 0)});
  for (; k < 35; ++k)
  {
    Detection face = car(8 * k * kDt - 2.1, 3, M_PI_2, 1.7, 0.4);
    face.label = kClassCyclist;
    const auto out = trk.update(k * kDt, {face});
    ASSERT_EQ(out.size(), 1u) << "sweep " << k;
    EXPECT_EQ(out[0].label, kClassCar);
    EXPECT_NEAR(out[0].dimensions.x(), 4.5, 0.05);
    EXPECT_NEAR(std::remainder(out[0].yaw, M_PI), 0.0, 0.05);
    EXPECT_NEAR(out[0].velocity.x(), 8.0, 1.0);
  }
}

// The same car followed by the ego (the sensor 15 m behind it, 3 m to its right): seen only by
// its rear face, the track puts its box's rear end on the face, so its centre stays on the
// car's instead of sliding back toward the face (a KITTI car seen this way at 30 m was tracked
// 1.5-2 m beside and behind its centre).
TEST(TrackerScenario, RearFaceViewAnchorsTheBoxOnItsRearEnd)
{
  MultiObjectTracker trk;
  int k = 0;
  const auto sensorAt = [](int k) { return Eigen::Vector3d(8 * k * kDt - 15.0, 0, 1.7); };
  for (; k < 20; ++k)
    trk.update(k * kDt, { car(8 * k * kDt, 3, 0) }, sensorAt(k));
  double worst = 0;
  for (; k < 40; ++k)
  {
    Detection face = car(8 * k * kDt - 2.1, 3, M_PI_2, 1.7, 0.3);
    face.label = kClassCyclist;
    const auto out = trk.update(k * kDt, { face }, sensorAt(k));
    ASSERT_EQ(out.size(), 1u) << "sweep " << k;
    worst = std::max(worst, (out[0].center.head<2>() - Eigen::Vector2d(8 * k * kDt, 3)).norm());
    EXPECT_NEAR(out[0].velocity.x(), 8.0, 0.5);
  }
  EXPECT_LT(worst, 0.3);
}

// A parked car seen from behind, only an L of its rear (2.4 x 1.2 m box, centre 1.0 m in front of
// the car's): with the vehicle size floor the track's box is at least 3.8 x 1.6 m and extends
// away from the sensor, so its centre comes within 0.3 m of the car's; without the floor it stays
// on the visible part.
TEST(TrackerScenario, VehicleSizeFloorExtendsAPartialViewAwayFromTheSensor)
{
  const Eigen::Vector3d sensor(0, 0, 1.7);
  const double car_x = 30.0;  // true centre; the car is 4.4 m long, its rear faces the sensor
  auto run = [&](double min_length, double min_width) {
    MultiObjectTracker trk;
    TrackerConfig cfg;
    cfg.vehicle_min_length = min_length;
    cfg.vehicle_min_width = min_width;
    trk.setConfig(cfg);
    std::vector<TrackOutput> out;
    for (int k = 0; k < 15; ++k)
      out = trk.update(k * kDt, { car(car_x - 2.2 + 1.2, 0.2, 0.0, 2.4, 1.2) }, sensor);
    EXPECT_EQ(out.size(), 1u);
    return out.empty() ? TrackOutput() : out[0];
  };
  const TrackOutput floored = run(3.8, 1.6), plain = run(0.0, 0.0);
  EXPECT_GE(floored.dimensions.x(), 3.8 - 1e-6);
  EXPECT_GE(floored.dimensions.y(), 1.6 - 1e-6);
  EXPECT_NEAR(floored.center.x(), car_x - 2.2 + 1.9, 0.3);  // rear face + half the floor length
  EXPECT_NEAR(plain.center.x(), car_x - 1.0, 0.2);
  EXPECT_NEAR(plain.dimensions.x(), 2.4, 0.1);
  EXPECT_LT(floored.velocity.head<2>().norm(), 0.2);
}

// A car parked 30 m out, then seen for a second as boxes fitted askew (40-50 deg off its heading,
// their centres 1 m off: a far car's points fitted across it, or merged with a post): with
// misaligned_view_deg (20 deg, the default) they are partial views, the track stays put and
// still; off, they drag it. Boxes that agree on a new heading three times in a row are believed:
// the track turns to it.
TEST(TrackerScenario, AStillCarIgnoresBoxesFittedAskewButNotANewHeading)
{
  const Eigen::Vector3d sensor(0, 0, 1.7);
  std::size_t tracks = 0;
  const auto run = [&](double misaligned_deg, bool agreeing) {
    TrackerConfig cfg;
    cfg.misaligned_view_deg = misaligned_deg;
    int k = 0;
    MultiObjectTracker trk = trackParkedCar(cfg, 30, sensor, k);
    for (int g = 0; g < 10; ++g, ++k)
    {
      const bool odd = g % 2;
      const Detection askew = agreeing ? car(30, 5, 0.6) : car(odd ? 31.0 : 29.0, odd ? 4.6 : 5.3, odd ? 0.9 : -0.7, 3.5, 1.5);
      trk.update(k * kDt, { askew }, sensor);
    }
    tracks = trk.numTracks();
    EXPECT_GE(tracks, 1u);
    return trk.tracks().empty() ? Track(0, 0, car(0, 0, 0), cfg) : trk.tracks()[0];  // the oldest
  };
  const Track on = run(20.0, false);
  EXPECT_EQ(tracks, 1u);
  EXPECT_LT(on.filter().velocity().norm(), 0.2);
  EXPECT_LT((on.filter().position() - Eigen::Vector2d(30, 5)).norm(), 0.3);
  EXPECT_LT(std::abs(on.filter().yaw()), 0.1);
  // Off: the parked car's track is dragged, or the boxes start a second track beside it.
  const Track off = run(0.0, false);
  const double off_error = (off.filter().position() - Eigen::Vector2d(30, 5)).norm() + off.filter().velocity().norm();
  EXPECT_TRUE(off_error > 0.5 || tracks > 1u) << "error " << off_error << " tracks " << tracks;
  const Track turned = run(20.0, true);
  EXPECT_EQ(tracks, 1u);
  EXPECT_LT(std::abs(MotionFilter::wrapAngle(MotionFilter::nearestModuloPi(turned.filter().yaw(), 0.6) - 0.6)), 0.15);
}

TEST(TrackerScenario, ASmallBoxFittedAcrossAParkedCarNeverTurnsIt)
{
  // A parked car (4.5 x 1.8 m, heading 0) seen whole for 30 sweeps, then only by its rear part,
  // a 1.9 x 1.5 m car box fitted across it (heading 90 deg), for 40 sweeps. Such agreeing
  // misfits turn a track whose own whole box is fitted askew (the test above), but a box this
  // small (under partial_view_area_ratio of the track's footprint) is a part of the car: with
  // small_views_keep_heading the track keeps its heading and goes on taking the part as a view.
  const Eigen::Vector3d sensor(0, 0, 1.7);
  auto run = [&](bool keep) {
    TrackerConfig cfg;
    cfg.small_views_keep_heading = keep;
    int k = 0;
    MultiObjectTracker trk = trackParkedCar(cfg, 30, sensor, k);
    for (int g = 0; g < 40; ++g, ++k)
    {
      Detection part = car(28.6, 5, M_PI_2, 1.9, 1.5);
      trk.update(k * kDt, { part }, sensor);
    }
    EXPECT_GE(trk.numTracks(), 1u);
    return trk.tracks().empty() ? Track(0, 0, car(0, 0, 0), cfg) : trk.tracks()[0];
  };
  const Track kept = run(true), turned = run(false);
  EXPECT_LT(std::abs(MotionFilter::nearestModuloPi(kept.filter().yaw(), 0.0)), 0.1);
  EXPECT_GE(kept.hits(), 70u);
  std::printf("a parked car's track after 40 crosswise part views: heading %.2f rad kept, %.2f without the rule\n",
              MotionFilter::nearestModuloPi(kept.filter().yaw(), 0.0), MotionFilter::nearestModuloPi(turned.filter().yaw(), 0.0));
  EXPECT_GT(std::abs(MotionFilter::nearestModuloPi(turned.filter().yaw(), 0.0)), 0.5);
  EXPECT_TRUE(TrackerConfig().small_views_keep_heading);
}

// Whole boxes that agree on a new heading (0.6 rad) still turn a parked car's track when small
// boxes fitted across its rear part come in between: a small misfit (small_views_keep_heading)
// leaves the run of agreeing misfits as it is. Were it to end the run, or to start one of its
// own, the whole boxes would never be three in a row and the track would never turn.
TEST(TrackerScenario, SmallMisfitsBetweenAgreeingOnesLeaveTheirRunAlone)
{
  const Eigen::Vector3d sensor(0, 0, 1.7);
  TrackerConfig cfg;
  int k = 0;
  MultiObjectTracker trk = trackParkedCar(cfg, 30, sensor, k);
  for (int g = 0; g < 12; ++g, ++k)
  {
    const Detection view = g % 2 ? car(28.6, 5, M_PI_2, 1.9, 1.5) : car(30, 5, 0.6);
    trk.update(k * kDt, { view }, sensor);
  }
  ASSERT_EQ(trk.numTracks(), 1u);
  const double yaw = trk.tracks()[0].filter().yaw();
  EXPECT_LT(std::abs(MotionFilter::wrapAngle(MotionFilter::nearestModuloPi(yaw, 0.6) - 0.6)), 0.15) << "yaw " << yaw;
}

TEST(TrackerScenario, ARoadBoxIsACarUnlessATrackHoldsIt)
{
  // A parked car 40 m out seen past the cars in front of it: only its corner, an unknown
  // 1.7 x 1.5 x 1.3 m box on the drivable area (road_box). It becomes a car, confirmed at
  // confirm_hits (6), not at map_confirm_hits; without the flag (no map) or with
  // road_boxes_as_cars off it stays unknown and is never tracked. So does a van too tall for a
  // car and too narrow for a truck (5.2 x 1.9 x 2.2 m).
  const auto unknown = [](double x, double y, double l, double w, double h, bool on_road) {
    Detection d = car(x, y, 0.3, l, w);
    d.dimensions.z() = h;
    d.label = kClassUnknown;
    d.confidence = 0.0f;
    d.road_box = on_road;
    return d;
  };
  const auto corner = [&](double x, double y, bool on_road) { return unknown(x, y, 1.7, 1.5, 1.3, on_road); };
  EXPECT_TRUE(isCarSizedBox(corner(0, 0, true).dimensions));
  EXPECT_TRUE(isCarSizedBox(unknown(0, 0, 5.2, 1.9, 2.2, true).dimensions));  // a van
  EXPECT_TRUE(isCarSizedBox(car(0, 0, 0).dimensions));                        // a whole car
  EXPECT_FALSE(isCarSizedBox(car(0, 0, 0, 0.6, 0.5).dimensions));             // a person's size
  EXPECT_FALSE(isCarSizedBox(car(0, 0, 0, 1.8, 0.6).dimensions));             // a cyclist's
  EXPECT_FALSE(isCarSizedBox(car(0, 0, 0, 11.0, 2.5).dimensions));            // a bus's
  EXPECT_FALSE(isCarSizedBox(unknown(0, 0, 4.5, 1.8, 3.2, true).dimensions)); // a car merged with a tree
  const auto firstConfirmed = [&](const Detection& d, bool rule) {
    TrackerConfig cfg;
    cfg.road_boxes_as_cars = rule;
    MultiObjectTracker trk(cfg);
    for (int k = 0; k < 10; ++k)
    {
      const auto out = trk.update(k * kDt, { d });
      if (!out.empty())
      {
        EXPECT_EQ(out[0].label, kClassCar);
        return static_cast<int>(out[0].hits);
      }
    }
    return -1;
  };
  const int confirm = TrackerConfig().confirm_hits;
  EXPECT_EQ(firstConfirmed(corner(40, 3, true), true), confirm);
  EXPECT_EQ(firstConfirmed(unknown(30, -3, 5.2, 1.9, 2.2, true), true), confirm);
  EXPECT_EQ(firstConfirmed(corner(40, 3, false), true), -1);
  EXPECT_EQ(firstConfirmed(corner(40, 3, true), false), -1);
  EXPECT_TRUE(TrackerConfig().road_boxes_as_cars);  // the default

  // A corner inside a parked car's confirmed box is a view of that car, not a car of its own:
  // the car's track stays the only one, with its id, and a still car's view leaves its
  // position where it was (taken as a car, the corner would pull the box 1.5 m to its end).
  MultiObjectTracker trk;
  int k = 0;
  for (; k < 10; ++k)
    trk.update(k * kDt, { car(20, -8, 0) });
  ASSERT_EQ(trk.numTracks(), 1u);
  const uint32_t id = trk.tracks()[0].id();
  for (int g = 0; g < 10; ++g, ++k)
    trk.update(k * kDt, { corner(21.4, -8.4, true) });
  ASSERT_EQ(trk.numTracks(), 1u);
  EXPECT_EQ(trk.tracks()[0].id(), id);
  EXPECT_EQ(trk.tracks()[0].label(), kClassCar);
  EXPECT_LT((trk.tracks()[0].filter().position() - Eigen::Vector2d(20, -8)).norm(), 0.1);
}

TEST(TrackerScenario, UnknownFragmentsKeepAStillVehicleOnly)
{
  // Unknown-class fragments are not tracked, but one inside a parked car's box keeps the car's
  // track alive past still_max_misses; the same fragment never starts a track of its own, and a
  // moving car's track does not take it (it is deleted at max_misses).
  MultiObjectTracker trk;
  const TrackerConfig cfg = trk.config();
  int k = 0;
  for (; k < 30; ++k)
    trk.update(k * kDt, {car(20, -8, 0), car(10 * k * kDt, 5, 0)});
  ASSERT_EQ(trk.numTracks(), 2u);
  // A 0.6 m x 0.1 m unknown-class fragment at (x, y).
  const auto piece = [](double x, double y) {
    Detection d = car(x, y, 0, 0.6, 0.1);
    d.label = kClassUnknown;
    return d;
  };
  for (int g = 0; g < cfg.still_max_misses + 5; ++g, ++k)
    trk.update(k * kDt, {piece(21.5, -8.5), piece(10 * k * kDt, 5.2)});
  ASSERT_EQ(trk.numTracks(), 1u);
  EXPECT_EQ(trk.tracks()[0].label(), kClassCar);
  EXPECT_LT(trk.tracks()[0].filter().velocity().norm(), 0.2);
  EXPECT_LT((trk.tracks()[0].filter().position() - Eigen::Vector2d(20, -8)).norm(), 0.1);
  // Off: the fragments are left out and the parked car's track goes at still_max_misses.
  TrackerConfig off = cfg;
  off.vehicle_unknown_views = false;
  MultiObjectTracker strict(off);
  for (k = 0; k < 30; ++k)
    strict.update(k * kDt, {car(20, -8, 0)});
  for (int g = 0; g < cfg.still_max_misses; ++g, ++k)
    strict.update(k * kDt, {piece(21.5, -8.5)});
  EXPECT_EQ(strict.numTracks(), 0u);
  // A fragment taller than the car (a 2.8 m post beside it) is no view of it
  // (partial_view_max_height): the car's track goes at still_max_misses; without the test the
  // post keeps it alive.
  const auto post = [&](bool height_test) {
    TrackerConfig c = cfg;
    c.partial_view_max_height = height_test;
    MultiObjectTracker t(c);
    int j = 0;
    for (; j < 30; ++j)
      t.update(j * kDt, {car(20, -8, 0)});
    Detection d = piece(21.5, -8.5);
    d.dimensions.z() = 2.8;
    for (int g = 0; g < cfg.still_max_misses + 5; ++g, ++j)
      t.update(j * kDt, {d});
    return t.numTracks();
  };
  EXPECT_EQ(post(true), 0u);
  EXPECT_EQ(post(false), 1u);
  EXPECT_TRUE(cfg.partial_view_max_height);  // the default
}

TEST(TrackerScenario, AnOffRoadFragmentIsNoViewOfAVehicle)
{
  // The same parked car and fragment inside its box, but the fragment marked off_road (the
  // nodelet found it beside the road, off a drivable-area map): it does not keep the car's
  // track alive, which goes at still_max_misses; unmarked, the same fragment keeps it.
  const auto kept = [](bool off_road) {
    MultiObjectTracker t;
    int k = 0;
    for (; k < 30; ++k)
      t.update(k * kDt, {car(20, -8, 0)});
    Detection d = car(21.5, -8.5, 0, 0.6, 0.1);
    d.label = kClassUnknown;
    d.off_road = off_road;
    for (int g = 0; g < t.config().still_max_misses + 5; ++g, ++k)
      t.update(k * kDt, {d});
    return t.numTracks();
  };
  EXPECT_EQ(kept(false), 1u);
  EXPECT_EQ(kept(true), 0u);
}

TEST(TrackerScenario, AMovingTruckTakesAnUnknownViewOfNearlyItsLength)
{
  // A 9 m truck driving at 8 m/s, then seen obliquely: one side only, a 9 x 1.3 m box too thin
  // for a truck, so unknown. The moving track takes it (moving_unknown_min_length) and stays a
  // moving truck; a 3 m unknown piece of it is no view of a moving track (the track goes at
  // max_misses), and with the parameter at 0 neither is taken. A moving car's track (shorter
  // than moving_unknown_min_track_length) takes no unknown view of its length either.
  const auto truck = [](double x, double l, double w, int label) {
    Detection d = car(x, 4.0, 0, l, w);
    d.dimensions.z() = 3.0;
    d.center.z() = 1.5;
    d.label = label;
    return d;
  };
  const auto run = [&](double min_length, double side_length, double length = 9.0) {
    TrackerConfig cfg;
    cfg.moving_unknown_min_length = min_length;
    MultiObjectTracker trk(cfg);
    int k = 0;
    for (; k < 20; ++k)
      trk.update(k * kDt, {truck(8.0 * k * kDt, length, 2.5, length > 6.0 ? kClassTruck : kClassCar)});
    for (; k < 20 + cfg.max_misses + 5; ++k)
      trk.update(k * kDt, {truck(8.0 * k * kDt, side_length, 1.3, kClassUnknown)});
    std::vector<TrackOutput> out = trk.update(k * kDt, {});
    return out;
  };
  const std::vector<TrackOutput> side = run(0.8, 9.0);
  ASSERT_EQ(side.size(), 1u);
  EXPECT_EQ(side[0].label, kClassTruck);
  EXPECT_NEAR(side[0].velocity.x(), 8.0, 0.5);
  EXPECT_NEAR(side[0].dimensions.x(), 9.0, 0.5);
  EXPECT_TRUE(run(0.8, 3.0).empty());
  EXPECT_TRUE(run(0.0, 9.0).empty());
  EXPECT_TRUE(run(0.8, 4.5, 4.5).empty());
}

namespace
{
/// A car seen for @p seen sweeps at @p speed along x, then hidden for @p gap sweeps (the output
/// must be empty from sweep @p out_of_sight_from on), then detected once at (@p x_again, y + 0.3).
/// Returns the id published for it then, 0 when nothing is published (a new, tentative track).
uint32_t idAfterGap(const TrackerConfig& cfg, int seen, double speed, double y, int gap, double x_again,
                    int out_of_sight_from)
{
  const Eigen::Vector3d sensor(0, 0, 1.7);
  MultiObjectTracker trk(cfg);
  uint32_t first_id = 0;
  int k = 0;
  for (; k < seen; ++k)
  {
    const auto out = trk.update(k * kDt, { car(20 + speed * k * kDt, y, 0) }, sensor);
    if (out.size() == 1)
      first_id = out[0].id;
  }
  for (; k < seen + gap; ++k)
  {
    const auto out = trk.update(k * kDt, {}, sensor);
    if (k >= out_of_sight_from)
    {
      EXPECT_TRUE(out.empty()) << "sweep " << k;  // lost: out of sight
    }
  }
  const auto out = trk.update(k * kDt, { car(x_again, y + 0.3, 0) }, sensor);
  EXPECT_EQ(first_id, 1u);
  return out.size() == 1 ? out[0].id : 0u;
}
}  // namespace

// A parked car hidden for longer than still_max_misses: its track leaves the output but is kept
// as lost, and the car's next detection revives it with its id (published at once); with
// lost_max_age 0, or once the gap exceeds lost_max_age, it comes back as a new track.
TEST(TrackerScenario, LostStillVehicleIsRevivedWithItsId)
{
  auto run = [](double lost_max_age, int gap, double speed) {
    TrackerConfig cfg;
    cfg.lost_max_age = lost_max_age;
    // Seen again where it was last seen (for the moving car: one that stopped there, say).
    return idAfterGap(cfg, 20, speed, 5.0, gap, 20 + speed * 19 * kDt, 20 + cfg.still_max_misses);
  };
  EXPECT_EQ(run(10.0, 30, 0.0), 1u);  // revived with the first track's id
  EXPECT_EQ(run(0.0, 30, 0.0), 0u);   // off: a new, tentative track
  EXPECT_EQ(run(2.0, 40, 0.0), 0u);   // lost for longer than lost_max_age
  // A moving car's lost track is predicted onwards, so it is not revived where it was last seen.
  EXPECT_EQ(run(10.0, 30, 8.0), 0u);
  // A far parked car seen again as a box 1.8 m off its last one (a face extended along the ray):
  // within lost_gate (2 m) it is revived; with the gate at 1 m it is a new track.
  const auto shifted = [](double gate) {
    TrackerConfig cfg;
    cfg.lost_gate = gate;
    return idAfterGap(cfg, 20, 0.0, 5.0, 30, 21.8, 20 + cfg.still_max_misses);
  };
  EXPECT_DOUBLE_EQ(TrackerConfig().lost_gate, 2.0);
  EXPECT_EQ(shifted(2.0), 1u);
  EXPECT_EQ(shifted(1.0), 0u);
}

// A car driving at 8 m/s hidden for 1.5 s (longer than max_misses): its track leaves the output,
// is predicted out of sight, and the car's reappearance where the prediction is revives it with
// its id; with lost_moving_max_age 0, or reappearing 5 m off the prediction, it is a new track.
TEST(TrackerScenario, LostMovingVehicleIsRevivedAtItsPrediction)
{
  auto run = [](double lost_moving_max_age, double offset) {
    TrackerConfig cfg;
    cfg.lost_moving_max_age = lost_moving_max_age;
    return idAfterGap(cfg, 30, 8.0, 3.0, 15, 20 + 8.0 * 45 * kDt + offset, 30 + cfg.max_misses);
  };
  EXPECT_EQ(run(3.0, 0.0), 1u);  // revived with the first track's id
  EXPECT_EQ(run(0.0, 0.0), 0u);  // off: a new, tentative track
  EXPECT_EQ(run(3.0, 5.0), 0u);  // too far from the prediction
}

// A car driving at 8 m/s in the lane beside a parked car is hidden and its lost track predicted
// on; a detection of the parked car shifted 1.3 m along it (outside its track's gate, inside its
// box) comes up within lost_moving_gate of that prediction. It is a view of the parked car, not the
// reappearance of the moving one: the lost track stays lost.
TEST(TrackerScenario, LostMovingTrackDoesNotTakeALiveTracksView)
{
  const Eigen::Vector3d sensor(0, 0, 1.7);
  MultiObjectTracker trk;
  const double parked_x = 57.0, y = 5.0;
  uint32_t moving_id = 0, parked_id = 0;
  int k = 0;
  for (; k < 30; ++k)
  {
    const auto out = trk.update(k * kDt, { car(20 + 8.0 * k * kDt, y - 1.8, 0), car(parked_x, y, 0) }, sensor);
    for (const auto& o : out)
      (o.velocity.norm() > 4.0 ? moving_id : parked_id) = o.id;
  }
  ASSERT_NE(moving_id, 0u);
  ASSERT_NE(parked_id, 0u);
  // Hidden from sweep 30: its prediction reaches (55.2, 3.2) at sweep 44, 1.6 m from the
  // shifted detection at (55.7, 4.7).
  for (; k < 44; ++k)
    trk.update(k * kDt, { car(parked_x, y, 0) }, sensor);
  Detection shifted = car(parked_x - 1.3, y - 0.3, 0, 4.4, 1.8);
  const auto out = trk.update(k * kDt, { shifted }, sensor);
  for (const auto& o : out)
    EXPECT_NE(o.id, moving_id) << "the moving car's lost track took the parked car's view";
  bool parked_seen = false;
  for (const auto& o : out)
    parked_seen = parked_seen || o.id == parked_id;
  EXPECT_TRUE(parked_seen);
}

namespace
{
/// How many tracks the last update matched to detection @p det.
std::size_t tracksMatchedTo(const MultiObjectTracker& trk, int det)
{
  std::size_t n = 0;
  for (const auto& m : trk.lastAssignment().matches)
    n += m.second == det ? 1 : 0;
  return n;
}
}  // namespace

// A car driving east at 8 m/s, long tracked (a small covariance), then seen only by a
// cyclist-sized slice of its far side, 1.5 m behind and 0.8 m beside the track's centre: outside
// the chi-square gate and min_gate_distance, inside the box. The track takes it as its own
// view (moving_views_ungated); off, the track coasts. A slice that a second track's box covers
// too is nobody's own view.
TEST(TrackerScenario, MovingVehicleTakesAViewInsideItsBoxOutsideTheGate)
{
  auto run = [](bool ungated, bool second_car, double dx = -1.5, double dy = 0.8) {
    TrackerConfig cfg;
    cfg.moving_views_ungated = ungated;
    const Eigen::Vector3d sensor(0, 0, 1.7);
    MultiObjectTracker trk(cfg);
    int k = 0;
    for (; k < 40; ++k)
    {
      std::vector<Detection> dets{ car(10 + 8.0 * k * kDt, 3, 0) };
      if (second_car)  // driving alongside 1.8 m away, a little behind
        dets.push_back(car(10 + 8.0 * k * kDt - 2.0, 4.8, 0));
      trk.update(k * kDt, dets, sensor);
    }
    Detection face = car(10 + 8.0 * k * kDt + dx, 3 + dy, 0, 1.4, 0.4);
    face.label = kClassCyclist;
    std::vector<Detection> dets{ face };
    if (second_car)
      dets.push_back(car(10 + 8.0 * k * kDt - 2.0, 4.8, 0));
    trk.update(k * kDt, dets, sensor);
    return tracksMatchedTo(trk, 0);
  };
  EXPECT_EQ(run(true, false), 1u);
  EXPECT_EQ(run(false, false), 0u);
  EXPECT_EQ(run(true, true), 0u);
}

// The same car, then seen whole with its box centre 1.5 m ahead of the track's (it came into
// full view): outside the gate, inside the box. The track takes it (moving_boxes_ungated) and
// keeps its id; off, the detection starts a second track. A box that a second track's box
// covers too is not taken this way.
TEST(TrackerScenario, MovingVehicleTakesAWholeBoxCentredInsideItsBox)
{
  auto run = [](bool ungated, bool second_car) {
    TrackerConfig cfg;
    cfg.moving_boxes_ungated = ungated;
    const Eigen::Vector3d sensor(0, 0, 1.7);
    MultiObjectTracker trk(cfg);
    int k = 0;
    const auto x = [&] { return 10 + 8.0 * k * kDt; };
    for (; k < 40; ++k)
    {
      std::vector<Detection> dets{ car(x(), 3, 0) };
      if (second_car)  // driving just ahead, overlapping the first one's box
        dets.push_back(car(x() + 2.5, 3.6, 0));
      trk.update(k * kDt, dets, sensor);
    }
    std::vector<Detection> dets{ car(x() + 1.5, 3, 0) };
    if (second_car)
      dets.push_back(car(x() + 2.5, 3.6, 0));
    trk.update(k * kDt, dets, sensor);
    return tracksMatchedTo(trk, 0);
  };
  EXPECT_EQ(run(true, false), 1u);
  EXPECT_EQ(run(false, false), 0u);
  EXPECT_EQ(run(true, true), 0u);
}

// A car at 13 m/s that brakes to 6 m/s at 4 m/s^2 (noiseless detections, 10 Hz): the track's
// speed lags while it brakes. With the manoeuvre adaptation (maneuver_nis) it catches up sooner
// once the lag shows in the innovations: a smaller speed error summed over the manoeuvre, and
// the speed settles to the truth either way.
TEST(TrackerScenario, BrakingCarIsFollowedSoonerWithManeuverAdaptation)
{
  struct Lag
  {
    double worst = 0, rms = 0, last = 1e9;
  };
  // The manoeuvre adaptation of the CTRV filter (imm_accel_state off); the CTRA one at the end.
  auto run = [](double maneuver_nis, double maneuver_cusum, bool accel_state = false) {
    TrackerConfig cfg;
    cfg.maneuver_nis = maneuver_nis;
    cfg.maneuver_cusum = maneuver_cusum;
    cfg.imm_accel_state = accel_state;
    MultiObjectTracker trk(cfg);
    const Eigen::Vector3d sensor(0, 0, 1.7);
    double x = 10, v = 13, sum2 = 0;
    int n = 0;
    Lag lag;
    for (int k = 0; k < 80; ++k)
    {
      const double t = k * kDt;
      const auto out = trk.update(t, { car(x, 3.5, 0) }, sensor);
      if (k > 20 && out.size() == 1)
      {
        lag.last = std::abs(out[0].velocity.x() - v);
        lag.worst = std::max(lag.worst, lag.last);
        sum2 += lag.last * lag.last;
        ++n;
      }
      const double a = (t >= 3.0 && v > 6.0) ? -4.0 : 0.0;
      x += v * kDt + 0.5 * a * kDt * kDt;
      v = std::max(6.0, v + a * kDt);
    }
    lag.rms = n ? std::sqrt(sum2 / n) : 1e9;
    EXPECT_LT(lag.last, 0.2) << "maneuver_nis " << maneuver_nis << " maneuver_cusum " << maneuver_cusum;
    return lag;
  };
  const Lag fixed = run(0.0, 0.0), nis = run(3.0, 0.0), both = run(3.0, 4.0);
  std::printf("braking 4 m/s^2: speed error RMS / worst (m/s): fixed %.2f / %.2f, NIS %.2f / %.2f, NIS + CUSUM "
              "%.2f / %.2f\n", fixed.rms, fixed.worst, nis.rms, nis.worst, both.rms, both.worst);
  EXPECT_GT(fixed.worst, 1.0);
  EXPECT_LT(nis.rms, 0.85 * fixed.rms);
  EXPECT_LE(nis.worst, fixed.worst + 1e-6);
  // The CUSUM of the along-heading innovation sees the braking sooner than the NIS.
  EXPECT_LT(both.rms, 0.9 * nis.rms);
  EXPECT_LT(both.worst, nis.worst);
  // The default, CTRA with both: less lag again.
  const Lag ctra = run(3.0, 4.0, true);
  std::printf("braking 4 m/s^2 with CTRA (imm_accel_state), NIS + CUSUM: %.2f / %.2f\n", ctra.rms, ctra.worst);
  EXPECT_LT(ctra.rms, both.rms);
  EXPECT_LT(ctra.worst, both.worst);
}

namespace
{
/// Speed error RMS of a car at @p speed with 0.1 m detection noise (seed @p seed) over @p sweeps
/// sweeps, after sweep 30; @p samples (if given) is the number of sweeps counted.
double steadySpeedRms(const TrackerConfig& cfg, double speed, unsigned seed = 7, int sweeps = 100, int* samples = nullptr)
{
  MultiObjectTracker trk(cfg);
  const Eigen::Vector3d sensor(0, 0, 1.7);
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.1);
  double sum2 = 0;
  int n = 0;
  for (int k = 0; k < sweeps; ++k)
  {
    const auto out = trk.update(k * kDt, { car(10 + speed * k * kDt + noise(rng), 3.5 + noise(rng), 0) }, sensor);
    if (k > 30 && out.size() == 1)
    {
      sum2 += std::pow(out[0].velocity.norm() - speed, 2);
      ++n;
    }
  }
  if (samples)
    *samples = n;
  return n ? std::sqrt(sum2 / n) : 1e9;
}
}  // namespace

// The CUSUM must not take detection noise for a manoeuvre: a steady car at 13 m/s with 0.1 m
// position noise keeps (nearly) the speed noise it has without it.
TEST(TrackerScenario, ManeuverCusumKeepsASteadyNoisyCarSteady)
{
  auto run = [](double maneuver_cusum) {
    TrackerConfig cfg;
    cfg.maneuver_cusum = maneuver_cusum;
    int n = 0;
    const double rms = steadySpeedRms(cfg, 13.0, 11, 200, &n);
    EXPECT_GT(n, 150);
    return rms;
  };
  const double off = run(0.0), on = run(4.0);
  std::printf("13 m/s with 0.1 m noise, speed error RMS: %.3f m/s without the CUSUM, %.3f with\n", off, on);
  EXPECT_LT(on, 1.25 * off);
}

// A car driven steadily for 12 s has so small a covariance that, once it brakes hard, its
// detections fall outside gate_chi2 within a metre of the prediction: without min_gate_distance
// its track coasts and the car is re-born under a new id; with it, one id throughout. A still
// track does not get the wider gate (a parked car's track must not take clutter beside it).
TEST(TrackerScenario, HardBrakingAfterLongSteadyDrivingKeepsItsId)
{
  // The CUSUM manoeuvre detection alone follows this braking soon enough to keep the id, and so
  // does moving_boxes_ungated (the detection stays inside the lagging track's box); both are off
  // here so that the gate's effect shows (the defaults, all on, keep one id too).
  // The CTRV filter (imm_accel_state off) unless @p accel_state.
  auto ids = [](double min_gate, double maneuver_cusum = 0.0, bool boxes_ungated = false, bool accel_state = false) {
    TrackerConfig cfg;
    cfg.imm_accel_state = accel_state;
    cfg.min_gate_distance = min_gate;
    cfg.maneuver_cusum = maneuver_cusum;
    cfg.moving_boxes_ungated = boxes_ungated;
    MultiObjectTracker trk(cfg);
    const Eigen::Vector3d sensor(0, 0, 1.7);
    double x = 10, v = 13;
    std::set<uint32_t> seen;
    for (int k = 0; k < 180; ++k)
    {
      const double t = k * kDt;
      for (const auto& o : trk.update(t, { car(x, 3.5, 0) }, sensor))
        if (k > 10)
          seen.insert(o.id);
      const double a = (t >= 12.0 && v > 2.0) ? -7.0 : 0.0;
      x += v * kDt + 0.5 * a * kDt * kDt;
      v = std::max(2.0, v + a * kDt);
    }
    return seen.size();
  };
  EXPECT_GT(ids(0.0), 1u);
  EXPECT_EQ(ids(1.0), 1u);
  EXPECT_EQ(ids(0.0, 0.0, true), 1u);
  const TrackerConfig defaults;
  EXPECT_EQ(ids(defaults.min_gate_distance, defaults.maneuver_cusum, defaults.moving_boxes_ungated,
                defaults.imm_accel_state), 1u);
  EXPECT_TRUE(defaults.imm_accel_state);
  EXPECT_EQ(ids(0.0, 0.0, false, true), 1u);  // CTRA alone follows the braking within the gate

  // A still track keeps the chi-square gate: a parked car's track does not take a detection
  // 0.9 m beside it, whatever min_gate_distance.
  TrackerConfig cfg;
  cfg.min_gate_distance = 1.0;
  MultiObjectTracker trk(cfg);
  const Eigen::Vector3d sensor(0, 0, 1.7);
  uint32_t parked = 0;
  for (int k = 0; k < 60; ++k)
    for (const auto& o : trk.update(k * kDt, { car(20, 3.5, 0) }, sensor))
      parked = o.id;
  ASSERT_NE(parked, 0u);
  bool took = false;
  for (const auto& o : trk.update(60 * kDt, { car(20.9, 3.5, 0) }, sensor))
    took = took || (o.id == parked && o.hits > 60);
  EXPECT_FALSE(took);
}

// The IMM's optional agile CTRV filter (imm_agile_accel_scale): with the manoeuvre adaptation
// off, a car braking at 4 m/s^2 is followed with less lag, a car at a steady speed reads as
// steadily as without it, and a parked car still reads as parked.
TEST(TrackerScenario, AgileImmFollowsBrakingSoonerAndKeepsSteadyCarsSteady)
{
  const Eigen::Vector3d sensor(0, 0, 1.7);
  auto braking = [&](double agile_scale) {
    TrackerConfig cfg;
    cfg.imm_accel_state = false;  // a pair of CTRV filters
    cfg.maneuver_nis = 0.0;
    cfg.maneuver_cusum = 0.0;
    cfg.imm_agile_accel_scale = agile_scale;
    MultiObjectTracker trk(cfg);
    double x = 10, v = 13, sum2 = 0;
    int n = 0;
    for (int k = 0; k < 80; ++k)
    {
      const double t = k * kDt;
      const auto out = trk.update(t, { car(x, 3.5, 0) }, sensor);
      if (k > 20 && out.size() == 1)
      {
        sum2 += (out[0].velocity.x() - v) * (out[0].velocity.x() - v);
        ++n;
      }
      const double a = (t >= 3.0 && v > 6.0) ? -4.0 : 0.0;
      x += v * kDt + 0.5 * a * kDt * kDt;
      v = std::max(6.0, v + a * kDt);
    }
    return n ? std::sqrt(sum2 / n) : 1e9;
  };
  auto steady = [&](double agile_scale, double speed) {
    TrackerConfig cfg;
    cfg.imm_accel_state = false;
    cfg.maneuver_nis = 0.0;
    cfg.maneuver_cusum = 0.0;
    cfg.imm_agile_accel_scale = agile_scale;
    return steadySpeedRms(cfg, speed);
  };
  const double plain = braking(0.0), agile = braking(4.0);
  std::printf("braking 4 m/s^2, speed error RMS: %.2f m/s one CTRV, %.2f with the agile one\n", plain, agile);
  EXPECT_LT(agile, 0.85 * plain);
  const double steady_plain = steady(0.0, 13.0), steady_agile = steady(4.0, 13.0);
  std::printf("13 m/s with 0.1 m noise, speed error RMS: %.3f / %.3f m/s\n", steady_plain, steady_agile);
  EXPECT_LT(steady_agile, 0.3);
  EXPECT_LT(steady(4.0, 0.0), 0.2);  // parked
}

TEST(TrackerScenario, GateRejectsFarDetection)
{
  MultiObjectTracker trk;
  for (int k = 0; k < 10; ++k)
    trk.update(k * kDt, {car(10, 0, 0)});
  trk.update(1.0, {car(13.5, 0, 0)});  // within 4 m but far outside the Mahalanobis gate
  EXPECT_TRUE(trk.lastAssignment().matches.empty());
  EXPECT_EQ(trk.numTracks(), 2u);
}

TEST(TrackerScenario, LiveReconfigureKeepsTracks)
{
  MultiObjectTracker trk;
  for (int k = 0; k < 20; ++k)
    trk.update(k * kDt, {car(10 * k * kDt, 0, 0)});
  TrackerConfig cfg = trk.config();
  cfg.model = MotionModel::ConstantAcceleration;
  trk.setConfig(cfg);
  std::vector<TrackOutput> out;
  for (int k = 20; k < 30; ++k)
    out = trk.update(k * kDt, {car(10 * k * kDt, 0, 0)});
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].id, 1u);
  EXPECT_TRUE(out[0].has_acceleration);
  EXPECT_NEAR(out[0].velocity.x(), 10.0, 0.3);
}

TEST(TrackerScenario, ResetKeepsCountingIds)
{
  MultiObjectTracker trk;
  trk.update(0.0, {car(0, 0, 0), car(10, 0, 0)});
  trk.reset();
  EXPECT_EQ(trk.numTracks(), 0u);
  trk.update(0.0, {car(0, 0, 0)});  // the same stamp after reset() is not "backwards"
  EXPECT_FALSE(trk.lastUpdateWasReset());
  EXPECT_EQ(trk.tracks()[0].id(), 3u);
}

// A parked car whose box heading wobbles (0.1 rad noise, pi flips) has no observable yaw rate:
// the filter's estimate is heading noise, and a still track reports 0 (the turning car above
// keeps its yaw rate).
TEST(TrackerScenario, StillTrackReportsNoYawRate)
{
  MultiObjectTracker trk;
  std::mt19937 rng(9);
  std::normal_distribution<double> n(0.0, 1.0);
  int still = 0;
  for (int k = 0; k < 100; ++k)
  {
    const auto out = trk.update(k * kDt, {car(15 + 0.15 * n(rng), -6 + 0.15 * n(rng), 0.3 + 0.1 * n(rng) + (k % 2 ? M_PI : 0))});
    for (const auto& o : out)
      if (o.state == kTrackConfirmed && o.velocity.norm() < trk.config().still_speed)
      {
        ASSERT_TRUE(o.has_yaw_rate);
        EXPECT_EQ(o.yaw_rate, 0.0) << "sweep " << k;
        ++still;
      }
  }
  EXPECT_GT(still, 80);
}

TEST(TrackerScenario, CtrvTurningTrackReportsYawRate)
{
  MultiObjectTracker trk;
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0.0, 1.0);
  double se = 0, sv = 0;
  int cnt = 0;
  for (int k = 0; k < 150; ++k)
  {
    const double t = k * kDt, w = 0.25, v = 9.0, yaw = w * t;
    const Eigen::Vector2d c = (v / w) * Eigen::Vector2d(std::sin(yaw), 1 - std::cos(yaw));
    const auto out = trk.update(t, {car(c.x() + 0.15 * n(rng), c.y() + 0.15 * n(rng),
                                        yaw + 0.1 * n(rng) + (k % 2 ? M_PI : 0))});
    if (t >= 3.0)
    {
      ASSERT_EQ(out.size(), 1u);
      ASSERT_TRUE(out[0].has_yaw_rate);
      se += std::pow(out[0].yaw_rate - w, 2);
      sv += std::pow(out[0].velocity.norm() - v, 2);
      ++cnt;
    }
  }
  std::printf("turning car through the tracker: yaw-rate RMSE %.3f rad/s, speed RMSE %.3f m/s\n",
              std::sqrt(se / cnt), std::sqrt(sv / cnt));
  EXPECT_LT(std::sqrt(se / cnt), 0.1);
  EXPECT_LT(std::sqrt(sv / cnt), 0.3);
}

// A cyclist-sized cluster that never moves (a post, a parked bicycle, a slice of a parked car) is
// reported unknown; a riding cyclist is reported a cyclist once it is cyclist_min_travel from
// where its track was born; with the option off the still one is a cyclist too.
TEST(TrackClass, CyclistIsReportedOnceItHasMoved)
{
  auto cyclist = [](double x, double y) {
    Detection d = car(x, y, 0.0, 1.8, 0.6);
    d.label = kClassCyclist;
    return d;
  };
  for (const double min_travel : { 3.0, 0.0 })
  {
    TrackerConfig cfg;
    cfg.cyclist_min_travel = min_travel;
    MultiObjectTracker trk(cfg);
    for (int k = 0; k < 30; ++k)
    {
      const double x_riding = 20.0 + 5.0 * k * kDt;  // 5 m/s: 3 m after 0.6 s
      const auto out = trk.update(100.0 + k * kDt, { cyclist(10.0, 5.0), cyclist(x_riding, -5.0) });
      for (const auto& o : out)
      {
        const bool still = o.center.x() < 15.0;
        const bool moved_enough = !still && o.center.x() - 20.0 >= 3.0 + 0.5;
        if (min_travel == 0.0 || moved_enough)
        {
          EXPECT_EQ(o.label, kClassCyclist) << "sweep " << k << " still " << still;
        }
        else if (still || o.center.x() - 20.0 < 3.0 - 0.5)
        {
          EXPECT_EQ(o.label, kClassUnknown) << "sweep " << k << " still " << still;
        }
      }
      if (k == 29)
      {
        EXPECT_EQ(out.size(), 2u);
      }
    }
  }
}

TEST(TrackClass, KnownClassNeedsItsShareOfVotes)
{
  // A static object detected 20 times: mostly as unknown (a wall fragment) with an occasional
  // car-sized view. With min_class_share 0.34 it stays unknown; a real car that is mostly
  // detected as a car (with a few fragmentary unknown views) is a car.
  for (const bool mostly_car : { false, true })
  {
    TrackerConfig cfg;
    cfg.track_unknown = true;
    MultiObjectTracker trk(cfg);
    std::vector<TrackOutput> out;
    for (int k = 0; k < 20; ++k)
    {
      Detection d = car(10.0, 5.0, 0.0);
      const bool as_car = mostly_car ? (k % 4 != 0) : (k % 5 == 0);
      d.label = as_car ? kClassCar : kClassUnknown;
      out = trk.update(100.0 + k * kDt, { d });
    }
    ASSERT_EQ(out.size(), 1u);
    EXPECT_EQ(out[0].label, mostly_car ? kClassCar : kClassUnknown) << "mostly_car " << mostly_car;
    // min_class_share 0 restores "any known vote wins".
    cfg.min_class_share = 0.0;
    trk.setConfig(cfg);
    out = trk.update(100.0 + 20 * kDt, { car(10.0, 5.0, 0.0) });
    ASSERT_EQ(out.size(), 1u);
    EXPECT_EQ(out[0].label, kClassCar);
  }
}

TEST(TrackClass, UnknownDetectionsAreNotTrackedByDefault)
{
  // A wall fragment detected every sweep as unknown next to a car: only the car gets a track;
  // with track_unknown both do.
  for (const bool track_unknown : { false, true })
  {
    TrackerConfig cfg;
    cfg.track_unknown = track_unknown;
    MultiObjectTracker trk(cfg);
    std::vector<TrackOutput> out;
    for (int k = 0; k < 10; ++k)
    {
      Detection wall = car(0.0, 20.0, 0.0, 8.0, 0.3);
      wall.label = kClassUnknown;
      out = trk.update(100.0 + k * kDt, { car(10.0, 0.0, 0.0), wall });
    }
    ASSERT_EQ(out.size(), track_unknown ? 2u : 1u) << "track_unknown " << track_unknown;
    EXPECT_EQ(out[0].label, kClassCar);
  }
}

namespace
{
/// Speed error RMS (m/s) after sweep 20 of a car that drives at 6 m/s and from 3 s on
/// accelerates at 1.5 m/s^2 to 13 m/s, with the default tracker (manoeuvre detection on) and
/// imm_accel_state as given.
struct SpeedError
{
  double rms = 1e9, worst = 1e9;
};

SpeedError acceleratingSpeedError(bool accel_state)
{
  TrackerConfig cfg;
  cfg.imm_accel_state = accel_state;
  MultiObjectTracker trk(cfg);
  const Eigen::Vector3d sensor(0, 0, 1.7);
  double x = 10, v = 6, sum2 = 0, worst = 0;
  int n = 0;
  for (int k = 0; k < 100; ++k)
  {
    const double t = k * kDt;
    const auto out = trk.update(t, { car(x, 3.5, 0) }, sensor);
    if (k > 20 && out.size() == 1)
    {
      const double e = out[0].velocity.x() - v;
      sum2 += e * e;
      worst = std::max(worst, std::abs(e));
      ++n;
    }
    const double a = (t >= 3.0 && v < 13.0) ? 1.5 : 0.0;
    x += v * kDt + 0.5 * a * kDt * kDt;
    v = std::min(13.0, v + a * kDt);
  }
  return n ? SpeedError{ std::sqrt(sum2 / n), worst } : SpeedError{};
}

/// steadySpeedRms() with the default tracker but for imm_accel_state.
double steadySpeedRms(bool accel_state, double speed)
{
  TrackerConfig cfg;
  cfg.imm_accel_state = accel_state;
  return steadySpeedRms(cfg, speed);
}
}  // namespace

TEST(TrackerScenario, ImmWithAccelerationStateFollowsAnAcceleratingCarAndKeepsSteadyCarsSteady)
{
  // The CTRV filter lags a steady acceleration until its manoeuvre detection fires, again and
  // again (a saw tooth); CTRA's acceleration state, decaying with ctra_accel_time, lags less.
  const SpeedError ctrv = acceleratingSpeedError(false), ctra = acceleratingSpeedError(true);
  std::printf("accelerating 1.5 m/s^2, speed error RMS / worst: %.2f / %.2f m/s with CTRV, %.2f / %.2f with CTRA "
              "(imm_accel_state)\n", ctrv.rms, ctrv.worst, ctra.rms, ctra.worst);
  EXPECT_LT(ctra.rms, ctrv.rms);
  EXPECT_LT(ctra.worst, 0.85 * ctrv.worst);
  const double steady_ctrv = steadySpeedRms(false, 13.0), steady_ctra = steadySpeedRms(true, 13.0);
  std::printf("13 m/s with 0.1 m noise, speed error RMS: %.3f / %.3f m/s\n", steady_ctrv, steady_ctra);
  EXPECT_LT(steady_ctra, 0.3);
  EXPECT_LT(steadySpeedRms(true, 0.0), 0.2);  // parked
}

TEST(TrackerScenario, AMissedAcceleratingCarCoastsAtItsSpeed)
{
  // A car accelerating at 2 m/s^2 (CTRA) is missed for three sweeps: with
  // ctra_coast_constant_speed its coasting speed stays what it was at the last detection; without,
  // the acceleration goes on raising it.
  auto speedGain = [](bool coast) {
    TrackerConfig cfg;
    cfg.imm_accel_state = true;
    cfg.ctra_coast_constant_speed = coast;
    MultiObjectTracker trk(cfg);
    const Eigen::Vector3d sensor(0, 0, 1.7);
    double before = 0, after = 0;
    for (int k = 0; k < 44; ++k)
    {
      const double t = k * kDt;
      std::vector<Detection> dets;
      if (k < 40)
        dets.push_back(car(10 + 5 * t + t * t, 3.5, 0));
      const auto out = trk.update(t, dets, sensor);
      if (k < 30)
        continue;
      EXPECT_EQ(out.size(), 1u);
      if (out.empty())
        return 1e9;
      (k == 39 ? before : after) = out[0].velocity.norm();
    }
    return after - before;
  };
  const double on = speedGain(true), off = speedGain(false);
  std::printf("3 missed sweeps at 2 m/s^2: coasting speed gain %.3f m/s with the rule, %.3f without\n", on, off);
  EXPECT_LT(std::abs(on), 0.1);
  EXPECT_GT(off, 0.15);
  EXPECT_LT(std::abs(on), 0.5 * off);
}

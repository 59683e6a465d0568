/**
 * ClusteringNodelet: clusters the non-ground points, fits an oriented box to every cluster,
 * classifies it by size and publishes one DetectedObjectArray per sweep (also for an empty
 * sweep, so that every sweep in gives one message out). The coloured cluster cloud and the
 * markers are only built when somebody listens. Box heights are the points' z extent; with
 * use_ground_grid they are measured from the local ground of the ground stage's ground_grid of
 * the same sweep (it arrives first), and a sweep without one is counted in diagnostics.
 */
#include <dynamic_reconfigure/server.h>
#include <nodelet/nodelet.h>
#include <pcl_conversions/pcl_conversions.h>
#include <pcl_ros/point_cloud.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>
#include <visualization_msgs/MarkerArray.h>

#include <deque>
#include <memory>
#include <vector>

#include "lidar_tracking/ClusteringConfig.h"
#include "lidar_tracking/DetectedObjectArray.h"
#include "lidar_tracking/GroundGrid.h"
#include "lidar_tracking/core/box_fitting.h"
#include "lidar_tracking/core/clustering.h"
#include "lidar_tracking/nodelets/param_helpers.h"
#include "lidar_tracking/nodelets/stage_diagnostics.h"
#include "lidar_tracking/ros/object_conversion.h"

namespace lidar_tracking
{
class ClusteringNodelet : public nodelet::Nodelet
{
private:
  using ColorCloud = pcl::PointCloud<pcl::PointXYZRGB>;

  void onInit() override
  {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    applyMemoryParam(pnh);
    std::string method = "euclidean_grid";
    pnh.param("method", method, method);
    if (!parseClusterMethod(method, cfg_.method))
      NODELET_ERROR("method '%s' is unknown (known: euclidean_grid, dbscan); using euclidean_grid", method.c_str());
    cfg_.tolerance = paramFloat(pnh, "tolerance", cfg_.tolerance);
    cfg_.range_factor = paramFloat(pnh, "range_factor", cfg_.range_factor);
    cfg_.scan_line_max_step = paramFloat(pnh, "scan_line_max_step", cfg_.scan_line_max_step);
    cfg_.scan_line_range_factor = paramFloat(pnh, "scan_line_range_factor", cfg_.scan_line_range_factor);
    cfg_.scan_line_step_tolerance = paramFloat(pnh, "scan_line_step_tolerance", cfg_.scan_line_step_tolerance);
    pnh.param("scan_line_max_points", cfg_.scan_line_max_points, cfg_.scan_line_max_points);
    cfg_.dbscan_eps = paramFloat(pnh, "dbscan_eps", cfg_.dbscan_eps);
    pnh.param("dbscan_min_points", cfg_.dbscan_min_points, cfg_.dbscan_min_points);
    pnh.param("min_points", cfg_.min_points, cfg_.min_points);
    pnh.param("max_points", cfg_.max_points, cfg_.max_points);
    const std::string problem = validate(cfg_);
    if (!problem.empty())
    {
      NODELET_ERROR("invalid parameters (%s); falling back to the defaults", problem.c_str());
      cfg_ = ClusterConfig();
    }
    classifier_.split_clustering = cfg_;  // split_merged_vehicles clusters again as the clustering does
    pnh.param("keep_unknown", classifier_.keep_unknown, classifier_.keep_unknown);
    pnh.param("join_unknown_fragments", classifier_.join_unknown_fragments, classifier_.join_unknown_fragments);
    pnh.param("split_merged_vehicles", classifier_.split_merged_vehicles, classifier_.split_merged_vehicles);
    pnh.param("split_min_points", classifier_.split_min_points, classifier_.split_min_points);
    pnh.param("split_max_points", classifier_.split_max_points, classifier_.split_max_points);
    classifier_.merge_gap_shadow = paramFloat(pnh, "merge_gap_shadow", classifier_.merge_gap_shadow);
    classifier_.shadowed_person_min_range =
        paramFloat(pnh, "shadowed_person_min_range", classifier_.shadowed_person_min_range);
    pnh.param("person_before_roof_line", classifier_.person_before_roof_line, classifier_.person_before_roof_line);
    classifier_.merge_gap_shadow_range_factor =
        paramFloat(pnh, "merge_gap_shadow_range_factor", classifier_.merge_gap_shadow_range_factor);
    classifier_.fragment_pair_min_length =
        paramFloat(pnh, "fragment_pair_min_length", classifier_.fragment_pair_min_length);
    classifier_.line_join_max_gap = paramFloat(pnh, "line_join_max_gap", classifier_.line_join_max_gap);
    classifier_.line_join_max_width = paramFloat(pnh, "line_join_max_width", classifier_.line_join_max_width);
    classifier_.line_join_long_max_width =
        paramFloat(pnh, "line_join_long_max_width", classifier_.line_join_long_max_width);
    pnh.param("line_join_stubs", classifier_.line_join_stubs, classifier_.line_join_stubs);
    classifier_.hidden_end_max_gap = paramFloat(pnh, "hidden_end_max_gap", classifier_.hidden_end_max_gap);
    classifier_.vehicle_min_base_fraction = paramFloat(pnh, "vehicle_min_base_fraction", classifier_.vehicle_min_base_fraction);
    classifier_.vehicle_base_max_length = paramFloat(pnh, "vehicle_base_max_length", classifier_.vehicle_base_max_length);
    classifier_.vehicle_min_points_height = paramFloat(pnh, "vehicle_min_points_height", classifier_.vehicle_min_points_height);
    classifier_.vehicle_min_high_fraction =
        paramFloat(pnh, "vehicle_min_high_fraction", classifier_.vehicle_min_high_fraction);
    classifier_.person_min_points_height = paramFloat(pnh, "person_min_points_height", classifier_.person_min_points_height);
    classifier_.person_group_min_dip = paramFloat(pnh, "person_group_min_dip", classifier_.person_group_min_dip);
    classifier_.person_fov_margin_deg = paramFloat(pnh, "person_fov_margin_deg", classifier_.person_fov_margin_deg);
    pnh.param("top_cut_as_car", classifier_.top_cut_as_car, classifier_.top_cut_as_car);
    pnh.param("top_cut_as_bus", classifier_.top_cut_as_bus, classifier_.top_cut_as_bus);
    pnh.param("top_cut_min_points", classifier_.top_cut_min_points, classifier_.top_cut_min_points);
    pnh.param("end_face_as_car", classifier_.end_face_as_car, classifier_.end_face_as_car);
    classifier_.end_face_max_depth = paramFloat(pnh, "end_face_max_depth", classifier_.end_face_max_depth);
    classifier_.end_face_max_height = paramFloat(pnh, "end_face_max_height", classifier_.end_face_max_height);
    classifier_.end_face_length = paramFloat(pnh, "end_face_length", classifier_.end_face_length);
    classifier_.truck_face_length = paramFloat(pnh, "truck_face_length", classifier_.truck_face_length);
    classifier_.truck_face_min_height = paramFloat(pnh, "truck_face_min_height", classifier_.truck_face_min_height);
    classifier_.end_face_flat_top_fraction =
        paramFloat(pnh, "end_face_flat_top_fraction", classifier_.end_face_flat_top_fraction);
    classifier_.end_face_far_range = paramFloat(pnh, "end_face_far_range", classifier_.end_face_far_range);
    classifier_.end_face_far_min_points_height =
        paramFloat(pnh, "end_face_far_min_points_height", classifier_.end_face_far_min_points_height);
    classifier_.end_face_far_min_base_fraction =
        paramFloat(pnh, "end_face_far_min_base_fraction", classifier_.end_face_far_min_base_fraction);
    classifier_.pole_split_max_width = paramFloat(pnh, "pole_split_max_width", classifier_.pole_split_max_width);
    pnh.param("split_pole_from_piece", classifier_.split_pole_from_piece, classifier_.split_pole_from_piece);
    classifier_.stepped_end_max_depth = paramFloat(pnh, "stepped_end_max_depth", classifier_.stepped_end_max_depth);
    pnh.param("stepped_end_one_cluster", classifier_.stepped_end_one_cluster, classifier_.stepped_end_one_cluster);
    pnh.param("grazing_side_as_car", classifier_.grazing_side_as_car, classifier_.grazing_side_as_car);
    classifier_.grazing_side_max_range = paramFloat(pnh, "grazing_side_max_range", classifier_.grazing_side_max_range);
    classifier_.grazing_side_min_length = paramFloat(pnh, "grazing_side_min_length", classifier_.grazing_side_min_length);
    classifier_.grazing_side_width = paramFloat(pnh, "grazing_side_width", classifier_.grazing_side_width);
    classifier_.absorb_margin = paramFloat(pnh, "absorb_margin", classifier_.absorb_margin);
    pnh.param("absorb_max_points", classifier_.absorb_max_points, classifier_.absorb_max_points);
    classifier_.absorb_max_extent = paramFloat(pnh, "absorb_max_extent", classifier_.absorb_max_extent);
    classifier_.absorb_far_min_range = paramFloat(pnh, "absorb_far_min_range", classifier_.absorb_far_min_range);
    classifier_.absorb_margin_range_factor =
        paramFloat(pnh, "absorb_margin_range_factor", classifier_.absorb_margin_range_factor);
    classifier_.absorb_far_max_width = paramFloat(pnh, "absorb_far_max_width", classifier_.absorb_far_max_width);
    pnh.param("absorb_inside", classifier_.absorb_inside, classifier_.absorb_inside);
    readBounds(pnh, "car_bounds", classifier_.car);
    readBounds(pnh, "truck_bounds", classifier_.truck);
    readBounds(pnh, "bus_bounds", classifier_.bus);
    readBounds(pnh, "cyclist_bounds", classifier_.cyclist);
    readBounds(pnh, "pedestrian_bounds", classifier_.pedestrian);
    angle_step_deg_ = paramFloat(pnh, "box_angle_step_deg", angle_step_deg_);
    merge_gap_ = paramFloat(pnh, "merge_gap", merge_gap_);
    merge_gap_range_factor_ = paramFloat(pnh, "merge_gap_range_factor", merge_gap_range_factor_);
    pnh.param("use_ground_grid", use_ground_grid_, use_ground_grid_);
    classifier_.ground_search_radius = paramFloat(pnh, "ground_search_radius", classifier_.ground_search_radius);
    classifier_.ground_fallback_radius = paramFloat(pnh, "ground_fallback_radius", classifier_.ground_fallback_radius);
    // Distances and angles that must be >= 0: an invalid one is reported and takes its default.
    const ClassifierConfig defaults;
    const auto nonNegative = [&](const char* name, float& value, float fallback, const char* zero) {
      if (value >= 0.0f)
        return;
      NODELET_ERROR("%s must be >= 0%s; using %g", name, zero, fallback);
      value = fallback;
    };
    nonNegative("ground_search_radius", classifier_.ground_search_radius, defaults.ground_search_radius, "");
    nonNegative("ground_fallback_radius", classifier_.ground_fallback_radius, defaults.ground_fallback_radius, " (0 = none)");
    nonNegative("merge_gap_shadow", classifier_.merge_gap_shadow, defaults.merge_gap_shadow, " (0 = off)");
    nonNegative("shadowed_person_min_range", classifier_.shadowed_person_min_range,
                defaults.shadowed_person_min_range, " (0 = off)");
    nonNegative("merge_gap_shadow_range_factor", classifier_.merge_gap_shadow_range_factor,
                defaults.merge_gap_shadow_range_factor, " (0 = merge_gap_shadow at any range)");
    nonNegative("fragment_pair_min_length", classifier_.fragment_pair_min_length, defaults.fragment_pair_min_length,
                " (0 = off)");
    nonNegative("line_join_max_gap", classifier_.line_join_max_gap, defaults.line_join_max_gap, " (0 = off)");
    nonNegative("line_join_max_width", classifier_.line_join_max_width, defaults.line_join_max_width, "");
    nonNegative("line_join_long_max_width", classifier_.line_join_long_max_width, defaults.line_join_long_max_width, "");
    nonNegative("hidden_end_max_gap", classifier_.hidden_end_max_gap, defaults.hidden_end_max_gap, " (0 = off)");
    nonNegative("person_fov_margin_deg", classifier_.person_fov_margin_deg, defaults.person_fov_margin_deg, " (0 = off)");
    nonNegative("person_group_min_dip", classifier_.person_group_min_dip, defaults.person_group_min_dip, " (0 = off)");
    int queue = 10;
    pnh.param("queue_size", queue, queue);
    reconfigure_ = std::make_unique<dynamic_reconfigure::Server<ClusteringConfig>>(pnh);
    reconfigure_->setCallback([this](ClusteringConfig& c, uint32_t) { reconfigure(c); });
    diagnostics_ = std::make_unique<StageDiagnostics>(nh, pnh, getName());
    pub_objects_ = nh.advertise<DetectedObjectArray>("detections", queue);
    pub_clusters_ = nh.advertise<ColorCloud>("clusters", queue);
    pub_markers_ = nh.advertise<visualization_msgs::MarkerArray>("detection_markers", queue);
    sub_ = nh.subscribe<Cloud>("points_roi", queue, &ClusteringNodelet::callback, this);
    if (use_ground_grid_)
      sub_grid_ = nh.subscribe<lidar_tracking::GroundGrid>("ground_grid", queue, &ClusteringNodelet::gridCallback, this);
  }

  /// Keeps the last few grids; the cloud of the same stamp comes after its grid.
  void gridCallback(const boost::shared_ptr<const lidar_tracking::GroundGrid>& grid)
  {
    grids_.push_back(grid);
    while (grids_.size() > kGridsKept)
      grids_.pop_front();
  }

  /// The ground grid of @p cloud's sweep, or null (counted, throttled warning) without one.
  const GroundHeightGrid* groundFor(const Cloud& cloud)
  {
    if (!use_ground_grid_)
      return nullptr;
    const ros::Time stamp = pcl_conversions::fromPCL(cloud.header).stamp;
    for (auto it = grids_.rbegin(); it != grids_.rend(); ++it)
      if ((*it)->header.stamp == stamp)
      {
        if ((*it)->header.frame_id != cloud.header.frame_id)
        {
          NODELET_WARN_THROTTLE(5.0, "ground_grid in frame '%s' but the cloud in '%s'; box heights from the points",
                                (*it)->header.frame_id.c_str(), cloud.header.frame_id.c_str());
          break;
        }
        if (!fromMsg(**it, grid_))
        {
          NODELET_ERROR_THROTTLE(5.0, "malformed ground_grid (%u x %u cells, %zu heights, resolution %g); box heights "
                                 "from the points", (*it)->width, (*it)->height, (*it)->heights.size(),
                                 (*it)->resolution);
          break;
        }
        return &grid_;
      }
    diagnostics_->count("sweeps without ground grid");
    if (!grids_.empty())
      NODELET_WARN_THROTTLE(5.0, "no ground_grid for the sweep at %.3f; box heights from the points' z extent",
                            stamp.toSec());
    else
      NODELET_INFO_ONCE("no ground_grid received (ground stage off?); box heights are the points' z extent");
    return nullptr;
  }

  /// Reads a class's size bounds [min_length, max_length, min_width, max_width, min_height,
  /// max_height] (m); a malformed list is reported and the defaults kept.
  void readBounds(const ros::NodeHandle& pnh, const std::string& name, ClassBounds& b)
  {
    std::vector<double> v;
    if (!pnh.getParam(name, v))
      return;
    if (v.size() != 6 || v[0] > v[1] || v[2] > v[3] || v[4] > v[5] || v[0] < 0 || v[2] < 0 || v[4] < 0)
    {
      NODELET_ERROR("%s must be [min_length, max_length, min_width, max_width, min_height, max_height] with "
                    "0 <= min <= max; keeping the defaults", name.c_str());
      return;
    }
    b = ClassBounds{ float(v[0]), float(v[1]), float(v[2]), float(v[3]), float(v[4]), float(v[5]) };
  }

  /// Applies @p c, or on an invalid combination keeps the current values and reports them back.
  void reconfigure(ClusteringConfig& c)
  {
    ClusterConfig next = cfg_;
    next.tolerance = static_cast<float>(c.tolerance);
    next.range_factor = static_cast<float>(c.range_factor);
    next.scan_line_max_step = static_cast<float>(c.scan_line_max_step);
    next.scan_line_range_factor = static_cast<float>(c.scan_line_range_factor);
    next.scan_line_step_tolerance = static_cast<float>(c.scan_line_step_tolerance);
    next.scan_line_max_points = c.scan_line_max_points;
    next.dbscan_eps = static_cast<float>(c.dbscan_eps);
    next.dbscan_min_points = c.dbscan_min_points;
    next.min_points = c.min_points;
    next.max_points = c.max_points;
    const std::string problem = validate(next);
    if (!problem.empty())
    {
      NODELET_ERROR("reconfigure: %s; keeping the current parameters", problem.c_str());
      c.tolerance = cfg_.tolerance;
      c.range_factor = cfg_.range_factor;
      c.scan_line_max_step = cfg_.scan_line_max_step;
      c.scan_line_range_factor = cfg_.scan_line_range_factor;
      c.scan_line_step_tolerance = cfg_.scan_line_step_tolerance;
      c.scan_line_max_points = cfg_.scan_line_max_points;
      c.dbscan_eps = cfg_.dbscan_eps;
      c.dbscan_min_points = cfg_.dbscan_min_points;
      c.min_points = cfg_.min_points;
      c.max_points = cfg_.max_points;
      return;
    }
    cfg_ = next;
    classifier_.split_clustering = cfg_;
    classifier_.keep_unknown = c.keep_unknown;
    classifier_.join_unknown_fragments = c.join_unknown_fragments;
    classifier_.split_merged_vehicles = c.split_merged_vehicles;
    classifier_.split_min_points = c.split_min_points;
    classifier_.split_max_points = c.split_max_points;
    classifier_.merge_gap_shadow = static_cast<float>(c.merge_gap_shadow);
    classifier_.shadowed_person_min_range = static_cast<float>(c.shadowed_person_min_range);
    classifier_.person_before_roof_line = c.person_before_roof_line;
    classifier_.merge_gap_shadow_range_factor = static_cast<float>(c.merge_gap_shadow_range_factor);
    classifier_.fragment_pair_min_length = static_cast<float>(c.fragment_pair_min_length);
    classifier_.line_join_max_gap = static_cast<float>(c.line_join_max_gap);
    classifier_.line_join_max_width = static_cast<float>(c.line_join_max_width);
    classifier_.line_join_long_max_width = static_cast<float>(c.line_join_long_max_width);
    classifier_.line_join_stubs = c.line_join_stubs;
    classifier_.hidden_end_max_gap = static_cast<float>(c.hidden_end_max_gap);
    classifier_.vehicle_min_base_fraction = static_cast<float>(c.vehicle_min_base_fraction);
    classifier_.vehicle_base_max_length = static_cast<float>(c.vehicle_base_max_length);
    classifier_.vehicle_min_points_height = static_cast<float>(c.vehicle_min_points_height);
    classifier_.vehicle_min_high_fraction = static_cast<float>(c.vehicle_min_high_fraction);
    classifier_.person_min_points_height = static_cast<float>(c.person_min_points_height);
    classifier_.person_group_min_dip = static_cast<float>(c.person_group_min_dip);
    classifier_.person_fov_margin_deg = static_cast<float>(c.person_fov_margin_deg);
    classifier_.top_cut_as_car = c.top_cut_as_car;
    classifier_.top_cut_as_bus = c.top_cut_as_bus;
    classifier_.top_cut_min_points = c.top_cut_min_points;
    classifier_.end_face_as_car = c.end_face_as_car;
    classifier_.end_face_max_depth = static_cast<float>(c.end_face_max_depth);
    classifier_.end_face_max_height = static_cast<float>(c.end_face_max_height);
    classifier_.end_face_length = static_cast<float>(c.end_face_length);
    classifier_.truck_face_length = static_cast<float>(c.truck_face_length);
    classifier_.truck_face_min_height = static_cast<float>(c.truck_face_min_height);
    classifier_.end_face_flat_top_fraction = static_cast<float>(c.end_face_flat_top_fraction);
    classifier_.end_face_far_range = static_cast<float>(c.end_face_far_range);
    classifier_.end_face_far_min_points_height = static_cast<float>(c.end_face_far_min_points_height);
    classifier_.end_face_far_min_base_fraction = static_cast<float>(c.end_face_far_min_base_fraction);
    classifier_.pole_split_max_width = static_cast<float>(c.pole_split_max_width);
    classifier_.split_pole_from_piece = c.split_pole_from_piece;
    classifier_.stepped_end_max_depth = static_cast<float>(c.stepped_end_max_depth);
    classifier_.stepped_end_one_cluster = c.stepped_end_one_cluster;
    classifier_.grazing_side_as_car = c.grazing_side_as_car;
    classifier_.grazing_side_max_range = static_cast<float>(c.grazing_side_max_range);
    classifier_.grazing_side_min_length = static_cast<float>(c.grazing_side_min_length);
    classifier_.grazing_side_width = static_cast<float>(c.grazing_side_width);
    classifier_.absorb_margin = static_cast<float>(c.absorb_margin);
    classifier_.absorb_max_points = c.absorb_max_points;
    classifier_.absorb_max_extent = static_cast<float>(c.absorb_max_extent);
    classifier_.absorb_far_min_range = static_cast<float>(c.absorb_far_min_range);
    classifier_.absorb_margin_range_factor = static_cast<float>(c.absorb_margin_range_factor);
    classifier_.absorb_far_max_width = static_cast<float>(c.absorb_far_max_width);
    classifier_.absorb_inside = c.absorb_inside;
    angle_step_deg_ = static_cast<float>(c.box_angle_step_deg);
    merge_gap_ = static_cast<float>(c.merge_gap);
    merge_gap_range_factor_ = static_cast<float>(c.merge_gap_range_factor);
    classifier_.ground_search_radius = static_cast<float>(c.ground_search_radius);
    classifier_.ground_fallback_radius = static_cast<float>(c.ground_fallback_radius);
  }

  void callback(const CloudConstPtr& cloud)
  {
    diagnostics_->tick();
    const Stopwatch watch;
    try
    {
      cluster(*cloud, cfg_, clusters_);
      detectObjects(*cloud, clusters_, classifier_, angle_step_deg_, merge_gap_, boxes_, merge_gap_range_factor_,
                    groundFor(*cloud));
      boost::shared_ptr<DetectedObjectArray> objects(new DetectedObjectArray);
      objects->header = pcl_conversions::fromPCL(cloud->header);
      std::vector<int> kept;  // index into clusters_ of each published object
      for (std::size_t c = 0; c < clusters_.size(); ++c)
      {
        DetectedObject obj;
        obj.label = boxes_[c].label;
        obj.label_confidence = boxes_[c].confidence;
        if (obj.label == kClassUnknown && !classifier_.keep_unknown)
          continue;
        obj.id = next_id_++;
        toMsg(boxes_[c].box, obj);
        objects->objects.push_back(obj);
        kept.push_back(static_cast<int>(c));
      }
      pub_objects_.publish(objects);
      diagnostics_->processed(watch.ms());
      if (pub_clusters_.getNumSubscribers() > 0)
        publishClusterCloud(*cloud, kept, *objects);
      if (pub_markers_.getNumSubscribers() > 0)
        publishMarkers(*objects);
    }
    catch (const std::exception& e)
    {
      NODELET_ERROR_THROTTLE(1.0, "failed to cluster cloud: %s", e.what());
      diagnostics_->dropped(e.what());
    }
  }

  void publishClusterCloud(const Cloud& cloud, const std::vector<int>& kept, const DetectedObjectArray& objects)
  {
    boost::shared_ptr<ColorCloud> colored(new ColorCloud);
    colored->header = cloud.header;
    for (std::size_t k = 0; k < kept.size(); ++k)
    {
      const std_msgs::ColorRGBA c = colorForId(objects.objects[k].id);
      for (int i : clusters_[kept[k]])
      {
        pcl::PointXYZRGB p;
        p.x = cloud.points[i].x;
        p.y = cloud.points[i].y;
        p.z = cloud.points[i].z;
        p.r = static_cast<uint8_t>(255 * c.r);
        p.g = static_cast<uint8_t>(255 * c.g);
        p.b = static_cast<uint8_t>(255 * c.b);
        colored->points.push_back(p);
      }
    }
    colored->width = static_cast<uint32_t>(colored->points.size());
    colored->height = 1;
    pub_clusters_.publish(boost::shared_ptr<const ColorCloud>(colored));
  }

  void publishMarkers(const DetectedObjectArray& objects)
  {
    visualization_msgs::MarkerArray markers;
    visualization_msgs::Marker clear;
    clear.action = visualization_msgs::Marker::DELETEALL;
    markers.markers.push_back(clear);
    for (const auto& o : objects.objects)
    {
      visualization_msgs::Marker m;
      m.header = objects.header;
      m.ns = "detections";
      m.id = static_cast<int>(o.id % 1000000);
      m.type = visualization_msgs::Marker::CUBE;
      m.pose = o.pose;
      m.scale = o.dimensions;
      m.color = colorForId(o.label * 7, 0.4f);
      if (o.label == kClassUnknown)  // unknown clusters in translucent grey
        m.color.r = m.color.g = m.color.b = 0.7f, m.color.a = 0.3f;
      markers.markers.push_back(m);
    }
    pub_markers_.publish(markers);
  }

  ClusterConfig cfg_;
  ClassifierConfig classifier_;
  float angle_step_deg_ = 1.0f;
  float merge_gap_ = 0.8f;
  float merge_gap_range_factor_ = 0.06f;
  std::vector<ClassifiedBox> boxes_;
  uint32_t next_id_ = 1;
  Clusters clusters_;
  bool use_ground_grid_ = true;
  // Both subscriptions run on this nodelet's single-threaded queue: no lock needed.
  static constexpr std::size_t kGridsKept = 8;
  std::deque<boost::shared_ptr<const lidar_tracking::GroundGrid>> grids_;
  GroundHeightGrid grid_;
  std::unique_ptr<dynamic_reconfigure::Server<ClusteringConfig>> reconfigure_;
  std::unique_ptr<StageDiagnostics> diagnostics_;
  ros::Subscriber sub_, sub_grid_;
  ros::Publisher pub_objects_, pub_clusters_, pub_markers_;
};
}  // namespace lidar_tracking

PLUGINLIB_EXPORT_CLASS(lidar_tracking::ClusteringNodelet, nodelet::Nodelet)

/**
 * TrackerNodelet: turns per-sweep detections into tracks over ground. Detections are moved into
 * the fixed frame through tf2 at the sweep's own stamp (a sweep waits up to tf_timeout seconds
 * for its transform; one whose transform never comes is dropped and counted), so the tracks'
 * velocities are over ground and the ego's own motion is compensated.
 */
#include <dynamic_reconfigure/server.h>
#include <geometry_msgs/TransformStamped.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>
#include <tf2_eigen/tf2_eigen.h>
#include <tf2_ros/transform_listener.h>
#include <visualization_msgs/MarkerArray.h>

#include <deque>
#include <map>
#include <memory>
#include <mutex>

#include <nav_msgs/OccupancyGrid.h>

#include "lidar_tracking/DetectedObjectArray.h"
#include "lidar_tracking/TrackerNodeletConfig.h"
#include "lidar_tracking/TrackedObjectArray.h"
#include "lidar_tracking/nodelets/param_helpers.h"
#include "lidar_tracking/nodelets/stage_diagnostics.h"
#include "lidar_tracking/nodelets/transform_wait_queue.h"
#include "lidar_tracking/ros/drivable_area_conversion.h"
#include "lidar_tracking/ros/object_conversion.h"
#include "lidar_tracking/tracking/multi_object_tracker.h"

namespace lidar_tracking
{
class TrackerNodelet : public nodelet::Nodelet
{
private:
  void onInit() override
  {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    applyMemoryParam(pnh);
    fixed_frame_ = paramFrame(pnh, "fixed_frame", "odom");
    base_frame_ = paramFrame(pnh, "base_frame", "base_link");
    TrackerConfig cfg;
    std::string model = "imm";
    pnh.param("motion_model", model, model);
    if (!parseModel(model, cfg.model))
      NODELET_ERROR("motion_model '%s' is unknown (static, cv, ca, ctrv, imm); using imm", model.c_str());
    pnh.param("confirm_hits", cfg.confirm_hits, cfg.confirm_hits);
    pnh.param("map_confirm_hits", cfg.map_confirm_hits, cfg.map_confirm_hits);
    pnh.param("map_confirm_moving_travel", cfg.map_confirm_moving_travel, cfg.map_confirm_moving_travel);
    pnh.param("map_alone_hits", cfg.map_alone_hits, cfg.map_alone_hits);
    pnh.param("map_alone_margin", cfg.map_alone_margin, cfg.map_alone_margin);
    pnh.param("map_alone_min_points", cfg.map_alone_min_points, cfg.map_alone_min_points);
    pnh.param("map_alone_max_speed", cfg.map_alone_max_speed, cfg.map_alone_max_speed);
    pnh.param("max_misses", cfg.max_misses, cfg.max_misses);
    pnh.param("tentative_max_misses", cfg.tentative_max_misses, cfg.tentative_max_misses);
    pnh.param("map_tentative_max_misses", cfg.map_tentative_max_misses, cfg.map_tentative_max_misses);
    pnh.param("map_moving_tentative_max_misses", cfg.map_moving_tentative_max_misses, cfg.map_moving_tentative_max_misses);
    pnh.param("small_views_keep_heading", cfg.small_views_keep_heading, cfg.small_views_keep_heading);
    pnh.param("vehicle_max_curvature", cfg.vehicle_max_curvature, cfg.vehicle_max_curvature);
    pnh.param("still_merged_views", cfg.still_merged_views, cfg.still_merged_views);
    pnh.param("merge_still_duplicates", cfg.merge_still_duplicates, cfg.merge_still_duplicates);
    pnh.param("map_birth_overlap_depth", cfg.map_birth_overlap_depth, cfg.map_birth_overlap_depth);
    pnh.param("car_max_length", cfg.car_max_length, cfg.car_max_length);
    pnh.param("car_max_width", cfg.car_max_width, cfg.car_max_width);
    pnh.param("map_van_max_length", cfg.map_van_max_length, cfg.map_van_max_length);
    pnh.param("map_van_length_tolerance", cfg.map_van_length_tolerance, cfg.map_van_length_tolerance);
    pnh.param("still_max_misses", cfg.still_max_misses, cfg.still_max_misses);
    pnh.param("still_speed", cfg.still_speed, cfg.still_speed);
    pnh.param("stationary_max_travel", cfg.stationary_max_travel, cfg.stationary_max_travel);
    pnh.param("gate_chi2", cfg.gate_chi2, cfg.gate_chi2);
    pnh.param("max_gate_distance", cfg.max_gate_distance, cfg.max_gate_distance);
    pnh.param("min_gate_distance", cfg.min_gate_distance, cfg.min_gate_distance);
    pnh.param("max_dt", cfg.max_dt, cfg.max_dt);
    pnh.param("publish_tentative", cfg.publish_tentative, cfg.publish_tentative);
    pnh.param("min_class_share", cfg.min_class_share, cfg.min_class_share);
    pnh.param("cyclist_min_travel", cfg.cyclist_min_travel, cfg.cyclist_min_travel);
    pnh.param("misaligned_view_deg", cfg.misaligned_view_deg, cfg.misaligned_view_deg);
    pnh.param("lost_max_age", cfg.lost_max_age, cfg.lost_max_age);
    pnh.param("lost_gate", cfg.lost_gate, cfg.lost_gate);
    pnh.param("lost_max_travel", cfg.lost_max_travel, cfg.lost_max_travel);
    pnh.param("lost_moving_max_age", cfg.lost_moving_max_age, cfg.lost_moving_max_age);
    pnh.param("lost_moving_gate", cfg.lost_moving_gate, cfg.lost_moving_gate);
    pnh.param("maneuver_nis", cfg.maneuver_nis, cfg.maneuver_nis);
    pnh.param("maneuver_accel_scale", cfg.maneuver_accel_scale, cfg.maneuver_accel_scale);
    pnh.param("maneuver_cusum", cfg.maneuver_cusum, cfg.maneuver_cusum);
    pnh.param("maneuver_cusum_drift", cfg.maneuver_cusum_drift, cfg.maneuver_cusum_drift);
    pnh.param("track_unknown", cfg.track_unknown, cfg.track_unknown);
    pnh.param("road_boxes_as_cars", cfg.road_boxes_as_cars, cfg.road_boxes_as_cars);
    pnh.param("drop_people_in_vehicles", cfg.drop_people_in_vehicles, cfg.drop_people_in_vehicles);
    pnh.param("vehicle_partial_views", cfg.vehicle_partial_views, cfg.vehicle_partial_views);
    pnh.param("partial_view_margin", cfg.partial_view_margin, cfg.partial_view_margin);
    pnh.param("moving_views_ungated", cfg.moving_views_ungated, cfg.moving_views_ungated);
    pnh.param("moving_boxes_ungated", cfg.moving_boxes_ungated, cfg.moving_boxes_ungated);
    pnh.param("partial_view_max_height", cfg.partial_view_max_height, cfg.partial_view_max_height);
    pnh.param("vehicle_unknown_views", cfg.vehicle_unknown_views, cfg.vehicle_unknown_views);
    pnh.param("moving_unknown_min_length", cfg.moving_unknown_min_length, cfg.moving_unknown_min_length);
    pnh.param("moving_unknown_min_track_length", cfg.moving_unknown_min_track_length,
              cfg.moving_unknown_min_track_length);
    pnh.param("vehicle_min_length", cfg.vehicle_min_length, cfg.vehicle_min_length);
    pnh.param("vehicle_min_width", cfg.vehicle_min_width, cfg.vehicle_min_width);
    // Noise model (start-up only): measurement and process standard deviations.
    pnh.param("meas_pos_std", cfg.meas_pos_std, cfg.meas_pos_std);
    pnh.param("meas_yaw_std", cfg.meas_yaw_std, cfg.meas_yaw_std);
    pnh.param("partial_view_area_ratio", cfg.partial_view_area_ratio, cfg.partial_view_area_ratio);
    pnh.param("partial_view_noise_scale", cfg.partial_view_noise_scale, cfg.partial_view_noise_scale);
    pnh.param("accel_std", cfg.accel_std, cfg.accel_std);
    pnh.param("yaw_accel_std", cfg.yaw_accel_std, cfg.yaw_accel_std);
    pnh.param("imm_agile_accel_scale", cfg.imm_agile_accel_scale, cfg.imm_agile_accel_scale);
    pnh.param("imm_agile_switch_time", cfg.imm_agile_switch_time, cfg.imm_agile_switch_time);
    pnh.param("imm_accel_state", cfg.imm_accel_state, cfg.imm_accel_state);
    pnh.param("ctra_jerk_std", cfg.ctra_jerk_std, cfg.ctra_jerk_std);
    pnh.param("ctra_accel_time", cfg.ctra_accel_time, cfg.ctra_accel_time);
    pnh.param("ctra_coast_constant_speed", cfg.ctra_coast_constant_speed, cfg.ctra_coast_constant_speed);
    pnh.param("ctra_partial_hold_accel", cfg.ctra_partial_hold_accel, cfg.ctra_partial_hold_accel);
    if (cfg.confirm_hits < 1 || cfg.map_confirm_hits < 0 || cfg.map_alone_hits < 0 || !(cfg.map_alone_margin >= 0) || cfg.map_alone_min_points < 0 || !(cfg.map_alone_max_speed >= 0) || cfg.max_misses < 0 || cfg.tentative_max_misses < 1 || cfg.map_tentative_max_misses < 0 || cfg.map_moving_tentative_max_misses < 0 || !(cfg.map_van_max_length >= 0) || !(cfg.map_van_length_tolerance >= 0) || !(cfg.car_max_length >= 0) || !(cfg.car_max_width >= 0) || !(cfg.gate_chi2 > 0) || !(cfg.max_gate_distance > 0) ||
        !(cfg.min_gate_distance >= 0) || !(cfg.maneuver_cusum >= 0) || !(cfg.maneuver_cusum_drift >= 0))
    {
      NODELET_ERROR("invalid tracker parameters (confirm_hits >= 1, map_confirm_hits, map_alone_hits, map_alone_margin, map_alone_min_points and map_alone_max_speed >= 0, max_misses >= 0, tentative_max_misses >= 1, map_tentative_max_misses, map_moving_tentative_max_misses, map_van_max_length, map_van_length_tolerance, car_max_length and car_max_width >= 0, gate_chi2 and "
                    "max_gate_distance > 0, min_gate_distance, maneuver_cusum and maneuver_cusum_drift >= 0); "
                    "using defaults");
      cfg = TrackerConfig();
    }
    tracker_ = std::make_unique<MultiObjectTracker>(cfg);
    // Live tuning keeps the tracks (MultiObjectTracker::setConfig).
    reconfigure_ = std::make_unique<dynamic_reconfigure::Server<TrackerNodeletConfig>>(pnh);
    reconfigure_->setCallback([this](TrackerNodeletConfig& c, uint32_t) { reconfigure(c); });
    pnh.param("trail_length", trail_length_, 20);
    int queue = 20;
    pnh.param("queue_size", queue, queue);

    diagnostics_ = std::make_unique<StageDiagnostics>(nh, pnh, getName());
    // The tf listener comes before the outputs are advertised: a player that starts once
    // `tracks` has a publisher must not send the first transforms before this listener exists
    // (they are not sent again, and the first sweep would wait for them in vain).
    if (!fixed_frame_.empty())
    {
      tf_buffer_ = std::make_unique<tf2_ros::Buffer>(ros::Duration(30.0));
      tf_listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_buffer_, nh);
    }
    pub_tracks_ = nh.advertise<TrackedObjectArray>("tracks", queue);
    pub_markers_ = nh.advertise<visualization_msgs::MarkerArray>("track_markers", queue);
    if (fixed_frame_.empty())
    {
      NODELET_WARN("fixed_frame is empty: tracking in the sensor frame, ego motion is NOT compensated");
      plain_sub_ = nh.subscribe<DetectedObjectArray>("detections", queue,
                                                     [this](const DetectedObjectArrayConstPtr& m) { process(m, nullptr, m->header.stamp); });
      return;
    }
    double tf_timeout = 0.5;
    pnh.param("tf_timeout", tf_timeout, tf_timeout);
    waiting_ = std::make_unique<TransformWaitQueue<DetectedObjectArrayConstPtr>>(
        nh, *tf_buffer_, tf_timeout, static_cast<std::size_t>(queue),
        [](const DetectedObjectArrayConstPtr& m) { return m->header.stamp; },
        [](const DetectedObjectArrayConstPtr& m) { return m->header.frame_id; },
        [this](const DetectedObjectArrayConstPtr& m, const ros::Time& at) { withTransform(m, at); },
        [this](const DetectedObjectArrayConstPtr& m, const std::string& why) {
          diagnostics_->tick();
          diagnostics_->dropped("no transform");
          NODELET_WARN_THROTTLE(2.0, "no transform %s -> %s at %.3f: sweep dropped (%s)", m->header.frame_id.c_str(),
                                fixed_frame_.c_str(), m->header.stamp.toSec(), why.c_str());
        });
    waiting_->setTargetFrame(fixed_frame_);
    pnh.param("offroad_vehicles_unknown", offroad_unknown_, offroad_unknown_);
    // A margin that is not >= 0 falls back to its default with an error; the other one stays.
    const auto margin = [&](const char* name, float fallback) {
      const float m = paramFloat(pnh, name, fallback);
      if (m >= 0.0f)
        return m;
      NODELET_ERROR("%s (%.2f) must be >= 0; using %.1f", name, m, fallback);
      return fallback;
    };
    offroad_margin_ = margin("offroad_margin", offroad_margin_);
    map_confirm_margin_ = margin("map_confirm_margin", map_confirm_margin_);
    const float footprint = paramFloat(pnh, "offroad_min_footprint", offroad_min_footprint_);
    if (footprint >= 0.0f && footprint <= 1.0f)
      offroad_min_footprint_ = footprint;
    else
      NODELET_ERROR("offroad_min_footprint (%.2f) must be in [0, 1]; using %.2f", footprint, offroad_min_footprint_);
    if (offroad_unknown_)
      map_sub_ = nh.subscribe<nav_msgs::OccupancyGrid>("drivable_area", 1, &TrackerNodelet::mapCallback, this);
    plain_sub_ = nh.subscribe<DetectedObjectArray>("detections", queue,
                                                   [this](const DetectedObjectArrayConstPtr& m) { waiting_->add(m); });
  }

  void reconfigure(const TrackerNodeletConfig& c)
  {
    TrackerConfig next = tracker_->config();
    if (!parseModel(c.motion_model, next.model))
    {
      NODELET_ERROR("reconfigure: motion_model '%s' is unknown; keeping the current parameters", c.motion_model.c_str());
      return;
    }
    next.confirm_hits = c.confirm_hits;
    next.map_confirm_hits = c.map_confirm_hits;
    next.map_confirm_moving_travel = c.map_confirm_moving_travel;
    next.map_alone_hits = c.map_alone_hits;
    next.map_alone_margin = c.map_alone_margin;
    next.map_alone_min_points = c.map_alone_min_points;
    next.map_alone_max_speed = c.map_alone_max_speed;
    next.max_misses = c.max_misses;
    next.tentative_max_misses = c.tentative_max_misses;
    next.map_tentative_max_misses = c.map_tentative_max_misses;
    next.map_moving_tentative_max_misses = c.map_moving_tentative_max_misses;
    next.small_views_keep_heading = c.small_views_keep_heading;
    next.vehicle_max_curvature = c.vehicle_max_curvature;
    next.map_van_max_length = c.map_van_max_length;
    next.map_van_length_tolerance = c.map_van_length_tolerance;
    next.still_merged_views = c.still_merged_views;
    next.merge_still_duplicates = c.merge_still_duplicates;
    next.map_birth_overlap_depth = c.map_birth_overlap_depth;
    next.still_max_misses = c.still_max_misses;
    next.still_speed = c.still_speed;
    next.stationary_max_travel = c.stationary_max_travel;
    next.vehicle_partial_views = c.vehicle_partial_views;
    next.partial_view_margin = c.partial_view_margin;
    next.moving_views_ungated = c.moving_views_ungated;
    next.moving_boxes_ungated = c.moving_boxes_ungated;
    next.partial_view_max_height = c.partial_view_max_height;
    next.vehicle_unknown_views = c.vehicle_unknown_views;
    next.moving_unknown_min_length = c.moving_unknown_min_length;
    next.moving_unknown_min_track_length = c.moving_unknown_min_track_length;
    next.vehicle_min_length = c.vehicle_min_length;
    next.vehicle_min_width = c.vehicle_min_width;
    next.car_max_length = c.car_max_length;
    next.car_max_width = c.car_max_width;
    next.gate_chi2 = c.gate_chi2;
    next.max_gate_distance = c.max_gate_distance;
    next.min_gate_distance = c.min_gate_distance;
    next.max_dt = c.max_dt;
    next.publish_tentative = c.publish_tentative;
    next.min_class_share = c.min_class_share;
    next.cyclist_min_travel = c.cyclist_min_travel;
    next.misaligned_view_deg = c.misaligned_view_deg;
    next.lost_max_age = c.lost_max_age;
    next.lost_gate = c.lost_gate;
    next.lost_max_travel = c.lost_max_travel;
    next.lost_moving_max_age = c.lost_moving_max_age;
    next.lost_moving_gate = c.lost_moving_gate;
    next.maneuver_nis = c.maneuver_nis;
    next.maneuver_accel_scale = c.maneuver_accel_scale;
    next.maneuver_cusum = c.maneuver_cusum;
    next.maneuver_cusum_drift = c.maneuver_cusum_drift;
    next.imm_accel_state = c.imm_accel_state;
    next.ctra_jerk_std = c.ctra_jerk_std;
    next.ctra_accel_time = c.ctra_accel_time;
    next.ctra_coast_constant_speed = c.ctra_coast_constant_speed;
    next.ctra_partial_hold_accel = c.ctra_partial_hold_accel;
    next.track_unknown = c.track_unknown;
    next.road_boxes_as_cars = c.road_boxes_as_cars;
    next.drop_people_in_vehicles = c.drop_people_in_vehicles;
    tracker_->setConfig(next);
  }

  static bool parseModel(const std::string& name, MotionModel& out)
  {
    if (name == "static")
      out = MotionModel::Static;
    else if (name == "cv")
      out = MotionModel::ConstantVelocity;
    else if (name == "ca")
      out = MotionModel::ConstantAcceleration;
    else if (name == "ctrv")
      out = MotionModel::CTRV;
    else if (name == "ctra")
      out = MotionModel::CTRA;
    else if (name == "imm")
      out = MotionModel::IMM;
    else
      return false;
    return true;
  }

  void withTransform(const DetectedObjectArrayConstPtr& msg, const ros::Time& lookup_stamp)
  {
    try
    {
      const auto tf = tf_buffer_->lookupTransform(fixed_frame_, msg->header.frame_id, lookup_stamp);
      const Eigen::Isometry3d sensor_to_fixed = tf2::transformToEigen(tf);
      process(msg, &sensor_to_fixed, lookup_stamp);
    }
    catch (const std::exception& e)
    {
      diagnostics_->tick();
      diagnostics_->dropped(e.what());
      NODELET_WARN_THROTTLE(2.0, "sweep dropped: %s", e.what());
    }
  }

  /// A drivable-area map (offroad_vehicles_unknown): kept with offroad_margin around its free
  /// cells for the off-road check, with map_confirm_margin for map_confirm_hits, and without a
  /// margin for the footprint test (offroad_min_footprint; the second one when its margin is 0).
  void mapCallback(const nav_msgs::OccupancyGridConstPtr& grid)
  {
    std::string frame, error;
    auto area = drivableAreaFromGrid(*grid, offroad_margin_, 50, frame, error);
    auto road = area ? drivableAreaFromGrid(*grid, map_confirm_margin_, 50, frame, error) : nullptr;
    auto exact = road && map_confirm_margin_ > 0.0f ? drivableAreaFromGrid(*grid, 0.0f, 50, frame, error) : road;
    if (!area || !road || !exact)
    {
      NODELET_ERROR("ignoring drivable-area map: %s", error.c_str());
      return;
    }
    {
      std::lock_guard<std::mutex> lock(map_mutex_);
      map_ = area;
      road_ = road;
      exact_ = exact;
      map_frame_ = frame;
    }
    NODELET_INFO("drivable-area map in frame '%s': car, truck and bus detections more than %.1f m off it, or with "
                 "less than %.2f of their footprint on it, are unknown",
                 frame.c_str(), offroad_margin_, offroad_min_footprint_);
  }

  /// Vehicle-class detections (fixed frame) whose centre lies on the map but off its drivable
  /// area and margin become unknown: a building's corner or a wall has a truck's size, a car
  /// does not park inside a building. So do those with less than offroad_min_footprint of their
  /// footprint on the drivable area itself (a bench beside the road): every such detection, of
  /// any class, is marked off_road, and is no partial view of a vehicle. Those whose centre lies
  /// within map_confirm_margin of the drivable area are marked on it (map_confirm_hits). Unknown ones of a car's size
  /// (isCarSizedBox) centred there are marked road boxes (road_boxes_as_cars). Without a map,
  /// or its transform at @p stamp, nothing.
  void markOffroadVehicles(std::vector<Detection>& detections, const ros::Time& stamp)
  {
    std::shared_ptr<const DrivableArea> area, road, exact;
    std::string frame;
    {
      std::lock_guard<std::mutex> lock(map_mutex_);
      area = map_;
      road = road_;
      exact = exact_;
      frame = map_frame_;
    }
    if (!area)
      return;
    Eigen::Isometry3d fixed_to_map;
    try
    {
      fixed_to_map = tf2::transformToEigen(tf_buffer_->lookupTransform(frame, fixed_frame_, stamp));
    }
    catch (const tf2::TransformException& e)
    {
      NODELET_WARN_THROTTLE(10.0, "no transform %s -> %s at %.3f: off-road vehicle check skipped (%s)",
                            fixed_frame_.c_str(), frame.c_str(), stamp.toSec(), e.what());
      return;
    }
    const double yaw_to_map = std::atan2(fixed_to_map.linear()(1, 0), fixed_to_map.linear()(0, 0));
    for (Detection& d : detections)
    {
      const Eigen::Vector3d p = fixed_to_map * d.center;
      d.off_road = offFootprint(*exact, p, d.yaw + yaw_to_map, d.dimensions);
      const bool road_box_size = d.label == kClassUnknown && isCarSizedBox(d.dimensions);
      if (!road_box_size && !isVehicleClass(d.label))
        continue;
      if (road_box_size)
      {
        d.road_box = road->drivable(p.x(), p.y());  // false off the map too
        continue;
      }
      if (!area->covers(p.x(), p.y()))
        continue;
      if (!area->drivable(p.x(), p.y()) || d.off_road)
      {
        d.label = kClassUnknown;
        d.confidence = 0.0f;
      }
      else
        d.on_drivable_area = road->drivable(p.x(), p.y());
    }
  }

  /// Whether less than offroad_min_footprint of the map-frame box (centre @p p, heading @p yaw)
  /// lies on the drivable area @p exact (its samples on the map; none on it: false).
  bool offFootprint(const DrivableArea& exact, const Eigen::Vector3d& p, double yaw, const Eigen::Vector3d& dims) const
  {
    if (!(offroad_min_footprint_ > 0.0f))
      return false;
    const double share = exact.drivableFraction(p.x(), p.y(), yaw, dims.x(), dims.y());
    return share >= 0.0 && share < offroad_min_footprint_;
  }

  /// Ego velocity (linear, in the fixed frame) and yaw rate from two base-frame poses 0.1 s apart.
  bool egoMotion(const ros::Time& stamp, Eigen::Vector3d& position, Eigen::Vector3d& velocity, double& yaw_rate) const
  {
    if (!tf_buffer_ || base_frame_.empty())
      return false;
    try
    {
      const ros::Duration dt(0.1);
      const ros::Time earlier = stamp - dt;
      const auto now_tf = tf_buffer_->lookupTransform(fixed_frame_, base_frame_, stamp);
      const auto then_tf = tf_buffer_->lookupTransform(fixed_frame_, base_frame_, earlier);
      const Eigen::Isometry3d a = tf2::transformToEigen(then_tf), b = tf2::transformToEigen(now_tf);
      position = b.translation();
      velocity = (b.translation() - a.translation()) / dt.toSec();
      const Eigen::Vector3d xa = a.linear().col(0), xb = b.linear().col(0);
      yaw_rate = std::remainder(std::atan2(xb.y(), xb.x()) - std::atan2(xa.y(), xa.x()), 2 * M_PI) / dt.toSec();
      return true;
    }
    catch (const tf2::TransformException&)
    {
      return false;
    }
  }

  void process(const DetectedObjectArrayConstPtr& msg, const Eigen::Isometry3d* sensor_to_fixed,
               const ros::Time& lookup_stamp)
  {
    diagnostics_->tick();
    const Stopwatch watch;
    std::vector<Detection> detections;
    detections.reserve(msg->objects.size());
    for (const auto& o : msg->objects)
    {
      Detection d;
      Eigen::Vector3d c(o.pose.position.x, o.pose.position.y, o.pose.position.z);
      double yaw = quaternionToYaw(o.pose.orientation);
      if (sensor_to_fixed)
      {
        c = *sensor_to_fixed * c;
        const Eigen::Vector3d heading = sensor_to_fixed->linear() * Eigen::Vector3d(std::cos(yaw), std::sin(yaw), 0.0);
        yaw = std::atan2(heading.y(), heading.x());
      }
      d.center = c;
      d.dimensions = Eigen::Vector3d(o.dimensions.x, o.dimensions.y, o.dimensions.z);
      d.yaw = yaw;
      d.label = o.label;
      d.confidence = o.label_confidence;
      d.num_points = o.num_points;
      detections.push_back(d);
    }
    if (sensor_to_fixed && offroad_unknown_)
      markOffroadVehicles(detections, lookup_stamp);
    const double stamp = msg->header.stamp.toSec();
    // With the sensor's position the tracker knows which side of a box is the visible one.
    const std::vector<TrackOutput> tracks = sensor_to_fixed ? tracker_->update(stamp, detections, sensor_to_fixed->translation())
                                                            : tracker_->update(stamp, detections);
    if (tracker_->lastUpdateWasReset())
    {
      NODELET_WARN("stamp %.3f is older than the previous sweep (looping bag?): tracker reset", stamp);
      trails_.clear();
    }

    Eigen::Vector3d ego_position = Eigen::Vector3d::Zero(), ego_velocity = Eigen::Vector3d::Zero();
    double ego_yaw_rate = 0.0;
    const bool have_ego = sensor_to_fixed && egoMotion(lookup_stamp, ego_position, ego_velocity, ego_yaw_rate);

    boost::shared_ptr<TrackedObjectArray> out(new TrackedObjectArray);
    out->header.stamp = msg->header.stamp;
    out->header.frame_id = sensor_to_fixed ? fixed_frame_ : msg->header.frame_id;
    out->objects.reserve(tracks.size());
    for (const auto& t : tracks)
    {
      TrackedObject o;
      toMsg(t, o);
      Eigen::Vector3d rel = t.velocity;
      if (have_ego)
        rel = velocityRelativeToEgo(t.center, t.velocity, ego_position, ego_velocity, ego_yaw_rate);
      o.velocity_relative.x = rel.x();
      o.velocity_relative.y = rel.y();
      o.velocity_relative.z = rel.z();
      out->objects.push_back(o);
    }
    pub_tracks_.publish(out);
    diagnostics_->processed(watch.ms());
    updateTrails(*out);
    if (pub_markers_.getNumSubscribers() > 0)
      publishMarkers(*out);
  }

  void updateTrails(const TrackedObjectArray& tracks)
  {
    std::map<uint32_t, std::deque<geometry_msgs::Point>> kept;
    for (const auto& t : tracks.objects)
    {
      auto& trail = kept[t.id];
      const auto it = trails_.find(t.id);
      if (it != trails_.end())
        trail.swap(it->second);
      trail.push_back(t.pose.position);
      while (static_cast<int>(trail.size()) > trail_length_)
        trail.pop_front();
    }
    trails_.swap(kept);
  }

  void publishMarkers(const TrackedObjectArray& tracks)
  {
    visualization_msgs::MarkerArray markers;
    visualization_msgs::Marker clear;
    clear.action = visualization_msgs::Marker::DELETEALL;
    markers.markers.push_back(clear);
    for (const auto& t : tracks.objects)
    {
      const int id = static_cast<int>(t.id % 1000000);
      visualization_msgs::Marker box;
      box.header = tracks.header;
      box.ns = "boxes";
      box.id = id;
      box.type = visualization_msgs::Marker::CUBE;
      box.pose = t.pose;
      box.scale = t.dimensions;
      box.color = colorForId(t.id, t.state == TrackedObject::STATE_CONFIRMED ? 0.5f : 0.25f);
      markers.markers.push_back(box);

      visualization_msgs::Marker text = box;
      text.ns = "labels";
      text.type = visualization_msgs::Marker::TEXT_VIEW_FACING;
      text.pose.orientation = yawToQuaternion(0.0);
      text.pose.position.z += 0.5 * t.dimensions.z + 0.6;
      text.scale.x = text.scale.y = 0.0;
      text.scale.z = 0.8;
      text.color.r = text.color.g = text.color.b = text.color.a = 1.0f;
      const double speed = std::hypot(t.velocity.x, t.velocity.y);
      char buf[64];
      std::snprintf(buf, sizeof(buf), "#%u %.1f m/s", t.id, speed);
      text.text = buf;
      markers.markers.push_back(text);

      visualization_msgs::Marker arrow = box;
      arrow.ns = "velocity";
      arrow.type = visualization_msgs::Marker::ARROW;
      arrow.pose = geometry_msgs::Pose();
      arrow.pose.orientation.w = 1.0;
      arrow.scale.x = 0.2;
      arrow.scale.y = 0.4;
      arrow.scale.z = 0.4;
      arrow.color.a = 1.0f;
      geometry_msgs::Point from = t.pose.position, to = t.pose.position;
      to.x += t.velocity.x;
      to.y += t.velocity.y;
      arrow.points = { from, to };
      markers.markers.push_back(arrow);

      const auto trail = trails_.find(t.id);
      if (trail != trails_.end() && trail->second.size() > 1)
      {
        visualization_msgs::Marker line = arrow;
        line.ns = "trails";
        line.type = visualization_msgs::Marker::LINE_STRIP;
        line.scale.x = 0.1;
        line.color = colorForId(t.id, 0.8f);
        line.points.assign(trail->second.begin(), trail->second.end());
        markers.markers.push_back(line);
      }
    }
    pub_markers_.publish(markers);
  }

  std::string fixed_frame_, base_frame_;
  int trail_length_ = 20;
  std::unique_ptr<MultiObjectTracker> tracker_;
  std::unique_ptr<dynamic_reconfigure::Server<TrackerNodeletConfig>> reconfigure_;
  std::map<uint32_t, std::deque<geometry_msgs::Point>> trails_;
  std::unique_ptr<StageDiagnostics> diagnostics_;
  std::unique_ptr<tf2_ros::Buffer> tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  std::unique_ptr<TransformWaitQueue<DetectedObjectArrayConstPtr>> waiting_;
  ros::Subscriber plain_sub_, map_sub_;
  ros::Publisher pub_tracks_, pub_markers_;
  bool offroad_unknown_ = true;
  float offroad_margin_ = 1.0f;
  float map_confirm_margin_ = 0.0f;
  float offroad_min_footprint_ = 0.2f;
  std::mutex map_mutex_;
  std::shared_ptr<const DrivableArea> map_, road_, exact_;
  std::string map_frame_;
};
}  // namespace lidar_tracking

PLUGINLIB_EXPORT_CLASS(lidar_tracking::TrackerNodelet, nodelet::Nodelet)

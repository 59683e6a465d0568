#include "lidar_tracking/ros/scenario_bag_writer.h"

#include <chrono>
#include <cmath>
#include <cstring>
#include <map>
#include <stdexcept>

#include <boost/make_shared.hpp>
#include <geometry_msgs/TransformStamped.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2_msgs/TFMessage.h>

#include "lidar_tracking/TrackedObjectArray.h"
#include "lidar_tracking/sim/camera.h"
#include "lidar_tracking/sim/lidar.h"
#include "lidar_tracking/sim/presets.h"

namespace lidar_tracking
{
namespace
{
using sim::ObjectState;

geometry_msgs::Quaternion yawQuat(double yaw)
{
  geometry_msgs::Quaternion q;
  q.z = std::sin(0.5 * yaw);
  q.w = std::cos(0.5 * yaw);
  return q;
}

geometry_msgs::TransformStamped transform(const ros::Time& stamp, const std::string& parent, const std::string& child,
                                          double x, double y, double z, const geometry_msgs::Quaternion& q)
{
  geometry_msgs::TransformStamped t;
  t.header.stamp = stamp;
  t.header.frame_id = parent;
  t.child_frame_id = child;
  t.transform.translation.x = x;
  t.transform.translation.y = y;
  t.transform.translation.z = z;
  t.transform.rotation = q;
  return t;
}

/// Connection header of a latched publisher, so `rosbag play` re-latches the topic.
template <class M>
boost::shared_ptr<ros::M_string> latchedHeader()
{
  auto h = boost::make_shared<ros::M_string>();
  (*h)["callerid"] = "/make_scenario";
  (*h)["latching"] = "1";
  (*h)["type"] = ros::message_traits::datatype<M>();
  (*h)["md5sum"] = ros::message_traits::md5sum<M>();
  (*h)["message_definition"] = ros::message_traits::definition<M>();
  return h;
}

sensor_msgs::PointCloud2 toCloud(const std::vector<sim::LidarPoint>& pts, const std_msgs::Header& header)
{
  sensor_msgs::PointCloud2 c;
  c.header = header;
  c.height = 1;
  c.width = static_cast<uint32_t>(pts.size());
  auto field = [&](const char* name, uint32_t offset, uint8_t type) {
    sensor_msgs::PointField f;
    f.name = name;
    f.offset = offset;
    f.datatype = type;
    f.count = 1;
    c.fields.push_back(f);
  };
  field("x", 0, sensor_msgs::PointField::FLOAT32);
  field("y", 4, sensor_msgs::PointField::FLOAT32);
  field("z", 8, sensor_msgs::PointField::FLOAT32);
  field("intensity", 12, sensor_msgs::PointField::FLOAT32);
  field("ring", 16, sensor_msgs::PointField::UINT16);
  field("label", 20, sensor_msgs::PointField::UINT32);
  c.point_step = 24;
  c.row_step = c.point_step * c.width;
  c.is_bigendian = false;
  c.is_dense = true;
  c.data.assign(c.row_step, 0);  // zeroed: the padding bytes 18-19 must be deterministic too
  for (size_t i = 0; i < pts.size(); ++i)
  {
    uint8_t* d = &c.data[i * c.point_step];
    std::memcpy(d, &pts[i].x, 4);
    std::memcpy(d + 4, &pts[i].y, 4);
    std::memcpy(d + 8, &pts[i].z, 4);
    std::memcpy(d + 12, &pts[i].intensity, 4);
    std::memcpy(d + 16, &pts[i].ring, 2);
    std::memcpy(d + 20, &pts[i].label, 4);
  }
  return c;
}

nav_msgs::OccupancyGrid drivableGrid(const sim::World& w, double res, const ros::Time& stamp)
{
  const sim::TerrainParams& p = w.terrain.params();
  nav_msgs::OccupancyGrid g;
  g.header.stamp = stamp;
  g.header.frame_id = "map";
  g.info.map_load_time = stamp;
  g.info.resolution = static_cast<float>(res);
  g.info.width = static_cast<uint32_t>(std::ceil((p.max_x - p.min_x) / res));
  g.info.height = static_cast<uint32_t>(std::ceil((p.max_y - p.min_y) / res));
  g.info.origin.position.x = p.min_x;
  g.info.origin.position.y = p.min_y;
  g.info.origin.orientation.w = 1.0;
  g.data.resize(static_cast<size_t>(g.info.width) * g.info.height);
  for (uint32_t r = 0; r < g.info.height; ++r)
    for (uint32_t c = 0; c < g.info.width; ++c)
      g.data[r * g.info.width + c] =
          w.terrain.drivable(p.min_x + (c + 0.5) * res, p.min_y + (r + 0.5) * res) ? 0 : 100;
  return g;
}

/// A ground-truth box: id, class, centre, heading and size; confirmed, confidence 1, and the
/// object's lidar points in this sweep from @p hits (by id; 0 when absent).
TrackedObject truthBox(uint32_t id, uint8_t label, double x, double y, double z, double yaw, double length,
                       double width, double height, const std::map<uint32_t, uint32_t>& hits)
{
  TrackedObject m;
  m.id = id;
  m.label = label;
  m.label_confidence = 1.0f;
  m.pose.position.x = x;
  m.pose.position.y = y;
  m.pose.position.z = z;
  m.pose.orientation = yawQuat(yaw);
  m.dimensions.x = length;
  m.dimensions.y = width;
  m.dimensions.z = height;
  m.yaw = yaw;
  const auto it = hits.find(id);
  m.hits = it == hits.end() ? 0u : it->second;
  m.consecutive_misses = 0;
  m.state = TrackedObject::STATE_CONFIRMED;
  return m;
}

TrackedObjectArray groundTruth(const std::vector<ObjectState>& objects, const ObjectState& ego, double t,
                               const sim::World& w, const std::map<uint32_t, uint32_t>& hits,
                               const std_msgs::Header& header)
{
  TrackedObjectArray arr;
  arr.header = header;
  for (const ObjectState& o : objects)
  {
    TrackedObject m =
        truthBox(o.id, o.cls, o.box_x, o.box_y, o.box_z, o.planar.yaw, o.length, o.width, o.height, hits);
    // The box centre may sit off the trajectory point; a rotating offset r moves with
    // v + w x r and accelerates with a + alpha x r - w^2 r.
    const double rx = o.box_x - o.planar.x, ry = o.box_y - o.planar.y;
    m.velocity.x = o.planar.vx - o.planar.yaw_rate * ry;
    m.velocity.y = o.planar.vy + o.planar.yaw_rate * rx;
    m.velocity.z = o.vz;
    // Ego velocity at the object's position (rigid-body field of the ego frame).
    const double ex = o.box_x - ego.planar.x, ey = o.box_y - ego.planar.y;
    m.velocity_relative.x = m.velocity.x - (ego.planar.vx - ego.planar.yaw_rate * ey);
    m.velocity_relative.y = m.velocity.y - (ego.planar.vy + ego.planar.yaw_rate * ex);
    m.velocity_relative.z = m.velocity.z - ego.vz;
    m.has_yaw_rate = true;
    m.yaw_rate = o.planar.yaw_rate;
    m.has_acceleration = true;
    const double w2 = o.planar.yaw_rate * o.planar.yaw_rate;
    m.acceleration.x = o.planar.ax - o.planar.yaw_accel * ry - w2 * rx;
    m.acceleration.y = o.planar.ay + o.planar.yaw_accel * rx - w2 * ry;
    const sim::RoadUser* user = nullptr;
    for (const sim::RoadUser& u : w.roadUsers())
      if (u.id == o.id)
        user = &u;
    m.age = t - std::max(0.0, user ? user->t_begin : 0.0);
    arr.objects.push_back(m);
  }
  return arr;
}
/// The static objects with ground truth (hedges) as a TrackedObjectArray: class unknown, id k
/// for points labelled kHedgeLabelBase + k, hits from @p hits (keyed by that id).
TrackedObjectArray staticGroundTruth(const sim::World& w, const std::map<uint32_t, uint32_t>& hits,
                                     const std_msgs::Header& header)
{
  TrackedObjectArray arr;
  arr.header = header;
  for (const sim::StaticObject& o : w.staticObjects())
    arr.objects.push_back(truthBox(o.id, TrackedObject::CLASS_UNKNOWN, o.x, o.y, o.z, o.yaw, o.length, o.width,
                                   o.height, hits));
  return arr;
}
}  // namespace

ScenarioStats writeScenarioBag(const ScenarioConfig& cfg, const std::string& path)
{
  const auto wall0 = std::chrono::steady_clock::now();
  if (!sim::isPreset(cfg.preset))
    throw std::invalid_argument("unknown preset '" + cfg.preset + "'");
  if (!(cfg.duration > 0))
    throw std::invalid_argument("duration must be > 0");
  const sim::LidarParams lidar = sim::lidarPreset(cfg.lidar);
  const sim::CameraParams cam;
  sim::World world;
  sim::buildPreset(cfg.preset, cfg.seed, &world);
  sim::Rng rng(cfg.seed * 0x9E3779B97F4A7C15ULL + 12345);

  rosbag::Bag bag;
  bag.open(path, rosbag::bagmode::Write);
  const ros::Time t0(cfg.start_sec, 0);
  auto stampAt = [&](double t) { return t0 + ros::Duration().fromNSec(std::llround(t * 1e9)); };

  // Static transforms and the map, latched, at t = 0.
  tf2_msgs::TFMessage tf_static;
  tf_static.transforms.push_back(transform(t0, "base_link", "lidar", 0, 0, lidar.mount_height, yawQuat(0)));
  geometry_msgs::Quaternion optical;  // z forward, x right, y down
  optical.x = -0.5, optical.y = 0.5, optical.z = -0.5, optical.w = 0.5;
  tf_static.transforms.push_back(
      transform(t0, "base_link", "camera_front", cam.mount_x, cam.mount_y, cam.mount_z, optical));
  bag.write("/tf_static", t0, tf_static, latchedHeader<tf2_msgs::TFMessage>());
  bag.write("/map/drivable_area", t0, drivableGrid(world, cfg.grid_resolution, t0),
            latchedHeader<nav_msgs::OccupancyGrid>());

  // /tf (map -> odom identity: the simulated odometry is perfect; odom -> base_link) and /odom.
  auto writeTick = [&](double tt) {
    const ros::Time st = stampAt(tt);
    const ObjectState e = world.egoAt(tt);
    tf2_msgs::TFMessage tf;
    tf.transforms.push_back(transform(st, "map", "odom", 0, 0, 0, yawQuat(0)));
    tf.transforms.push_back(transform(st, "odom", "base_link", e.planar.x, e.planar.y, e.z, yawQuat(e.planar.yaw)));
    bag.write("/tf", st, tf);
    nav_msgs::Odometry od;
    od.header.stamp = st;
    od.header.frame_id = "odom";
    od.child_frame_id = "base_link";
    od.pose.pose.position.x = e.planar.x;
    od.pose.pose.position.y = e.planar.y;
    od.pose.pose.position.z = e.z;
    od.pose.pose.orientation = yawQuat(e.planar.yaw);
    od.twist.twist.linear.x = e.planar.speed;  // in base_link: the ego never slips sideways
    od.twist.twist.linear.z = e.vz;
    od.twist.twist.angular.z = e.planar.yaw_rate;
    for (int i = 0; i < 6; ++i)
    {
      od.pose.covariance[i * 7] = 1e-6;
      od.twist.covariance[i * 7] = 1e-6;
    }
    bag.write("/odom", st, od);
  };

  ScenarioStats stats;
  const int sweeps = std::max(1, static_cast<int>(std::floor(cfg.duration * lidar.rate_hz + 1e-9)));
  const int ticks = static_cast<int>(std::ceil(cfg.duration * cfg.tf_rate - 1e-9));  // t < duration
  int tick = 0;
  std::vector<sim::Shape> shapes;
  std::vector<sim::LidarPoint> points;
  double total_points = 0;
  for (int k = 0; k < sweeps; ++k)
  {
    const double t = k / lidar.rate_hz;
    // tf and odometry up to and including this sweep's instant.
    for (; tick < ticks && tick / cfg.tf_rate <= t + 1e-9; ++tick)
      writeTick(tick / cfg.tf_rate);
    const ros::Time st = stampAt(t);
    const ObjectState ego = world.egoAt(t);
    world.shapesAt(t, &shapes);
    sim::SensorPose lp{ ego.planar.x, ego.planar.y, ego.z + lidar.mount_height, ego.planar.yaw };
    sim::simulateSweep(lidar, world, shapes, lp, rng, &points);
    std::map<uint32_t, uint32_t> hits, static_hits;
    for (const sim::LidarPoint& p : points)
      if (p.label >= sim::kObjectLabelBase)
        ++hits[p.label - sim::kObjectLabelBase];
      else if (p.label >= sim::kHedgeLabelBase)
        ++static_hits[p.label - sim::kHedgeLabelBase];
    std_msgs::Header h;
    h.seq = k;
    h.stamp = st;
    h.frame_id = "lidar";
    bag.write("/points", st, toCloud(points, h));
    total_points += points.size();
    h.frame_id = "odom";
    bag.write("/ground_truth/objects", st, groundTruth(world.objectsAt(t), ego, t, world, hits, h));
    if (!world.staticObjects().empty())
      bag.write("/ground_truth/static_objects", st, staticGroundTruth(world, static_hits, h));
    if (cfg.camera)
    {
      const double c = std::cos(ego.planar.yaw), s = std::sin(ego.planar.yaw);
      sim::SensorPose cp{ ego.planar.x + c * cam.mount_x - s * cam.mount_y, ego.planar.y + s * cam.mount_x + c * cam.mount_y,
                          ego.z + cam.mount_z, ego.planar.yaw };
      cv::Mat rgb, mask;
      sim::renderCamera(cam, world, shapes, cp, &rgb, &mask);
      h.frame_id = "camera_front";
      sensor_msgs::CameraInfo info;
      info.header = h;
      info.width = cam.width;
      info.height = cam.height;
      info.distortion_model = "plumb_bob";
      info.D.assign(5, 0.0);
      info.K = { cam.fx, 0, cam.cx, 0, cam.fy, cam.cy, 0, 0, 1 };
      info.R = { 1, 0, 0, 0, 1, 0, 0, 0, 1 };
      info.P = { cam.fx, 0, cam.cx, 0, 0, cam.fy, cam.cy, 0, 0, 0, 1, 0 };
      bag.write("/camera_front/camera_info", st, info);
      sensor_msgs::Image img;
      img.header = h;
      img.height = cam.height;
      img.width = cam.width;
      img.encoding = "rgb8";
      img.step = 3 * cam.width;
      img.data.assign(rgb.data, rgb.data + rgb.total() * 3);
      bag.write("/camera_front/image_raw", st, img);
      sensor_msgs::Image m;
      m.header = h;
      m.height = cam.height;
      m.width = cam.width;
      m.encoding = "16UC1";
      m.is_bigendian = 0;
      m.step = 2 * cam.width;
      m.data.assign(mask.data, mask.data + mask.total() * 2);
      bag.write("/camera_front/instance_mask", st, m);
      ++stats.images;
    }
  }
  // Remaining tf ticks after the last sweep.
  for (; tick < ticks; ++tick)
    writeTick(tick / cfg.tf_rate);
  bag.close();
  stats.sweeps = sweeps;
  stats.mean_points = total_points / sweeps;
  stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return stats;
}
}  // namespace lidar_tracking

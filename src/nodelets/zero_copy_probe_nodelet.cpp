/**
 * ZeroCopyProbeNodelet (a test tool): proves that clouds between nodelets in one manager travel
 * by pointer. It watches two topics, `upstream` and `downstream`, that a stage connects (the
 * stage passes the very object on when it changes nothing). Each sweep gives one line on
 * `zero_copy_report` (std_msgs/String):
 *   "<topic> stamp=<us> same=<0|1> points=<n> xsum=<sum of x>"
 * so an outside subscriber can check its serialised copy against the in-process object.
 */
#include <nodelet/nodelet.h>
#include <pcl_ros/point_cloud.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>
#include <std_msgs/String.h>

#include <map>

#include "lidar_tracking/point_types.h"

namespace lidar_tracking
{
class ZeroCopyProbeNodelet : public nodelet::Nodelet
{
private:
  void onInit() override
  {
    ros::NodeHandle& nh = getNodeHandle();
    report_ = nh.advertise<std_msgs::String>("zero_copy_report", 100);
    up_ = nh.subscribe<Cloud>("upstream", 10, [this](const CloudConstPtr& c) { seen_[c->header.stamp] = c; trim(); });
    down_ = nh.subscribe<Cloud>("downstream", 10, [this](const CloudConstPtr& c) { compare("downstream", c); });
  }

  void compare(const char* topic, const CloudConstPtr& c)
  {
    const auto it = seen_.find(c->header.stamp);
    const bool same = it != seen_.end() && it->second.get() == c.get();
    double xsum = 0.0;
    for (const auto& p : c->points)
      xsum += p.x;
    std_msgs::String s;
    char buf[160];
    std::snprintf(buf, sizeof(buf), "%s stamp=%lu same=%d points=%zu xsum=%.3f", topic,
                  static_cast<unsigned long>(c->header.stamp), same ? 1 : 0, c->points.size(), xsum);
    s.data = buf;
    report_.publish(s);
  }

  void trim()
  {
    while (seen_.size() > 50)
      seen_.erase(seen_.begin());
  }

  std::map<uint64_t, CloudConstPtr> seen_;
  ros::Subscriber up_, down_;
  ros::Publisher report_;
};
}  // namespace lidar_tracking

PLUGINLIB_EXPORT_CLASS(lidar_tracking::ZeroCopyProbeNodelet, nodelet::Nodelet)

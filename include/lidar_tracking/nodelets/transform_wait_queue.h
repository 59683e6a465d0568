/**
 * @file transform_wait_queue.h
 * @brief Holds stamped messages until tf2 can transform them into a target frame at their own
 * stamp, in arrival order, and gives up on a message after a wall-clock timeout.
 *
 * Why not tf2_ros::MessageFilter: it lost the first message of a run now and then without
 * calling its failure callback (seen in the pipeline rostest). This queue is checked on every
 * new message and on a wall timer, so it neither blocks the callback thread nor stalls when
 * simulated time is paused, and every message ends in exactly one of the two callbacks.
 *
 * PCL clouds keep their stamps in whole microseconds, so a cloud's stamp can lie up to 1 us
 * before the transform published with the original nanosecond stamp: when the exact stamp
 * cannot be transformed, the stamp 1 us later is tried, and the ready callback is told which
 * stamp to look the transform up at.
 */
#pragma once

#include <ros/ros.h>
#include <tf2_ros/buffer.h>

#include <deque>
#include <functional>
#include <string>

namespace lidar_tracking
{
template <typename MsgPtr>
class TransformWaitQueue
{
public:
  using Ready = std::function<void(const MsgPtr&, const ros::Time& lookup_stamp)>;
  using Failed = std::function<void(const MsgPtr&, const std::string& why)>;
  using StampOf = std::function<ros::Time(const MsgPtr&)>;
  using FrameOf = std::function<std::string(const MsgPtr&)>;

  /**
   * @param timeout wall-clock seconds a message may wait for its transform
   * @param max_queue messages held at most; the oldest fails when a new one does not fit
   */
  TransformWaitQueue(ros::NodeHandle& nh, tf2_ros::Buffer& buffer, double timeout, std::size_t max_queue,
                     StampOf stamp_of, FrameOf frame_of, Ready ready, Failed failed)
    : buffer_(buffer)
    , timeout_(timeout)
    , max_queue_(max_queue)
    , stamp_of_(std::move(stamp_of))
    , frame_of_(std::move(frame_of))
    , ready_(std::move(ready))
    , failed_(std::move(failed))
  {
    timer_ = nh.createWallTimer(ros::WallDuration(0.01), [this](const ros::WallTimerEvent&) { drain(); });
  }

  void setTargetFrame(const std::string& frame) { target_ = frame; }
  const std::string& targetFrame() const { return target_; }

  void add(const MsgPtr& msg)
  {
    if (pending_.size() >= max_queue_)
    {
      failed_(pending_.front().msg, "queue full while waiting for the transform");
      pending_.pop_front();
    }
    pending_.push_back(Pending{ msg, ros::WallTime::now() });
    drain();
  }

  std::size_t size() const { return pending_.size(); }

private:
  struct Pending
  {
    MsgPtr msg;
    ros::WallTime arrival;
  };

  /// Hands on every message at the front whose transform is there; fails the timed-out ones.
  void drain()
  {
    while (!pending_.empty())
    {
      const Pending& p = pending_.front();
      std::string error;
      const ros::Time stamp = stamp_of_(p.msg);
      const std::string frame = frame_of_(p.msg);
      ros::Time lookup;
      if (buffer_.canTransform(target_, frame, stamp, &error))
        lookup = stamp;
      else if (buffer_.canTransform(target_, frame, stamp + ros::Duration(0, 1000)))
        lookup = stamp + ros::Duration(0, 1000);
      if (!lookup.isZero())
      {
        const MsgPtr msg = p.msg;
        pending_.pop_front();
        ready_(msg, lookup);
        continue;
      }
      if ((ros::WallTime::now() - p.arrival).toSec() < timeout_)
        return;  // keep order: later messages wait behind this one
      const MsgPtr msg = p.msg;
      pending_.pop_front();
      failed_(msg, error.empty() ? std::string("no transform") : error);
    }
  }

  tf2_ros::Buffer& buffer_;
  std::string target_;
  double timeout_;
  std::size_t max_queue_;
  StampOf stamp_of_;
  FrameOf frame_of_;
  Ready ready_;
  Failed failed_;
  std::deque<Pending> pending_;
  ros::WallTimer timer_;
};
}  // namespace lidar_tracking

"""Shared code of the lidar_tracking evaluation tools: dataset readers, bag writing, metrics.

The readers (kitti, argoverse) and the metric plumbing (metrics) are plain Python + numpy so
that they can be unit-tested without a ROS master; only bagio and the scripts import rosbag.
"""

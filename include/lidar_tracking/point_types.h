/**
 * @file point_types.h
 * @brief The point type that flows through the lidar_tracking pipeline.
 */
#pragma once

#define PCL_NO_PRECOMPILE
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cstdint>
#include <boost/shared_ptr.hpp>

namespace lidar_tracking
{
/// Ring value of a point whose cloud had no ring field.
constexpr uint16_t kRingUnknown = 0xFFFF;

/// Per-point ground-truth labels (simulator and labelled datasets; 0 elsewhere).
enum PointLabel : uint32_t
{
  kLabelUnlabelled = 0,   ///< noise or no ground truth
  kLabelGround = 1,       ///< road, sidewalk, curb, terrain
  kLabelStatic = 2,       ///< buildings, walls, poles, vegetation
  kLabelHedgeBase = 500,  ///< 500 + k (up to 999): static object k with ground truth (simulated hedges)
  kLabelObjectBase = 1000 ///< 1000 + object id for every road user
};

/**
 * @brief x, y, z, intensity, ring and ground-truth label of one lidar return.
 *
 * The label rides along through every stage so that the evaluator can score ground
 * segmentation and clustering from the stages' own output clouds.
 */
struct EIGEN_ALIGN16 PointXYZIRL
{
  PCL_ADD_POINT4D;
  float intensity;
  uint32_t label;
  uint16_t ring;
  PCL_MAKE_ALIGNED_OPERATOR_NEW
};

using Cloud = pcl::PointCloud<PointXYZIRL>;
/// Clouds are passed between nodelets as boost shared pointers to const (zero copy).
using CloudConstPtr = boost::shared_ptr<const Cloud>;
using CloudPtr = boost::shared_ptr<Cloud>;
}  // namespace lidar_tracking

POINT_CLOUD_REGISTER_POINT_STRUCT(lidar_tracking::PointXYZIRL,
                                  (float, x, x)(float, y, y)(float, z, z)(float, intensity, intensity)(
                                      uint32_t, label, label)(uint16_t, ring, ring))

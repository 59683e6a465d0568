#include "lidar_tracking/sim/camera.h"

#include <algorithm>
#include <cmath>

#include "lidar_tracking/sim/ray_caster.h"

namespace lidar_tracking
{
namespace sim
{
void renderCamera(const CameraParams& p, const World& world, const std::vector<Shape>& shapes,
                  const SensorPose& pose, cv::Mat* rgb, cv::Mat* mask)
{
  rgb->create(p.height, p.width, CV_8UC3);
  mask->create(p.height, p.width, CV_16UC1);
  ColumnCaster caster(world.terrain, shapes, pose.x, pose.y, p.max_range);
  const auto& surfaces = world.surfaces();
  const double cy = std::cos(pose.yaw), sy = std::sin(pose.yaw);
  // Sun from the south-west, fairly high, so box faces get distinct shades.
  const double lx = -0.35, ly = -0.45, lz = 0.82;
  std::vector<double> slopes(p.height), t_max(p.height);
  std::vector<RayHit> hits(p.height);
  for (int u = 0; u < p.width; ++u)
  {
    // Ray of pixel (u, v) in the level camera frame: forward 1, left -(u-cx)/fx, up -(v-cy)/fy.
    const double left = -(u - p.cx) / p.fx;
    const double hn = std::sqrt(1.0 + left * left);
    const double dx = (cy - sy * left) / hn, dy = (sy + cy * left) / hn;
    // Slopes ascending = image rows from the bottom up.
    for (int k = 0; k < p.height; ++k)
    {
      const int v = p.height - 1 - k;
      slopes[k] = -(v - p.cy) / p.fy / hn;
      t_max[k] = p.max_range / std::sqrt(1.0 + slopes[k] * slopes[k]);
    }
    caster.cast(pose.z, dx, dy, slopes.data(), t_max.data(), p.height, hits.data());
    for (int k = 0; k < p.height; ++k)
    {
      const int v = p.height - 1 - k;
      const RayHit& h = hits[k];
      cv::Vec3b& px = rgb->at<cv::Vec3b>(v, u);
      uint16_t& id = mask->at<uint16_t>(v, u);
      // Sky: a vertical gradient, lighter at the horizon.
      const double up = std::max(0.0, std::min(1.0, slopes[k] * 3.0));
      const double sky[3] = { 200 - 80 * up, 215 - 60 * up, 235 - 20 * up };
      if (!h.hit())
      {
        px = cv::Vec3b(static_cast<uchar>(sky[0]), static_cast<uchar>(sky[1]), static_cast<uchar>(sky[2]));
        id = 0;
        continue;
      }
      const Surface& sf = surfaces[h.surface];
      const double lambert = std::max(0.0, h.nx * lx + h.ny * ly + h.nz * lz);
      const double shade = 0.45 + 0.55 * lambert;
      const double dist = h.t * std::sqrt(1.0 + slopes[k] * slopes[k]);
      const double haze = 1.0 - std::exp(-dist / 250.0);
      const double col[3] = { sf.r * shade, sf.g * shade, sf.b * shade };
      for (int c = 0; c < 3; ++c)
        px[c] = static_cast<uchar>(std::min(255.0, col[c] * (1 - haze) + sky[c] * haze));
      id = sf.label >= kObjectLabelBase ? static_cast<uint16_t>(sf.label - kObjectLabelBase) : 0;
    }
  }
}
}  // namespace sim
}  // namespace lidar_tracking

#include "lidar_tracking/ros/image_mask_filter.h"

#include <opencv2/imgproc.hpp>

#include <cmath>

namespace lidar_tracking
{
namespace
{
cv::Mat dilated(const cv::Mat& binary, int dilation_px)
{
  if (dilation_px <= 0)
    return binary;
  const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * dilation_px + 1, 2 * dilation_px + 1));
  cv::Mat out;
  cv::dilate(binary, out, kernel);
  return out;
}
}  // namespace

cv::Mat keepMaskFromInstances(const cv::Mat& instances, int dilation_px)
{
  cv::Mat binary;
  cv::compare(instances, cv::Scalar(0), binary, cv::CMP_NE);  // CV_8UC1, 255 where an instance is
  return dilated(binary, dilation_px);
}

cv::Mat keepMaskFromBoxes(int width, int height, const std::vector<cv::Rect2d>& boxes, int dilation_px)
{
  cv::Mat keep = cv::Mat::zeros(height, width, CV_8UC1);
  const cv::Rect image(0, 0, width, height);
  const int d = std::max(0, dilation_px);
  for (const cv::Rect2d& b : boxes)
  {
    if (!(b.width > 0) || !(b.height > 0))
      continue;
    // Pixels whose centre (integer coordinates) lies in [x, x + width) x [y, y + height), grown
    // by d on every side.
    const int x0 = static_cast<int>(std::ceil(b.x)) - d, y0 = static_cast<int>(std::ceil(b.y)) - d;
    const int x1 = static_cast<int>(std::ceil(b.x + b.width)) - 1 + d;
    const int y1 = static_cast<int>(std::ceil(b.y + b.height)) - 1 + d;
    const cv::Rect r = cv::Rect(cv::Point(x0, y0), cv::Point(x1 + 1, y1 + 1)) & image;
    if (r.area() > 0)
      keep(r).setTo(255);
  }
  return keep;
}

void filterByMasks(const Cloud& in, const std::vector<CameraKeepMask>& cameras, bool keep_unobserved,
                   double min_depth, Cloud& out, MaskFilterStats* stats)
{
  const std::size_t n = in.size();
  std::vector<char> observed(n, 0), keep(n, 0);
  std::vector<cv::Point3d> camera_points(n);
  std::vector<cv::Point2d> pixels;
  std::vector<bool> visible;
  for (const CameraKeepMask& cam : cameras)
  {
    if (cam.keep.empty() || cam.keep.rows != cam.model.height() || cam.keep.cols != cam.model.width())
      continue;
    for (std::size_t i = 0; i < n; ++i)
    {
      const auto& p = in.points[i];
      const Eigen::Vector3d c = cam.camera_from_cloud * Eigen::Vector3d(p.x, p.y, p.z);
      camera_points[i] = cv::Point3d(c.x(), c.y(), c.z());
    }
    cam.model.project(camera_points, min_depth, pixels, visible);
    for (std::size_t i = 0; i < n; ++i)
    {
      if (!visible[i])
        continue;
      observed[i] = 1;
      const int u = static_cast<int>(std::lround(pixels[i].x)), v = static_cast<int>(std::lround(pixels[i].y));
      if (cam.keep.at<uchar>(v, u))
        keep[i] = 1;
    }
  }
  out.clear();
  out.header = in.header;
  out.points.reserve(n);
  std::size_t seen = 0;
  for (std::size_t i = 0; i < n; ++i)
  {
    seen += observed[i];
    if (keep[i] || (keep_unobserved && !observed[i]))
      out.points.push_back(in.points[i]);
  }
  out.width = static_cast<uint32_t>(out.points.size());
  out.height = 1;
  out.is_dense = in.is_dense;
  if (stats)
  {
    stats->points_in = n;
    stats->observed = seen;
    stats->kept = out.points.size();
  }
}

int nearestStamp(const std::vector<double>& stamps, double t, double tolerance)
{
  int best = -1;
  double best_dt = tolerance;
  for (std::size_t i = 0; i < stamps.size(); ++i)
  {
    const double dt = std::abs(stamps[i] - t);
    if (dt <= best_dt && (best < 0 || dt < best_dt))
    {
      best = static_cast<int>(i);
      best_dt = dt;
    }
  }
  return best;
}
}  // namespace lidar_tracking

#include "lidar_tracking/ros/camera_projection.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "lidar_tracking/ros/object_conversion.h"

namespace lidar_tracking
{
namespace
{
bool allZero(const std::vector<double>& v)
{
  return std::all_of(v.begin(), v.end(), [](double x) { return x == 0.0; });
}

// OpenCV accepts 4, 5, 8, 12 or 14 distortion coefficients.
bool supportedLength(std::size_t n)
{
  return n == 4 || n == 5 || n == 8 || n == 12 || n == 14;
}
}  // namespace

bool CameraModel::fromCameraInfo(const sensor_msgs::CameraInfo& info, std::string* error)
{
  auto fail = [error](const std::string& why) {
    if (error)
      *error = why;
    return false;
  };
  if (info.width == 0 || info.height == 0)
    return fail("camera_info has a zero image size");
  const cv::Matx33d K(info.K[0], info.K[1], info.K[2], info.K[3], info.K[4], info.K[5], info.K[6], info.K[7],
                      info.K[8]);
  if (!(std::abs(cv::determinant(K)) > 1e-12) || !std::isfinite(cv::determinant(K)))
    return fail("camera_info has a singular or non-finite K");
  std::vector<double> D(info.D.begin(), info.D.end());
  const std::string& m = info.distortion_model;
  if (!allZero(D))
  {
    if (m != "plumb_bob" && m != "rational_polynomial")
      return fail("distortion model '" + m + "' is not supported (plumb_bob, rational_polynomial)");
    if (!supportedLength(D.size()))
      return fail("camera_info D has " + std::to_string(D.size()) + " coefficients (4, 5, 8, 12 or 14 expected)");
  }
  else
    D.clear();
  width_ = static_cast<int>(info.width);
  height_ = static_cast<int>(info.height);
  K_ = K;
  D_ = D;
  updateBounds();
  return true;
}

void CameraModel::setPinhole(int width, int height, double fx, double fy, double cx, double cy)
{
  width_ = width;
  height_ = height;
  K_ = cv::Matx33d(fx, 0, cx, 0, fy, cy, 0, 0, 1);
  D_.clear();
  updateBounds();
}

void CameraModel::setDistortion(const std::vector<double>& coefficients)
{
  D_ = allZero(coefficients) ? std::vector<double>() : coefficients;
  updateBounds();
}

void CameraModel::updateBounds()
{
  // The radial polynomial r -> r * f(r) turns back beyond some radius: points further off axis
  // would fold into the image although the lens cannot see them. Find the first radius where
  // the mapping stops growing and cull everything beyond it.
  max_radius_ = kMaxRadius;
  if (D_.empty())
    return;
  auto k = [this](std::size_t i) { return i < D_.size() ? D_[i] : 0.0; };
  auto mapped = [&](double r) {
    const double r2 = r * r, r4 = r2 * r2, r6 = r4 * r2;
    return r * (1 + k(0) * r2 + k(1) * r4 + k(4) * r6) / (1 + k(5) * r2 + k(6) * r4 + k(7) * r6);
  };
  const double step = 1e-3;
  double previous = 0.0;
  for (double r = step; r <= kMaxRadius; r += step)
  {
    const double m = mapped(r);
    if (!(m > previous))
    {
      max_radius_ = r - step;
      return;
    }
    previous = m;
  }
}

void CameraModel::project(const std::vector<cv::Point3d>& camera_points, double min_depth,
                          std::vector<cv::Point2d>& pixels, std::vector<bool>& visible, bool inside_image_only) const
{
  const std::size_t n = camera_points.size();
  pixels.assign(n, cv::Point2d(-1, -1));
  visible.assign(n, false);
  std::vector<cv::Point3d> candidates;
  std::vector<std::size_t> which;
  candidates.reserve(n);
  which.reserve(n);
  for (std::size_t i = 0; i < n; ++i)
  {
    const cv::Point3d& p = camera_points[i];
    if (!(p.z >= min_depth) || !std::isfinite(p.x) || !std::isfinite(p.y))
      continue;
    const double x = p.x / p.z, y = p.y / p.z;
    if (x * x + y * y > max_radius_ * max_radius_)
      continue;
    candidates.push_back(p);
    which.push_back(i);
  }
  if (candidates.empty())
    return;
  std::vector<cv::Point2d> projected;
  if (D_.empty())
  {
    projected.reserve(candidates.size());
    for (const auto& p : candidates)
      projected.emplace_back(K_(0, 0) * p.x / p.z + K_(0, 1) * p.y / p.z + K_(0, 2), K_(1, 1) * p.y / p.z + K_(1, 2));
  }
  else
  {
    const cv::Vec3d zero(0, 0, 0);
    cv::projectPoints(candidates, zero, zero, cv::Mat(K_), cv::Mat(D_), projected);
  }
  for (std::size_t k = 0; k < candidates.size(); ++k)
  {
    const cv::Point2d& px = projected[k];
    if (inside_image_only && (px.x < -0.5 || px.y < -0.5 || px.x >= width_ - 0.5 || px.y >= height_ - 0.5))
      continue;
    pixels[which[k]] = px;
    visible[which[k]] = true;
  }
}

bool CameraModel::project(const Eigen::Vector3d& camera_point, double min_depth, cv::Point2d& pixel,
                          bool inside_image_only) const
{
  std::vector<cv::Point2d> px;
  std::vector<bool> visible;
  project({ cv::Point3d(camera_point.x(), camera_point.y(), camera_point.z()) }, min_depth, px, visible,
          inside_image_only);
  pixel = px[0];
  return visible[0];
}

std::vector<ProjectedPoint> projectCloud(const CameraModel& model, const Eigen::Isometry3d& camera_from_cloud,
                                         const Cloud& cloud, double min_depth)
{
  std::vector<cv::Point3d> camera_points;
  camera_points.reserve(cloud.size());
  for (const auto& p : cloud.points)
  {
    const Eigen::Vector3d c = camera_from_cloud * Eigen::Vector3d(p.x, p.y, p.z);
    camera_points.emplace_back(c.x(), c.y(), c.z());
  }
  std::vector<cv::Point2d> pixels;
  std::vector<bool> visible;
  model.project(camera_points, min_depth, pixels, visible);
  std::vector<ProjectedPoint> out;
  for (std::size_t i = 0; i < camera_points.size(); ++i)
    if (visible[i])
      out.push_back(ProjectedPoint{ pixels[i], static_cast<float>(camera_points[i].z), static_cast<uint32_t>(i) });
  return out;
}

cv::Vec3b depthColour(double depth, double near, double far)
{
  double t = far > near ? (depth - near) / (far - near) : 0.0;
  t = std::max(0.0, std::min(1.0, std::isfinite(t) ? t : 1.0));
  // Hue from 0 (red) to 240 degrees (blue) at full saturation and value.
  const double h = 4.0 * t;  // in sixths of the circle: 0..4
  const int sector = std::min(3, static_cast<int>(h));
  const double f = h - sector;
  double r = 0, g = 0, b = 0;
  switch (sector)
  {
    case 0: r = 1, g = f; break;          // red -> yellow
    case 1: r = 1 - f, g = 1; break;      // yellow -> green
    case 2: g = 1, b = f; break;          // green -> cyan
    default: g = 1 - f, b = 1; break;     // cyan -> blue
  }
  auto byte = [](double x) { return static_cast<uchar>(std::lround(255.0 * x)); };
  return cv::Vec3b(byte(b), byte(g), byte(r));
}

void drawPoints(cv::Mat& bgr, std::vector<ProjectedPoint> points, double near, double far, int radius)
{
  std::sort(points.begin(), points.end(), [](const ProjectedPoint& a, const ProjectedPoint& b) { return a.depth > b.depth; });
  for (const auto& p : points)
  {
    const cv::Vec3b c = depthColour(p.depth, near, far);
    const cv::Point px(static_cast<int>(std::lround(p.pixel.x)), static_cast<int>(std::lround(p.pixel.y)));
    if (radius <= 0)
    {
      if (px.x >= 0 && px.y >= 0 && px.x < bgr.cols && px.y < bgr.rows)
        bgr.at<cv::Vec3b>(px) = c;
    }
    else
      cv::circle(bgr, px, radius, cv::Scalar(c[0], c[1], c[2]), cv::FILLED, cv::LINE_8);
  }
}

std::vector<std::vector<cv::Point2d>> projectBoxEdges(const CameraModel& model, const OverlayBox& box, double min_depth)
{
  const Eigen::Vector3d h = 0.5 * box.size;
  Eigen::Vector3d corners[8];
  for (int i = 0; i < 8; ++i)
    corners[i] = box.camera_from_box *
                 Eigen::Vector3d((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(), (i & 4) ? h.z() : -h.z());
  static const int kEdges[12][2] = { { 0, 1 }, { 2, 3 }, { 4, 5 }, { 6, 7 }, { 0, 2 }, { 1, 3 },
                                     { 4, 6 }, { 5, 7 }, { 0, 4 }, { 1, 5 }, { 2, 6 }, { 3, 7 } };
  const int samples = 16;
  std::vector<std::vector<cv::Point2d>> lines;
  for (const auto& e : kEdges)
  {
    Eigen::Vector3d a = corners[e[0]], b = corners[e[1]];
    // Keep the part of the edge in front of the near plane.
    if (a.z() < min_depth && b.z() < min_depth)
      continue;
    if (a.z() < min_depth)
      a = b + (a - b) * ((b.z() - min_depth) / (b.z() - a.z()));
    else if (b.z() < min_depth)
      b = a + (b - a) * ((a.z() - min_depth) / (a.z() - b.z()));
    std::vector<cv::Point3d> pts;
    for (int s = 0; s <= samples; ++s)
    {
      const Eigen::Vector3d p = a + (b - a) * (s / double(samples));
      pts.emplace_back(p.x(), p.y(), std::max(p.z(), min_depth));
    }
    // Samples outside the image still give the edge its direction: keep them (drawing clips).
    std::vector<cv::Point2d> px;
    std::vector<bool> visible;
    model.project(pts, min_depth, px, visible, false);
    std::vector<cv::Point2d> run;
    for (std::size_t s = 0; s < pts.size(); ++s)
    {
      if (visible[s])
        run.push_back(px[s]);
      else if (!run.empty())
      {
        lines.push_back(run);
        run.clear();
      }
    }
    if (!run.empty())
      lines.push_back(run);
  }
  return lines;
}

bool boxImageRect(const CameraModel& model, const OverlayBox& box, double min_depth, cv::Rect2d& rect)
{
  const auto lines = projectBoxEdges(model, box, min_depth);
  if (lines.empty())
    return false;
  double x0 = 1e18, y0 = 1e18, x1 = -1e18, y1 = -1e18;
  for (const auto& l : lines)
    for (const auto& p : l)
    {
      x0 = std::min(x0, p.x), y0 = std::min(y0, p.y);
      x1 = std::max(x1, p.x), y1 = std::max(y1, p.y);
    }
  const cv::Rect2d image(-0.5, -0.5, model.width(), model.height());
  rect = cv::Rect2d(cv::Point2d(x0, y0), cv::Point2d(x1, y1)) & image;
  return rect.area() > 0;
}

bool drawBox(cv::Mat& bgr, const CameraModel& model, const OverlayBox& box, double min_depth, double caption_min_height)
{
  const auto lines = projectBoxEdges(model, box, min_depth);
  cv::Rect2d rect;
  if (lines.empty() || !boxImageRect(model, box, min_depth, rect))
    return false;
  const std_msgs::ColorRGBA c = colorForId(box.id);
  const cv::Scalar colour(255 * c.b, 255 * c.g, 255 * c.r);
  for (const auto& l : lines)
  {
    std::vector<cv::Point> poly;
    for (const auto& p : l)
      poly.emplace_back(static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y)));
    cv::polylines(bgr, poly, false, colour, 1, cv::LINE_AA);
  }
  if (rect.height < caption_min_height)
    return true;
  char caption[64];
  std::snprintf(caption, sizeof(caption), "#%u %.1f m/s", box.id, box.speed);
  // Caption above the box's top-left image corner, kept inside the image.
  const cv::Point at(std::max(0, std::min(static_cast<int>(rect.x), bgr.cols - 80)),
                     std::max(10, static_cast<int>(rect.y) - 3));
  cv::putText(bgr, caption, at, cv::FONT_HERSHEY_SIMPLEX, 0.35, cv::Scalar(0, 0, 0), 2, cv::LINE_AA);
  cv::putText(bgr, caption, at, cv::FONT_HERSHEY_SIMPLEX, 0.35, colour, 1, cv::LINE_AA);
  return true;
}
}  // namespace lidar_tracking

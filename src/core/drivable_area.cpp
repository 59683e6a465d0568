#include "lidar_tracking/core/drivable_area.h"

#include <algorithm>
#include <cmath>

namespace lidar_tracking
{
namespace
{
/// out[i] = 1 where in has a 1 within r cells of i; `stride` steps along a row or a column.
void dilateLine(const uint8_t* in, uint8_t* out, int n, int stride, int r)
{
  int last = -r - 1;  // index of the last set cell seen from the left
  for (int i = 0; i < n; ++i)
  {
    if (in[i * stride])
      last = i;
    out[i * stride] = i - last <= r;
  }
  last = n + r;  // from the right
  for (int i = n - 1; i >= 0; --i)
  {
    if (in[i * stride])
      last = i;
    out[i * stride] |= last - i <= r;
  }
}
}  // namespace

bool DrivableArea::set(uint32_t width, uint32_t height, float resolution, const Eigen::Isometry3d& origin,
                       const std::vector<int8_t>& cells, float margin_m, int free_threshold, std::string& error)
{
  if (width == 0 || height == 0)
  {
    error = "the grid has no cells";
    return false;
  }
  if (!(resolution > 0.0f))
  {
    error = "the grid resolution must be > 0";
    return false;
  }
  if (cells.size() != static_cast<std::size_t>(width) * height)
  {
    error = "the grid holds " + std::to_string(cells.size()) + " cells, expected width * height = " +
            std::to_string(static_cast<std::size_t>(width) * height);
    return false;
  }
  width_ = width;
  height_ = height;
  resolution_ = resolution;
  map_to_grid_ = origin.inverse();
  mask_.assign(cells.size(), 0);
  for (std::size_t i = 0; i < cells.size(); ++i)
    mask_[i] = cells[i] >= 0 && cells[i] <= free_threshold;
  // Dilate by the margin with a square structuring element of the margin's radius: a 1-D
  // dilation along the rows, then along the columns of the result.
  const int r = static_cast<int>(std::ceil(std::max(0.0f, margin_m) / resolution));
  if (r > 0)
  {
    std::vector<uint8_t> rows(mask_.size());
    for (uint32_t y = 0; y < height; ++y)
      dilateLine(&mask_[y * width], &rows[y * width], static_cast<int>(width), 1, r);
    for (uint32_t x = 0; x < width; ++x)
      dilateLine(&rows[x], &mask_[x], static_cast<int>(height), static_cast<int>(width), r);
  }
  return true;
}

long DrivableArea::cellIndex(double x, double y) const
{
  const Eigen::Vector3d g = map_to_grid_ * Eigen::Vector3d(x, y, 0.0);
  const double cx = std::floor(g.x() / resolution_), cy = std::floor(g.y() / resolution_);
  if (cx < 0 || cy < 0 || cx >= width_ || cy >= height_)
    return -1;
  return static_cast<long>(cy) * static_cast<long>(width_) + static_cast<long>(cx);
}

bool DrivableArea::drivable(double x, double y) const
{
  const long i = cellIndex(x, y);
  return i >= 0 && mask_[static_cast<std::size_t>(i)] != 0;
}

bool DrivableArea::covers(double x, double y) const
{
  const Eigen::Vector3d g = map_to_grid_ * Eigen::Vector3d(x, y, 0.0);
  return g.x() >= 0 && g.y() >= 0 && g.x() < width_ * static_cast<double>(resolution_) &&
         g.y() < height_ * static_cast<double>(resolution_);
}

double DrivableArea::drivableFraction(double x, double y, double yaw, double length, double width) const
{
  const double step = 0.5 * resolution_;
  const int nl = std::max(1, static_cast<int>(std::ceil(std::max(0.0, length) / step)));
  const int nw = std::max(1, static_cast<int>(std::ceil(std::max(0.0, width) / step)));
  const double c = std::cos(yaw), s = std::sin(yaw);
  int on_map = 0, on_road = 0;
  for (int i = 0; i < nl; ++i)
    for (int j = 0; j < nw; ++j)
    {
      // Sample at the centre of each of the nl x nw sub-rectangles of the footprint.
      const double a = ((i + 0.5) / nl - 0.5) * length, b = ((j + 0.5) / nw - 0.5) * width;
      const long cell = cellIndex(x + c * a - s * b, y + s * a + c * b);
      if (cell < 0)
        continue;
      ++on_map;
      on_road += mask_[static_cast<std::size_t>(cell)] != 0;
    }
  return on_map > 0 ? static_cast<double>(on_road) / on_map : -1.0;
}

void DrivableArea::filter(const Cloud& in, const Eigen::Isometry3d& sensor_to_map, Cloud& out) const
{
  out.clear();
  out.header = in.header;
  out.points.reserve(in.points.size());
  const Eigen::Isometry3d to_grid = map_to_grid_ * sensor_to_map;
  for (const auto& p : in.points)
  {
    const Eigen::Vector3d g = to_grid * Eigen::Vector3d(p.x, p.y, p.z);
    const double cx = std::floor(g.x() / resolution_), cy = std::floor(g.y() / resolution_);
    if (cx < 0 || cy < 0 || cx >= width_ || cy >= height_)
      continue;
    if (mask_[static_cast<std::size_t>(cy) * width_ + static_cast<std::size_t>(cx)])
      out.points.push_back(p);
  }
  out.width = static_cast<uint32_t>(out.points.size());
  out.height = 1;
  out.is_dense = true;
}
}  // namespace lidar_tracking

// ---- map_server-style map files ------------------------------------------------------------
#include <opencv2/imgcodecs.hpp>
#include <yaml-cpp/yaml.h>

#include <filesystem>

namespace lidar_tracking
{
bool loadMapFile(const std::string& yaml_path, MapFile& out, std::string& error)
{
  try
  {
    const YAML::Node doc = YAML::LoadFile(yaml_path);
    for (const char* key : { "image", "resolution", "origin", "occupied_thresh", "free_thresh" })
      if (!doc[key])
      {
        error = yaml_path + ": missing key '" + key + "'";
        return false;
      }
    std::filesystem::path image = doc["image"].as<std::string>();
    if (image.is_relative())
      image = std::filesystem::path(yaml_path).parent_path() / image;
    const double resolution = doc["resolution"].as<double>();
    const std::vector<double> origin = doc["origin"].as<std::vector<double>>();
    const bool negate = doc["negate"] ? doc["negate"].as<int>() != 0 : false;
    const double occupied = doc["occupied_thresh"].as<double>(), free = doc["free_thresh"].as<double>();
    if (!(resolution > 0.0))
    {
      error = yaml_path + ": resolution must be > 0";
      return false;
    }
    if (origin.size() != 3)
    {
      error = yaml_path + ": origin must be [x, y, yaw]";
      return false;
    }
    if (!(free >= 0.0 && free <= occupied && occupied <= 1.0))
    {
      error = yaml_path + ": need 0 <= free_thresh <= occupied_thresh <= 1";
      return false;
    }
    const cv::Mat grey = cv::imread(image.string(), cv::IMREAD_GRAYSCALE);
    if (grey.empty())
    {
      error = yaml_path + ": cannot read the image " + image.string();
      return false;
    }
    out.width = static_cast<uint32_t>(grey.cols);
    out.height = static_cast<uint32_t>(grey.rows);
    out.resolution = static_cast<float>(resolution);
    out.origin = Eigen::Translation3d(origin[0], origin[1], 0.0) * Eigen::AngleAxisd(origin[2], Eigen::Vector3d::UnitZ());
    out.cells.assign(static_cast<std::size_t>(out.width) * out.height, -1);
    for (int row = 0; row < grey.rows; ++row)
    {
      const uint8_t* px = grey.ptr<uint8_t>(row);
      int8_t* cell = out.cells.data() + static_cast<std::size_t>(grey.rows - 1 - row) * out.width;  // image top = far y
      for (int col = 0; col < grey.cols; ++col)
      {
        const double p = negate ? px[col] / 255.0 : (255 - px[col]) / 255.0;
        cell[col] = p > occupied ? 100 : (p < free ? 0 : -1);
      }
    }
    return true;
  }
  catch (const std::exception& e)
  {
    error = yaml_path + ": " + e.what();
    return false;
  }
}
}  // namespace lidar_tracking

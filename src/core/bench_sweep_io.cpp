#include "lidar_tracking/bench/sweep_io.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace lidar_tracking
{
namespace bench
{
namespace fs = std::filesystem;

std::vector<std::string> listSweeps(const std::string& dir)
{
  std::vector<std::string> out;
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    return out;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.is_regular_file() && e.path().extension() == ".bin")
      out.push_back(e.path().string());
  std::sort(out.begin(), out.end());
  return out;
}

std::string resolveSweepDir(const std::string& data, const std::string& seq, std::string& error)
{
  const fs::path root(data);
  for (const fs::path& candidate : { root / "velodyne" / seq, root / "velodyne", root })
    if (!listSweeps(candidate.string()).empty())
      return candidate.string();
  error = "no *.bin sweeps under " + (root / "velodyne" / seq).string() + ", " + (root / "velodyne").string() +
          " or " + root.string();
  return "";
}

void assignRingsFromOrder(Cloud& cloud)
{
  auto& pts = cloud.points;
  if (pts.empty())
    return;
  // Unwrapped azimuth: consecutive differences folded into (-pi, pi], as numpy.unwrap does.
  const double two_pi = 2.0 * M_PI;
  std::vector<double> u(pts.size());
  u[0] = std::atan2(static_cast<double>(pts[0].y), static_cast<double>(pts[0].x));
  double prev = u[0];
  for (std::size_t i = 1; i < pts.size(); ++i)
  {
    const double a = std::atan2(static_cast<double>(pts[i].y), static_cast<double>(pts[i].x));
    double d = a - prev;
    if (std::abs(d) > M_PI)
      d -= two_pi * std::floor((d + M_PI) / two_pi);
    u[i] = u[i - 1] + d;
    prev = a;
  }
  const double direction = u.back() >= u.front() ? 1.0 : -1.0;
  double s = 0.0;
  for (std::size_t i = 0; i < pts.size(); ++i)
  {
    s = std::max(s, direction * (u[i] - u[0]));
    const double ring = std::floor(s / two_pi);
    pts[i].ring = static_cast<uint16_t>(std::min(65534.0, std::max(0.0, ring)));
  }
}

bool loadKittiBin(const std::string& path, Cloud& cloud, std::string& error)
{
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in)
  {
    error = path + ": cannot open";
    return false;
  }
  const std::streamsize bytes = in.tellg();
  if (bytes < 0 || bytes % 16 != 0)
  {
    std::ostringstream os;
    os << path << ": " << bytes << " bytes is not a whole number of 16-byte points (truncated file?)";
    error = os.str();
    return false;
  }
  std::vector<float> raw(static_cast<std::size_t>(bytes) / sizeof(float));
  in.seekg(0);
  if (!in.read(reinterpret_cast<char*>(raw.data()), bytes))
  {
    error = path + ": read failed";
    return false;
  }
  const std::size_t n = raw.size() / 4;
  cloud.clear();
  cloud.points.resize(n);
  for (std::size_t i = 0; i < n; ++i)
  {
    auto& p = cloud.points[i];
    p.x = raw[4 * i];
    p.y = raw[4 * i + 1];
    p.z = raw[4 * i + 2];
    p.intensity = raw[4 * i + 3];
    p.label = 0;
  }
  assignRingsFromOrder(cloud);
  cloud.width = static_cast<uint32_t>(n);
  cloud.height = 1;
  cloud.is_dense = true;
  cloud.header.frame_id = "velodyne";
  return true;
}

namespace
{
bool writeNpy(const std::string& path, const std::string& descr, const std::string& shape, const void* data,
              std::size_t bytes)
{
  std::string header = "{'descr': '" + descr + "', 'fortran_order': False, 'shape': " + shape + ", }";
  // Magic (6) + version (2) + header length (2) + header, padded with spaces to 64 bytes, '\n' last.
  const std::size_t unpadded = 10 + header.size() + 1;
  header.append((64 - unpadded % 64) % 64, ' ');
  header.push_back('\n');
  std::ofstream out(path, std::ios::binary);
  if (!out)
    return false;
  const uint16_t len = static_cast<uint16_t>(header.size());
  out.write("\x93NUMPY\x01\x00", 8);
  const char len_le[2] = { static_cast<char>(len & 0xFF), static_cast<char>(len >> 8) };
  out.write(len_le, 2);
  out.write(header.data(), static_cast<std::streamsize>(header.size()));
  out.write(static_cast<const char*>(data), static_cast<std::streamsize>(bytes));
  return static_cast<bool>(out);
}
}  // namespace

bool writeNpyFloat32(const std::string& path, const std::vector<float>& data, std::size_t rows, std::size_t cols)
{
  if (data.size() != rows * cols)
    return false;
  return writeNpy(path, "<f4", "(" + std::to_string(rows) + ", " + std::to_string(cols) + ")", data.data(),
                  data.size() * sizeof(float));
}

bool writeNpyInt64(const std::string& path, const std::vector<int64_t>& data)
{
  return writeNpy(path, "<i8", "(" + std::to_string(data.size()) + ",)", data.data(), data.size() * sizeof(int64_t));
}
}  // namespace bench
}  // namespace lidar_tracking

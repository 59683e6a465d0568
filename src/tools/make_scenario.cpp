// make_scenario: generate a simulator scenario as a rosbag.
//
// The bag is written to a temporary file beside the target and renamed at the end, so an
// interrupted or failed run never leaves a partial bag under the requested name.
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <string>

#include <unistd.h>

#include "lidar_tracking/ros/scenario_bag_writer.h"
#include "lidar_tracking/sim/presets.h"

namespace
{
const char* kUsage =
    "usage: make_scenario --preset P --seed N --duration S --out BAG [--lidar hdl64|argoverse] [--no-camera]\n"
    "\n"
    "Generate a simulated drive as a rosbag: /points, /tf, /tf_static, /odom, /ground_truth/objects,\n"
    "/map/drivable_area and /camera_front/{camera_info,image_raw,instance_mask}.\n"
    "Same preset + seed + options -> byte-identical bag.\n"
    "\n"
    "  --preset P     urban_intersection (default), multi_lane, hilly_street, crowded_pedestrian\n"
    "  --seed N       non-negative integer (default 0): varies scenery and sensor noise\n"
    "  --duration S   seconds of simulated time, > 0 (default 20)\n"
    "  --out BAG      output bag path (required)\n"
    "  --lidar L      hdl64 (default, KITTI-like 64 beams) or argoverse (two stacked 32-beam)\n"
    "  --no-camera    skip the camera topics (faster, smaller)\n"
    "  --help         this text\n"
    "\n"
    "Exit codes: 0 ok, 2 bad arguments or unwritable output, 1 failure while generating.\n";

int usageError(const std::string& msg)
{
  std::cerr << "make_scenario: " << msg << "\n(see make_scenario --help)\n";
  return 2;
}

bool parseUnsigned(const std::string& s, uint64_t* out)
{
  if (s.empty() || s.find_first_not_of("0123456789") != std::string::npos || s.size() > 19)
    return false;
  *out = std::stoull(s);
  return true;
}

bool parseSeconds(const std::string& s, double* out)
{
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || *end != '\0' || errno != 0)
    return false;
  *out = v;
  return true;
}
}  // namespace

int main(int argc, char** argv)
{
  lidar_tracking::ScenarioConfig cfg;
  std::string out;
  for (int i = 1; i < argc; ++i)
  {
    const std::string a = argv[i];
    auto value = [&](std::string* v) {
      if (i + 1 >= argc)
        return false;
      *v = argv[++i];
      return true;
    };
    std::string v;
    if (a == "--help" || a == "-h")
    {
      std::cout << kUsage;
      return 0;
    }
    else if (a == "--no-camera")
      cfg.camera = false;
    else if (a == "--preset")
    {
      if (!value(&v))
        return usageError("--preset needs a value");
      if (!lidar_tracking::sim::isPreset(v))
        return usageError("unknown preset '" + v +
                          "' (expected urban_intersection, multi_lane, hilly_street or crowded_pedestrian)");
      cfg.preset = v;
    }
    else if (a == "--seed")
    {
      if (!value(&v) || !parseUnsigned(v, &cfg.seed))
        return usageError("--seed needs a non-negative integer");
    }
    else if (a == "--duration")
    {
      if (!value(&v) || !parseSeconds(v, &cfg.duration))
        return usageError("--duration needs a number of seconds");
      if (!(cfg.duration > 0) || cfg.duration > 3600)
        return usageError("--duration must be > 0 and at most 3600 s, got " + v);
    }
    else if (a == "--out")
    {
      if (!value(&out) || out.empty())
        return usageError("--out needs a path");
    }
    else if (a == "--lidar")
    {
      if (!value(&v) || (v != "hdl64" && v != "argoverse"))
        return usageError("--lidar must be hdl64 or argoverse");
      cfg.lidar = v;
    }
    else
      return usageError("unknown argument '" + a + "'");
  }
  if (out.empty())
    return usageError("--out BAG is required");

  // The temporary file lives beside the target so the final rename is atomic (same filesystem).
  const size_t slash = out.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "." : out.substr(0, slash + 1);
  const std::string base = slash == std::string::npos ? out : out.substr(slash + 1);
  if (base.empty())
    return usageError("--out must name a file, got '" + out + "'");
  const std::string tmp = dir + (slash == std::string::npos ? "/" : "") + "." + base + ".partial";
  {
    FILE* f = std::fopen(tmp.c_str(), "wb");
    if (!f)
      return usageError("cannot write '" + out + "': " + std::strerror(errno));
    std::fclose(f);
  }
  try
  {
    const lidar_tracking::ScenarioStats st = lidar_tracking::writeScenarioBag(cfg, tmp);
    if (std::rename(tmp.c_str(), out.c_str()) != 0)
    {
      const std::string err = std::strerror(errno);
      std::remove(tmp.c_str());
      std::cerr << "make_scenario: cannot rename to '" << out << "': " << err << "\n";
      return 2;
    }
    std::printf("make_scenario: %s  preset=%s seed=%llu lidar=%s: %d sweeps, %.0f points/sweep, %d images, "
                "%.1f s\n",
                out.c_str(), cfg.preset.c_str(), static_cast<unsigned long long>(cfg.seed), cfg.lidar.c_str(),
                st.sweeps, st.mean_points, st.images, st.seconds);
  }
  catch (const std::invalid_argument& e)
  {
    std::remove(tmp.c_str());
    return usageError(e.what());
  }
  catch (const std::exception& e)
  {
    std::remove(tmp.c_str());
    std::cerr << "make_scenario: failed: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

#include "lidar_tracking/core/prefilter.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_set>

namespace lidar_tracking
{
bool parseThinning(const std::string& name, Thinning& out)
{
  if (name == "none")
    out = Thinning::None;
  else if (name == "voxel")
    out = Thinning::Voxel;
  else if (name == "uniform")
    out = Thinning::Uniform;
  else
    return false;
  return true;
}

std::string validate(const PrefilterConfig& cfg)
{
  if (!(cfg.min_range >= 0.0f))
    return "min_range must be >= 0";
  if (!(cfg.max_range > cfg.min_range))
    return "max_range must be greater than min_range";
  if (cfg.thinning == Thinning::Voxel && !(cfg.voxel_size > 0.0f))
    return "voxel_size must be > 0";
  if (cfg.thinning == Thinning::Uniform && cfg.uniform_n < 1)
    return "uniform_n must be >= 1";
  return "";
}

namespace
{
/// Packs integer voxel coordinates into one key (21 bits each, enough for +-100 km at 0.1 m).
uint64_t voxelKey(float x, float y, float z, float inv)
{
  const auto q = [inv](float v) { return static_cast<uint64_t>(static_cast<int64_t>(std::floor(v * inv)) + (1 << 20)) & 0x1FFFFF; };
  return (q(x) << 42) | (q(y) << 21) | q(z);
}
}  // namespace

void prefilter(const Cloud& in, const PrefilterConfig& cfg, Cloud& out)
{
  out.clear();
  out.header = in.header;
  const float min_r2 = cfg.min_range * cfg.min_range;
  // At most the largest float, so that a point with an infinite x or y (r2 = inf) fails the
  // range test whatever max_range is; a NaN fails every comparison.
  const float max_r2 = std::min(cfg.max_range * cfg.max_range, std::numeric_limits<float>::max());
  std::unordered_set<uint64_t> voxels;
  const float inv_voxel = cfg.thinning == Thinning::Voxel ? 1.0f / cfg.voxel_size : 0.0f;
  std::size_t kept_before_uniform = 0;
  const Eigen::Matrix<float, 3, 4> ego_from_cloud = cfg.cloud_to_ego.matrix().topRows<3>();
  // The ego box's horizontal reach from the cloud's origin (its corners in the cloud's frame,
  // padded by 1 cm): a point farther out cannot be inside it and skips the transform.
  float ego_reach2 = 0.0f;
  if (cfg.ego_enabled)
  {
    const Eigen::Isometry3f ego_to_cloud = cfg.cloud_to_ego.inverse();
    for (int k = 0; k < 8; ++k)
    {
      const Eigen::Vector3f corner(k & 1 ? cfg.ego.max_x : cfg.ego.min_x, k & 2 ? cfg.ego.max_y : cfg.ego.min_y,
                                   k & 4 ? cfg.ego.max_z : cfg.ego.min_z);
      const Eigen::Vector3f q = ego_to_cloud * corner;
      const float reach = std::hypot(q.x(), q.y()) + 0.01f;
      ego_reach2 = std::max(ego_reach2, reach * reach);
    }
  }
  // The configuration in locals, which the stores into the output cannot alias.
  const AxisBox crop = cfg.crop, ego = cfg.ego;
  const bool crop_enabled = cfg.crop_enabled, ego_enabled = cfg.ego_enabled;
  const Thinning thinning = cfg.thinning;
  const std::size_t uniform_n = static_cast<std::size_t>(std::max(1, cfg.uniform_n));
  out.points.reserve(in.points.size());
  for (const auto& p : in.points)
  {
    // The range test also drops non-finite x and y (see max_r2); z is tested on its own.
    const float r2 = p.x * p.x + p.y * p.y;
    if (!(r2 >= min_r2 && r2 <= max_r2 && std::abs(p.z) <= std::numeric_limits<float>::max()))
      continue;
    if (crop_enabled && !crop.contains(p.x, p.y, p.z))
      continue;
    if (ego_enabled && r2 <= ego_reach2)
    {
      const Eigen::Vector3f q = ego_from_cloud * Eigen::Vector4f(p.x, p.y, p.z, 1.0f);
      if (ego.contains(q.x(), q.y(), q.z()))
        continue;
    }
    if (thinning == Thinning::Uniform && (kept_before_uniform++ % uniform_n) != 0)
      continue;
    if (thinning == Thinning::Voxel && !voxels.insert(voxelKey(p.x, p.y, p.z, inv_voxel)).second)
      continue;
    out.points.push_back(p);
  }
  out.width = static_cast<uint32_t>(out.points.size());
  out.height = 1;
  out.is_dense = true;
}
}  // namespace lidar_tracking

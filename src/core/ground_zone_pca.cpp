// zone_pca ground segmentation: local ground planes over a concentric zone model.
//
// Why local planes: one plane through a whole sweep cannot follow a crowned road, a ramp or a
// hill, and its inlier band either eats low objects or leaves ground behind. Bins of a polar
// grid are small enough to be planar, and bins grow with range so that far bins still hold
// points. Each bin's plane must be upright, flat and continuous in height with the ground found
// closer to the sensor in the same direction; the continuity test is what rejects car roofs,
// bonnets and tables, which are upright and flat but float above the surrounding ground.
#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>

#include "lidar_tracking/core/ground_segmentation.h"

namespace lidar_tracking
{
namespace
{
constexpr int kAngularCells = 360;
constexpr float kTwoPi = 6.283185307179586f;

/// atan2 in [0, 2pi) with about 1e-4 rad error: bins are degrees wide, std::atan2 is slow.
/// Written with selects instead of branches so the compiler can keep it branch-free.
inline float fastAngle(float y, float x)
{
  const float ax = std::fabs(x), ay = std::fabs(y);
  const float mx = std::max(ax, ay), mn = std::min(ax, ay);
  const float a = mn / std::max(mx, 1e-30f), s = a * a;
  float r = ((-0.0464964749f * s + 0.15931422f) * s - 0.327622764f) * s * a + a;
  r = ay > ax ? 1.57079637f - r : r;
  r = x < 0 ? 3.14159274f - r : r;
  r = y < 0 ? kTwoPi - r : r;
  return r >= kTwoPi ? 0.0f : r;
}

/// Last accepted ground height per direction (1 deg cells): height and the range it was seen at.
struct GroundReference
{
  float height[kAngularCells];
  float range[kAngularCells];

  explicit GroundReference(float sensor_height)
  {
    std::fill(height, height + kAngularCells, -sensor_height);
    std::fill(range, range + kAngularCells, 0.0f);
  }

  /// Mean height and range over the cells in [a0, a1).
  void lookup(float a0, float a1, float& h, float& r) const
  {
    int c0 = static_cast<int>(a0 * kAngularCells / kTwoPi), c1 = static_cast<int>(std::ceil(a1 * kAngularCells / kTwoPi));
    c1 = std::max(c1, c0 + 1);
    float sh = 0, sr = 0;
    for (int c = c0; c < c1; ++c)
    {
      sh += height[c % kAngularCells];
      sr += range[c % kAngularCells];
    }
    h = sh / static_cast<float>(c1 - c0);
    r = sr / static_cast<float>(c1 - c0);
  }

  void store(float a0, float a1, float h, float r)
  {
    int c0 = static_cast<int>(a0 * kAngularCells / kTwoPi), c1 = static_cast<int>(std::ceil(a1 * kAngularCells / kTwoPi));
    c1 = std::max(c1, c0 + 1);
    for (int c = c0; c < c1; ++c)
    {
      height[c % kAngularCells] = h;
      range[c % kAngularCells] = r;
    }
  }
};

struct PlaneFit
{
  Eigen::Vector3f normal{ 0, 0, 1 };
  Eigen::Vector3f mean{ 0, 0, 0 };
  float flatness = 0;  // smallest eigenvalue of the scatter (m^2)
};

/// One point of a bin: coordinates and its index in the cloud, 16 bytes; the counting sort
/// scatters these (one store per point), each bin is then unpacked into a BinSpan.
struct BinPoint
{
  float x, y, z;
  int idx;
};

/// One bin's points as structure of arrays, for four-wide processing (the arrays are padded by
/// four entries, so a load at the bin's end never leaves them).
struct BinSpan
{
  const float* x;
  const float* y;
  const float* z;
  const int* idx;
  int n;
};

/// Four floats in one SSE register (GCC / Clang vector extension; plain SSE2 code).
typedef float Vec4 __attribute__((vector_size(16)));
typedef int32_t Vec4i __attribute__((vector_size(16)));

inline Vec4 load4(const float* p)
{
  Vec4 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

inline Vec4 splat(float v) { return Vec4{ v, v, v, v }; }

inline Vec4 select(Vec4i mask, Vec4 v)  // v where mask, else 0
{
  return reinterpret_cast<Vec4>(reinterpret_cast<Vec4i>(v) & mask);
}

inline Vec4 abs4(Vec4 v)
{
  return reinterpret_cast<Vec4>(reinterpret_cast<Vec4i>(v) & Vec4i{ 0x7fffffff, 0x7fffffff, 0x7fffffff, 0x7fffffff });
}

inline float sum4(Vec4 v) { return (v[0] + v[1]) + (v[2] + v[3]); }

/// PCA plane through the points of @p bin selected by use(x, y, z), four points at a time
/// (use returns a lane mask). Sums are taken relative to the bin's first point, so float
/// accumulation keeps its precision far out; the four lanes are partial sums.
template <typename Pred>
bool fitPlane(const BinSpan& bin, Pred use, PlaneFit& fit)
{
  const float ox = bin.x[0], oy = bin.y[0], oz = bin.z[0];
  const Vec4 o_x = splat(ox), o_y = splat(oy), o_z = splat(oz);
  const Vec4 zero = splat(0.0f);
  Vec4 ax = zero, ay = zero, az = zero, axx = zero, axy = zero, axz = zero, ayy = zero, ayz = zero, azz = zero;
  Vec4i an = { 0, 0, 0, 0 };
  const Vec4i lane = { 0, 1, 2, 3 };
  for (int k = 0; k < bin.n; k += 4)
  {
    const Vec4 x = load4(bin.x + k), y = load4(bin.y + k), z = load4(bin.z + k);
    const Vec4i m = use(x, y, z) & (lane < (bin.n - k));
    const Vec4 dx = select(m, x - o_x), dy = select(m, y - o_y), dz = select(m, z - o_z);
    ax += dx, ay += dy, az += dz;
    axx += dx * dx, axy += dx * dy, axz += dx * dz, ayy += dy * dy, ayz += dy * dz, azz += dz * dz;
    an -= m;  // a selected lane is -1
  }
  const int n = an[0] + an[1] + an[2] + an[3];
  if (n < 3)
    return false;
  const float sx = sum4(ax), sy = sum4(ay), sz = sum4(az), sxx = sum4(axx), sxy = sum4(axy), sxz = sum4(axz),
              syy = sum4(ayy), syz = sum4(ayz), szz = sum4(azz);
  const double inv = 1.0 / n;
  const Eigen::Vector3d m(sx * inv, sy * inv, sz * inv);
  Eigen::Matrix3d cov;
  cov << sxx * inv - m.x() * m.x(), sxy * inv - m.x() * m.y(), sxz * inv - m.x() * m.z(),  //
      sxy * inv - m.x() * m.y(), syy * inv - m.y() * m.y(), syz * inv - m.y() * m.z(),     //
      sxz * inv - m.x() * m.z(), syz * inv - m.y() * m.z(), szz * inv - m.z() * m.z();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(cov);
  Eigen::Vector3d normal = es.eigenvectors().col(0);
  if (normal.z() < 0)
    normal = -normal;
  fit.normal = normal.cast<float>();
  fit.mean = Eigen::Vector3f(static_cast<float>(m.x()) + ox, static_cast<float>(m.y()) + oy, static_cast<float>(m.z()) + oz);
  fit.flatness = static_cast<float>(std::max(0.0, es.eigenvalues()(0)));
  return true;
}

/// The polar bin layout of one configuration, precomputed once: rings over all zones in order,
/// and a lookup table from range to ring so a point needs no search over the zone edges.
struct BinLayout
{
  std::vector<float> zone_edges;
  std::vector<int> zone_rings, zone_sectors;
  float min_range = 0, max_range = 0;

  float lo = 0, hi = 0, lo2 = 0, hi2 = 0;
  std::vector<float> ring_lo;        // inner edge of every ring (all zones), plus hi at the end
  std::vector<int> ring_first_bin;   // bin index of sector 0 of every ring
  std::vector<int> ring_sectors;     // sectors of every ring
  std::vector<float> ring_scale;     // sectors / 2pi
  std::vector<float> ring_lo2;       // ring_lo squared, plus infinity at the end
  std::vector<int16_t> lut;          // ring at squared range c * step2
  float inv_step2 = 0;
  int bins = 0;

  bool matches(const GroundConfig& c) const
  {
    return c.zone_edges == zone_edges && c.zone_rings == zone_rings && c.zone_sectors == zone_sectors &&
           c.min_range == min_range && c.max_range == max_range;
  }

  void build(const GroundConfig& c)
  {
    zone_edges = c.zone_edges, zone_rings = c.zone_rings, zone_sectors = c.zone_sectors;
    min_range = c.min_range, max_range = c.max_range;
    lo = std::max(c.min_range, c.zone_edges.front()), hi = std::min(c.max_range, c.zone_edges.back());
    lo2 = lo * lo, hi2 = hi * hi;
    ring_lo.clear(), ring_first_bin.clear(), ring_sectors.clear(), ring_scale.clear();
    int bin = 0;
    for (std::size_t z = 0; z < c.zone_rings.size(); ++z)
    {
      const float ring_w = (c.zone_edges[z + 1] - c.zone_edges[z]) / c.zone_rings[z];
      for (int k = 0; k < c.zone_rings[z]; ++k)
      {
        ring_lo.push_back(c.zone_edges[z] + k * ring_w);
        ring_first_bin.push_back(bin);
        ring_sectors.push_back(c.zone_sectors[z]);
        ring_scale.push_back(c.zone_sectors[z] / kTwoPi);
        bin += c.zone_sectors[z];
      }
    }
    ring_lo.push_back(c.zone_edges.back());
    ring_lo2.clear();
    for (float r : ring_lo)
      ring_lo2.push_back(r * r);
    ring_lo2.push_back(std::numeric_limits<float>::infinity());  // no ring after the last
    bins = bin;
    // The table is indexed by squared range (no square root per point). A step below the
    // narrowest ring in r^2 (the innermost ring) puts at most one ring edge inside a cell.
    float min_width2 = std::numeric_limits<float>::infinity();
    for (std::size_t g = 0; g + 1 < ring_lo.size(); ++g)
      min_width2 = std::min(min_width2, ring_lo2[g + 1] - ring_lo2[g]);
    const float step2 = 0.5f * min_width2;
    inv_step2 = 1.0f / step2;
    lut.assign(static_cast<std::size_t>(hi2 * inv_step2) + 2, 0);
    int ring = 0;
    for (std::size_t cell = 0; cell < lut.size(); ++cell)
    {
      const float r2 = cell * step2;
      while (ring + 1 < static_cast<int>(ring_sectors.size()) && r2 >= ring_lo2[ring + 1])
        ++ring;
      lut[cell] = static_cast<int16_t>(ring);
    }
    buildCellTable(fine, 0.05f, 12.0f);
    buildCellTable(middle, 0.125f, 24.0f);
    buildCellTable(coarse, 0.25f, 48.0f);
  }

  /// Ring of squared range r2 (lo^2 <= r2 < hi^2); non-decreasing in r2.
  int ringOf(float r2) const
  {
    const int ring = lut[static_cast<std::size_t>(r2 * inv_step2)];
    return ring + (r2 >= ring_lo2[ring + 1]);
  }

  int sectorOf(int ring, float x, float y) const
  {
    return std::min(ring_sectors[ring] - 1, static_cast<int>(fastAngle(y, x) * ring_scale[ring]));
  }

  /// Bin of a point at squared horizontal range r2 (lo^2 <= r2 < hi^2) and position (x, y).
  int exactBin(float r2, float x, float y) const
  {
    const int ring = ringOf(r2);
    return ring_first_bin[ring] + sectorOf(ring, x, y);
  }

  static constexpr int16_t kStraddles = -2;

  /// A Cartesian grid of square cells around the sensor, each holding the bin of all its
  /// points (-1: none), or kStraddles when a bin edge crosses it.
  struct CellTable
  {
    float extent = 0, inv_cell = 0;
    int count = 0;
    std::vector<int16_t> cells;

    /// The cell's entry, or kStraddles outside the table.
    int lookup(float x, float y) const
    {
      if (!(std::fabs(x) < extent && std::fabs(y) < extent))
        return kStraddles;
      const int cx = std::min(count - 1, static_cast<int>((x + extent) * inv_cell));
      const int cy = std::min(count - 1, static_cast<int>((y + extent) * inv_cell));
      return cells[static_cast<std::size_t>(cy) * count + cx];
    }
  };
  // Fine cells near the sensor, where bins are small and most points are; coarser farther out.
  // Together about 0.9 MB, built once per configuration (about 20 ms).
  CellTable fine, middle, coarse;

  /// Bin of any point, -1 outside the zones. Most points are answered by a cell table; points
  /// in cells that straddle a bin edge, and beyond the tables, are computed.
  int binOf(float x, float y) const
  {
    int v = fine.lookup(x, y);
    if (v == kStraddles)
      v = middle.lookup(x, y);
    if (v == kStraddles)
      v = coarse.lookup(x, y);
    if (v != kStraddles)
      return v;
    const float r2 = x * x + y * y;
    return r2 >= lo2 && r2 < hi2 ? exactBin(r2, x, y) : -1;
  }

  /**
   * A cell gets a bin when all of it lies in one ring (its nearest and farthest squared ranges
   * map to the same ring; ringOf is monotonic) and one sector (its four corners, which bound
   * its angles, map to the same sector, and it does not cross the +x axis where the angle
   * wraps). fastAngle is monotonic in the true angle, so the table gives the same bin as
   * exactBin() for every point inside such a cell.
   */
  void buildCellTable(CellTable& t, float cell_size, float extent) const
  {
    if (bins > std::numeric_limits<int16_t>::max())
    {
      t = CellTable();  // more bins than a cell can name: every point takes the exact path
      return;
    }
    t.extent = std::min(hi, extent);
    t.count = static_cast<int>(std::ceil(2.0f * t.extent / cell_size));
    t.inv_cell = t.count / (2.0f * t.extent);
    const float size = 1.0f / t.inv_cell;
    t.cells.assign(static_cast<std::size_t>(t.count) * t.count, kStraddles);
    for (int cy = 0; cy < t.count; ++cy)
      for (int cx = 0; cx < t.count; ++cx)
      {
        const float x0 = -t.extent + cx * size, x1 = x0 + size, y0 = -t.extent + cy * size, y1 = y0 + size;
        const float dx = x0 > 0 ? x0 : (x1 < 0 ? -x1 : 0.0f), dy = y0 > 0 ? y0 : (y1 < 0 ? -y1 : 0.0f);
        const float fx = std::max(std::fabs(x0), std::fabs(x1)), fy = std::max(std::fabs(y0), std::fabs(y1));
        const float rmin2 = dx * dx + dy * dy, rmax2 = fx * fx + fy * fy;
        int16_t& v = t.cells[static_cast<std::size_t>(cy) * t.count + cx];
        if (rmax2 < lo2 || rmin2 >= hi2)
        {
          v = -1;
          continue;
        }
        if (rmin2 < lo2 || rmax2 >= hi2)
          continue;  // straddles the inner or outer limit
        const int ring = ringOf(rmin2);
        if (ringOf(rmax2) != ring || (y0 <= 0.0f && y1 >= 0.0f && x1 >= 0.0f) || (dx == 0.0f && dy == 0.0f))
          continue;
        const int sector = sectorOf(ring, x0, y0);
        if (sectorOf(ring, x1, y0) != sector || sectorOf(ring, x0, y1) != sector || sectorOf(ring, x1, y1) != sector)
          continue;
        v = static_cast<int16_t>(ring_first_bin[ring] + sector);
      }
  }
};
}  // namespace

struct GroundSegmenter::Workspace
{
  BinLayout layout;
  std::vector<int> bin_of;       // per point, -1 outside the zones
  std::vector<int> start;        // per bin: first entry in pts (bins + 1 entries)
  std::vector<int> fill;
  std::vector<BinPoint> pts;      // points sorted by bin
  std::vector<float> bx, by, bz;  // one bin's points unpacked (padded by 4)
  std::vector<int> bi;
  std::vector<float> zs;
};

GroundSegmenter::GroundSegmenter() : ws_(new Workspace) {}
GroundSegmenter::~GroundSegmenter() = default;
GroundSegmenter::GroundSegmenter(GroundSegmenter&&) noexcept = default;
GroundSegmenter& GroundSegmenter::operator=(GroundSegmenter&&) noexcept = default;

/// Implemented in ground_plane_ransac.cpp.
void segmentPlaneRansac(const Cloud& cloud, const GroundConfig& cfg, std::vector<uint8_t>& is_ground);

namespace
{
void segmentZonePca(const Cloud& cloud, const GroundConfig& cfg, GroundSegmenter::Workspace& ws,
                    std::vector<uint8_t>& is_ground);
}

void GroundSegmenter::segment(const Cloud& cloud, const GroundConfig& cfg, std::vector<uint8_t>& is_ground)
{
  is_ground.assign(cloud.points.size(), 0);
  switch (cfg.method)
  {
    case GroundMethod::PlaneRansac:
      segmentPlaneRansac(cloud, cfg, is_ground);
      break;
    case GroundMethod::ZonePca:
      segmentZonePca(cloud, cfg, *ws_, is_ground);
      break;
  }
}

namespace
{
/// Copies one bin's points into the workspace's structure-of-arrays buffers.
BinSpan unpack(const BinPoint* pts, int n, GroundSegmenter::Workspace& ws)
{
  const std::size_t padded = static_cast<std::size_t>(n) + 4;
  if (ws.bx.size() < padded)
    ws.bx.resize(padded), ws.by.resize(padded), ws.bz.resize(padded), ws.bi.resize(padded);
  for (int k = 0; k < n; ++k)
    ws.bx[k] = pts[k].x, ws.by[k] = pts[k].y, ws.bz[k] = pts[k].z, ws.bi[k] = pts[k].idx;
  return BinSpan{ ws.bx.data(), ws.by.data(), ws.bz.data(), ws.bi.data(), n };
}

void segmentZonePca(const Cloud& cloud, const GroundConfig& cfg, GroundSegmenter::Workspace& ws,
                    std::vector<uint8_t>& is_ground)
{
  const std::size_t n = cloud.points.size();
  const std::size_t zones = cfg.zone_rings.size();
  if (!ws.layout.matches(cfg))
    ws.layout.build(cfg);
  const BinLayout& layout = ws.layout;
  // Bin layout: zone z, ring k, sector s -> offset[z] + k * sectors[z] + s.
  std::vector<int> offset(zones + 1, 0);
  for (std::size_t z = 0; z < zones; ++z)
    offset[z + 1] = offset[z] + cfg.zone_rings[z] * cfg.zone_sectors[z];

  // Counting sort of the points into bins: one pass for the bin index and the counts, one to
  // scatter (x, y, z, index) into the bins' contiguous ranges.
  std::vector<int>& count = ws.start;
  count.assign(layout.bins + 1, 0);
  ws.bin_of.resize(n);
  int* counts = count.data() + 1;  // counts[-1] collects the points outside the zones
  int* bin_of = ws.bin_of.data();
  for (std::size_t i = 0; i < n; ++i)
  {
    const auto& p = cloud.points[i];
    const int b = layout.binOf(p.x, p.y);
    ++counts[b];
    bin_of[i] = b;
  }
  count[0] = 0;
  std::partial_sum(count.begin(), count.end(), count.begin());
  ws.pts.resize(count.back());
  ws.fill.assign(count.begin(), count.end() - 1);
  int* fill = ws.fill.data();
  BinPoint* sorted = ws.pts.data();
  for (std::size_t i = 0; i < n; ++i)
  {
    const int b = bin_of[i];
    if (b >= 0)
    {
      const auto& p = cloud.points[i];
      sorted[fill[b]++] = BinPoint{ p.x, p.y, p.z, static_cast<int>(i) };
    }
  }

  GroundReference reference(cfg.sensor_height);
  std::vector<float>& zs = ws.zs;
  for (std::size_t z = 0; z < zones; ++z)
  {
    const float ring_w = (cfg.zone_edges[z + 1] - cfg.zone_edges[z]) / cfg.zone_rings[z];
    const float sector_w = kTwoPi / cfg.zone_sectors[z];
    for (int k = 0; k < cfg.zone_rings[z]; ++k)
    {
      const float r_mid = cfg.zone_edges[z] + (k + 0.5f) * ring_w;
      for (int s = 0; s < cfg.zone_sectors[z]; ++s)
      {
        const int b = offset[z] + k * cfg.zone_sectors[z] + s;
        const int bin_n = count[b + 1] - count[b];
        const BinSpan bin = unpack(ws.pts.data() + count[b], bin_n, ws);
        const float a0 = s * sector_w, a1 = (s + 1) * sector_w;
        float ref_h, ref_r;
        reference.lookup(a0, a1, ref_h, ref_r);
        const float allowance = cfg.max_step + cfg.max_slope * std::max(0.0f, r_mid - ref_r - ring_w);
        if (bin_n == 0)
          continue;
        if (bin_n < cfg.min_bin_points)
        {
          // Too few points for a plane: judge them by the ground nearby.
          for (int k = 0; k < bin_n; ++k)
            if (bin.z[k] < ref_h + cfg.plane_distance)
              is_ground[bin.idx[k]] = 1;
          continue;
        }
        // Seeds: the points near the mean of the lowest few.
        zs.assign(bin.z, bin.z + bin_n);
        const std::size_t nlow = std::min<std::size_t>(cfg.seed_points, zs.size());
        std::nth_element(zs.begin(), zs.begin() + (nlow - 1), zs.end());
        float low_mean = 0;
        for (std::size_t j = 0; j < nlow; ++j)
          low_mean += zs[j];
        low_mean /= static_cast<float>(nlow);
        const float seed_top = low_mean + cfg.seed_margin;
        PlaneFit fit;
        const Vec4 top = splat(seed_top);
        bool ok = fitPlane(bin, [top](Vec4, Vec4, Vec4 z) { return z < top; }, fit);
        for (int it = 1; ok && it < cfg.plane_iterations; ++it)
        {
          const PlaneFit prev = fit;
          const float d = -prev.normal.dot(prev.mean), nx = prev.normal.x(), ny = prev.normal.y(), nz = prev.normal.z();
          const Vec4 vx = splat(nx), vy = splat(ny), vz = splat(nz), vd = splat(d), band = splat(cfg.plane_distance);
          ok = fitPlane(bin, [=](Vec4 x, Vec4 y, Vec4 z) { return abs4(vx * x + vy * y + vz * z + vd) < band; }, fit);
          if (!ok)
            fit = prev, ok = true;
        }
        // Plane height at the bin centre along the bin's middle direction.
        const float am = 0.5f * (a0 + a1);
        const Eigen::Vector3f centre(r_mid * std::cos(am), r_mid * std::sin(am), 0.0f);
        const float h_centre =
            fit.mean.z() - (fit.normal.x() * (centre.x() - fit.mean.x()) + fit.normal.y() * (centre.y() - fit.mean.y())) /
                               std::max(fit.normal.z(), 1e-3f);
        const bool upright = fit.normal.z() >= cfg.min_normal_z;
        const bool continuous = std::fabs(fit.mean.z() - ref_h) <= allowance;
        const bool flat = fit.flatness <= cfg.max_flatness;
        if (ok && upright && continuous && flat)
        {
          const float d = -fit.normal.dot(fit.mean);
          const Vec4 vx = splat(fit.normal.x()), vy = splat(fit.normal.y()), vz = splat(fit.normal.z()), vd = splat(d),
                     top = splat(cfg.plane_distance);
          for (int k = 0; k < bin_n; k += 4)
          {
            const Vec4i below = vx * load4(bin.x + k) + vy * load4(bin.y + k) + vz * load4(bin.z + k) + vd < top;
            for (int j = 0; j < 4 && k + j < bin_n; ++j)
              if (below[j])
                is_ground[bin.idx[k + j]] = 1;
          }
          reference.store(a0, a1, h_centre, r_mid);
        }
        else if (r_mid - ref_r < 3.0f * ring_w + cfg.max_step / std::max(cfg.max_slope, 1e-3f))
        {
          // No ground plane here (a wall, a car filling the bin): the ground under it continues
          // the ground found just before, so only points at that height are ground.
          for (int k = 0; k < bin_n; ++k)
            if (bin.z[k] < ref_h + cfg.plane_distance)
              is_ground[bin.idx[k]] = 1;
        }
      }
    }
  }
}
}  // namespace
}  // namespace lidar_tracking

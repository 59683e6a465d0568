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
#include "lidar_tracking/core/vector_types.h"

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
  float grade[kAngularCells];  // the ground's rise per metre of range there (negative: falling away)

  explicit GroundReference(float sensor_height)
  {
    std::fill(height, height + kAngularCells, -sensor_height);
    std::fill(range, range + kAngularCells, 0.0f);
    std::fill(grade, grade + kAngularCells, 0.0f);
  }

  /// Mean height, range and grade over the cells in [a0, a1).
  void lookup(float a0, float a1, float& h, float& r, float& g) const
  {
    int c0 = static_cast<int>(a0 * kAngularCells / kTwoPi), c1 = static_cast<int>(std::ceil(a1 * kAngularCells / kTwoPi));
    c1 = std::max(c1, c0 + 1);
    float sh = 0, sr = 0, sg = 0;
    for (int c = c0; c < c1; ++c)
    {
      sh += height[c % kAngularCells];
      sr += range[c % kAngularCells];
      sg += grade[c % kAngularCells];
    }
    h = sh / static_cast<float>(c1 - c0);
    r = sr / static_cast<float>(c1 - c0);
    g = sg / static_cast<float>(c1 - c0);
  }

  void store(float a0, float a1, float h, float r, float g)
  {
    int c0 = static_cast<int>(a0 * kAngularCells / kTwoPi), c1 = static_cast<int>(std::ceil(a1 * kAngularCells / kTwoPi));
    c1 = std::max(c1, c0 + 1);
    for (int c = c0; c < c1; ++c)
    {
      height[c % kAngularCells] = h;
      range[c % kAngularCells] = r;
      grade[c % kAngularCells] = g;
    }
  }
};

struct PlaneFit
{
  Eigen::Vector3f normal{ 0, 0, 1 };
  Eigen::Vector3f mean{ 0, 0, 0 };
  float flatness = 0;  // smallest eigenvalue of the scatter (m^2)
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
using Vec4 = simd::Float4;
using Vec4i = simd::Int4;

inline Vec4 load4(const float* p) { return simd::load<Vec4>(p); }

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

inline Vec4 blend(Vec4i mask, Vec4 a, Vec4 b)  // a where mask, else b
{
  return reinterpret_cast<Vec4>((reinterpret_cast<Vec4i>(a) & mask) | (reinterpret_cast<Vec4i>(b) & ~mask));
}

/// fastAngle() of four points at once: the same operations in the same order, so the same
/// result bit for bit.
inline Vec4 fastAngle4(Vec4 y, Vec4 x)
{
  const Vec4 ax = abs4(x), ay = abs4(y);
  const Vec4i y_gt = ay > ax;
  const Vec4 mx = blend(y_gt, ay, ax), mn = blend(y_gt, ax, ay);
  const Vec4 a = mn / blend(mx > splat(1e-30f), mx, splat(1e-30f)), s = a * a;
  Vec4 r = ((splat(-0.0464964749f) * s + splat(0.15931422f)) * s - splat(0.327622764f)) * s * a + a;
  r = blend(y_gt, splat(1.57079637f) - r, r);
  r = blend(x < splat(0.0f), splat(3.14159274f) - r, r);
  r = blend(y < splat(0.0f), splat(kTwoPi) - r, r);
  return blend(r >= splat(kTwoPi), splat(0.0f), r);
}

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

  /// Bin of point (x, y), -1 outside the zones.
  int binOf(float x, float y) const
  {
    const float r2 = x * x + y * y;
    return r2 >= lo2 && r2 < hi2 ? exactBin(r2, x, y) : -1;
  }

  /**
   * binOf() of every point into @p bin_of, and the points per bin added to @p counts
   * (counts[-1] must be valid: it collects the points outside the zones). Four points at a time,
   * with the same operations as binOf(), so the same bins.
   */
  void binsOf(const Cloud& cloud, int* bin_of, int* counts, std::vector<int>& lane_counts) const
  {
    const std::size_t n = cloud.points.size();
    const auto* p = cloud.points.data();
    // One histogram per lane: consecutive points mostly fall in the same bin, and one shared
    // counter would make every increment wait for the previous one's store.
    const std::size_t stride = static_cast<std::size_t>(bins) + 1;
    lane_counts.assign(4 * stride, 0);
    int* lane[4] = { lane_counts.data() + 1, lane_counts.data() + 1 + stride, lane_counts.data() + 1 + 2 * stride,
                     lane_counts.data() + 1 + 3 * stride };
    const Vec4 vlo2 = splat(lo2), vhi2 = splat(hi2), vinv = splat(inv_step2);
    std::size_t i = 0;
    for (; i + 4 <= n; i += 4)
    {
      const Vec4 x = { p[i].x, p[i + 1].x, p[i + 2].x, p[i + 3].x };
      const Vec4 y = { p[i].y, p[i + 1].y, p[i + 2].y, p[i + 3].y };
      const Vec4 r2 = x * x + y * y;
      const Vec4i in = (r2 >= vlo2) & (r2 < vhi2);
      // Lanes outside the zones look up ring 0 (every table index stays valid); -1 at the end.
      const Vec4 r2_in = blend(in, r2, splat(0.0f));
      const Vec4i c = __builtin_convertvector(r2_in * vinv, Vec4i);
      const Vec4 angle = fastAngle4(y, x);
      Vec4i ring = { lut[c[0]], lut[c[1]], lut[c[2]], lut[c[3]] };
      const Vec4 next = { ring_lo2[ring[0] + 1], ring_lo2[ring[1] + 1], ring_lo2[ring[2] + 1], ring_lo2[ring[3] + 1] };
      ring -= (r2_in >= next);  // a true comparison is -1: one ring up, as in ringOf()
      const Vec4 scale = { ring_scale[ring[0]], ring_scale[ring[1]], ring_scale[ring[2]], ring_scale[ring[3]] };
      const Vec4i first = { ring_first_bin[ring[0]], ring_first_bin[ring[1]], ring_first_bin[ring[2]], ring_first_bin[ring[3]] };
      const Vec4i last = { ring_sectors[ring[0]] - 1, ring_sectors[ring[1]] - 1, ring_sectors[ring[2]] - 1, ring_sectors[ring[3]] - 1 };
      Vec4i sector = __builtin_convertvector(angle * scale, Vec4i);
      sector = sector < last ? sector : last;
      const Vec4i bv = (first + sector) | ~in;  // -1 outside
      for (int j = 0; j < 4; ++j)
      {
        ++lane[j][bv[j]];
        bin_of[i + j] = bv[j];
      }
    }
    for (int b = -1; b < bins; ++b)
      counts[b] += lane[0][b] + lane[1][b] + lane[2][b] + lane[3][b];
    for (; i < n; ++i)
    {
      const int b = binOf(p[i].x, p[i].y);
      ++counts[b];
      bin_of[i] = b;
    }
  }
};
}  // namespace

namespace detail
{
/**
 * Mean of the @p k lowest of @p z[0, n) (all of them when n <= k).
 * For a large bin a full selection is most of the bin's cost, so the candidates are narrowed
 * first: a strided sample of 64 gives a height below which about 4k points should lie, one
 * branch-free pass keeps the points at or below it, and the selection runs on those. When fewer
 * than k pass (a sample can mislead), the selection runs on all points. Exact either way.
 */
float meanOfLowest(const float* z, int n, int k, std::vector<float>& buf)
{
  k = std::max(1, std::min(k, n));
  if (buf.size() < static_cast<std::size_t>(n))
    buf.resize(n);
  float* b = buf.data();
  int c = n;
  constexpr int kSamples = 64;
  if (n > 8 * k && n > 4 * kSamples)
  {
    float sample[kSamples];
    const int stride = n / kSamples;
    for (int s = 0; s < kSamples; ++s)
      sample[s] = z[s * stride];
    const int m = std::min(kSamples - 1, (4 * k * kSamples + n - 1) / n);
    std::nth_element(sample, sample + m, sample + kSamples);
    const float t = sample[m];
    c = 0;
    for (int j = 0; j < n; ++j)
    {
      b[c] = z[j];
      c += z[j] <= t;
    }
    if (c < k)
      c = n;
  }
  if (c == n)
    std::copy(z, z + n, b);
  std::nth_element(b, b + (k - 1), b + c);
  float sum = 0;
  for (int j = 0; j < k; ++j)
    sum += b[j];
  return sum / static_cast<float>(k);
}
}  // namespace detail

struct GroundSegmenter::Workspace
{
  BinLayout layout;
  std::vector<int> bin_of;       // per point, -1 outside the zones
  std::vector<int> start;        // per bin: first entry in order (bins + 1 entries)
  std::vector<int> fill;
  std::vector<int> lane_counts;  // binsOf's four histograms
  std::vector<int> order;         // point indices sorted by bin
  std::vector<float> bx, by, bz;  // the points' coordinates in bin order, as order (padded by 4)
  std::vector<float> fx, fy, fz;  // the sample its planes are fitted to (max_fit_points)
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
/// Every stride-th point of @p bin, where stride = ceil(n / max_points) (the bin itself when it
/// has no more than @p max_points, or max_points is 0). The sample has no indices.
BinSpan fitSample(const BinSpan& bin, int max_points, GroundSegmenter::Workspace& ws)
{
  if (max_points <= 0 || bin.n <= max_points)
    return bin;
  const int stride = (bin.n + max_points - 1) / max_points;
  const std::size_t padded = static_cast<std::size_t>(bin.n / stride) + 5;
  if (ws.fx.size() < padded)
    ws.fx.resize(padded), ws.fy.resize(padded), ws.fz.resize(padded);
  int m = 0;
  for (int k = 0; k < bin.n; k += stride, ++m)
    ws.fx[m] = bin.x[k], ws.fy[m] = bin.y[k], ws.fz[m] = bin.z[k];
  return BinSpan{ ws.fx.data(), ws.fy.data(), ws.fz.data(), nullptr, m };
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
  // scatter the indices and coordinates into the bins' contiguous ranges, so a bin is then read
  // in sequence instead of gathered point by point from all over the cloud.
  std::vector<int>& count = ws.start;
  count.assign(layout.bins + 1, 0);
  ws.bin_of.resize(n);
  int* counts = count.data() + 1;  // counts[-1] collects the points outside the zones
  int* bin_of = ws.bin_of.data();
  layout.binsOf(cloud, bin_of, counts, ws.lane_counts);
  count[0] = 0;
  std::partial_sum(count.begin(), count.end(), count.begin());
  const std::size_t binned = static_cast<std::size_t>(count.back());
  ws.order.resize(binned);
  if (ws.bx.size() < binned + 4)
    ws.bx.resize(binned + 4), ws.by.resize(binned + 4), ws.bz.resize(binned + 4);
  ws.fill.assign(count.begin(), count.end() - 1);
  int* fill = ws.fill.data();
  int* order = ws.order.data();
  float *bx = ws.bx.data(), *by = ws.by.data(), *bz = ws.bz.data();
  const auto* points = cloud.points.data();
  // Consecutive points mostly fall in the same bin: its fill position is kept in a register for
  // the run, not loaded back from the store of the previous point.
  int run_bin = -1, k = 0;
  for (std::size_t i = 0; i < n; ++i)
  {
    const int b = bin_of[i];
    if (b < 0)
      continue;
    if (b != run_bin)
    {
      if (run_bin >= 0)
        fill[run_bin] = k;
      run_bin = b;
      k = fill[b];
    }
    order[k] = static_cast<int>(i);
    bx[k] = points[i].x, by[k] = points[i].y, bz[k] = points[i].z;
    ++k;
  }
  if (run_bin >= 0)
    fill[run_bin] = k;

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
        const BinSpan bin{ bx + count[b], by + count[b], bz + count[b], order + count[b], bin_n };
        const float a0 = s * sector_w, a1 = (s + 1) * sector_w;
        float ref_h, ref_r, ref_g;
        reference.lookup(a0, a1, ref_h, ref_r, ref_g);
        // Where no plane of this bin can be trusted, its ground continues the nearer ground: at
        // that ground's height, or (follow_descent) falling on at its grade, no steeper than
        // max_slope, where the road falls away (a parked car 34 m out on a 14 % descent stood
        // wholly below the height of the last ground found, 10 m nearer, and was all ground).
        const bool falling = ref_g <= -0.05f && ref_h < -cfg.sensor_height - cfg.descent_min_drop;
        const float descent = cfg.follow_descent && falling ? std::max(-cfg.max_slope, ref_g) : 0.0f;
        const auto nearGround = [&](int k) {
          float top = ref_h + cfg.plane_distance;
          if (descent < 0.0f)
            top += descent * std::max(0.0f, std::sqrt(bin.x[k] * bin.x[k] + bin.y[k] * bin.y[k]) - ref_r);
          return bin.z[k] < top;
        };
        const float allowance = cfg.max_step + cfg.max_slope * std::max(0.0f, r_mid - ref_r - ring_w);
        if (bin_n == 0)
          continue;
        if (bin_n < cfg.min_bin_points)
        {
          // Too few points for a plane: judge them by the ground nearby.
          for (int k = 0; k < bin_n; ++k)
            if (nearGround(k))
              is_ground[bin.idx[k]] = 1;
          continue;
        }
        // Seeds: the points near the mean of the lowest few.
        // Seeds and planes come from a sample of a dense bin: a plane through a few hundred
        // points is as good as one through thousands, at a fraction of the passes' cost.
        const BinSpan sample = fitSample(bin, cfg.max_fit_points, ws);
        const float seed_top = detail::meanOfLowest(sample.z, sample.n, cfg.seed_points, zs) + cfg.seed_margin;
        PlaneFit fit;
        const Vec4 top = splat(seed_top);
        bool ok = fitPlane(sample, [top](Vec4, Vec4, Vec4 z) { return z < top; }, fit);
        for (int it = 1; ok && it < cfg.plane_iterations; ++it)
        {
          const PlaneFit prev = fit;
          const float d = -prev.normal.dot(prev.mean), nx = prev.normal.x(), ny = prev.normal.y(), nz = prev.normal.z();
          const Vec4 vx = splat(nx), vy = splat(ny), vz = splat(nz), vd = splat(d), band = splat(cfg.plane_distance);
          ok = fitPlane(sample, [=](Vec4 x, Vec4 y, Vec4 z) { return abs4(vx * x + vy * y + vz * z + vd) < band; }, fit);
          if (!ok)
            fit = prev, ok = true;
        }
        // The plane's height at range r along the bin's middle direction.
        const float am = 0.5f * (a0 + a1), cos_am = std::cos(am), sin_am = std::sin(am);
        const auto planeHeightAt = [&](float r) {
          return fit.mean.z() - (fit.normal.x() * (r * cos_am - fit.mean.x()) + fit.normal.y() * (r * sin_am - fit.mean.y())) /
                                    std::max(fit.normal.z(), 1e-3f);
        };
        const float h_centre = planeHeightAt(r_mid);
        const bool upright = fit.normal.z() >= cfg.min_normal_z;
        // Continuous with the nearer ground: the bin's points lie at its height, or its plane,
        // no steeper than max_slope, extended back to where that ground was found meets it (on
        // a climb the heights of two bins' points differ by the grade times their distance:
        // 14 % over the 3.6 m across the 22 m zone edge is 0.5 m, more than max_step). A plane
        // through a car's roof and the ground beside it is steeper than that.
        const float slope2 = (fit.normal.x() * fit.normal.x() + fit.normal.y() * fit.normal.y()) /
                             std::max(fit.normal.z() * fit.normal.z(), 1e-6f);
        const bool continuous = std::fabs(fit.mean.z() - ref_h) <= allowance ||
                                (slope2 <= cfg.max_slope * cfg.max_slope && std::fabs(planeHeightAt(ref_r) - ref_h) <= allowance);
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
          // The plane's rise per metre along the bin's middle direction.
          const float grade = -(fit.normal.x() * cos_am + fit.normal.y() * sin_am) / std::max(fit.normal.z(), 1e-3f);
          reference.store(a0, a1, h_centre, r_mid, grade);
        }
        else if (r_mid - ref_r < 3.0f * ring_w + cfg.max_step / std::max(cfg.max_slope, 1e-3f))
        {
          // No ground plane here (a wall, a car filling the bin): the ground under it continues
          // the ground found just before, so only points at that height are ground.
          for (int k = 0; k < bin_n; ++k)
            if (nearGround(k))
              is_ground[bin.idx[k]] = 1;
        }
      }
    }
  }
}
}  // namespace
}  // namespace lidar_tracking

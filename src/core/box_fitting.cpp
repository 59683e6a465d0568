#include "lidar_tracking/core/box_fitting.h"
#include "lidar_tracking/core/vector_types.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

namespace lidar_tracking
{
namespace
{
using v8f = simd::Float8;
using v8i = simd::Int8;

using v16f = simd::Float16;

inline v8f load8(const float* p) { return simd::load<v8f>(p); }
inline v16f load16(const float* p) { return simd::load<v16f>(p); }

/// A broadcast (scalar-to-vector conversion); brace initialisation of eight copies compiles to
/// eight inserts.
inline v8f splat8(float v) { return v8f{} + v; }
inline v16f splat16(float v) { return v16f{} + v; }

/// Points by x, then y: the monotone chain's order (and quickFilter's end points).
inline bool lexLess(const Eigen::Vector2f& a, const Eigen::Vector2f& b)
{
  return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
}

/// How far inside a line of hull vertices (m) a point must lie to be dropped by the filters:
/// far above the double rounding of the tests, so a possible vertex is always kept.
constexpr double kHullMargin = 1e-3;
}  // namespace

namespace detail
{
/**
 * Per point of x, y [0, n): -1 when it is not inside every edge of the polygon (normals nx, ny
 * pointing inwards, offsets off, m edges) by the margin built into off, else 0. Coordinates are
 * taken relative to (ox, oy). Eight points at a time; AVX where the CPU has it.
 */
__attribute__((target_clones("avx2", "default")))
void outsidePolygon(const float* x, const float* y, std::size_t n, float ox, float oy, const float* nx, const float* ny,
                    const float* off, int m, int32_t* outside)
{
  const v8f vox = splat8(ox), voy = splat8(oy);
  v8f vnx[8], vny[8], voff[8];
  for (int k = 0; k < m; ++k)
    vnx[k] = splat8(nx[k]), vny[k] = splat8(ny[k]), voff[k] = splat8(off[k]);
  for (std::size_t i = 0; i < n; i += 8)  // x, y are padded: the last load stays inside them
  {
    const v8f qx = load8(x + i) - vox, qy = load8(y + i) - voy;
    v8i out = {};
    for (int k = 0; k < m; ++k)
      out |= (vnx[k] * qx + vny[k] * qy) <= voff[k];
    std::memcpy(outside + i, &out, sizeof out);
  }
}


/// Maxima over the points x, y [0, n) (padded to a multiple of 8) of the scores x, x + y, y,
/// y - x and their negatives, into best[8], and the first point reaching each, into first[8]:
/// every lane keeps its first strict improvement, and of the lanes reaching the maximum the
/// lowest index wins.
__attribute__((target_clones("avx2", "default")))
void extremeScores(const float* x, const float* y, std::size_t n, float* best, int32_t* first)
{
  const v8f lowest = splat8(-std::numeric_limits<float>::infinity());
  v8f hi[4] = { lowest, lowest, lowest, lowest }, lo[4] = { -lowest, -lowest, -lowest, -lowest };
  v8i hi_at[4] = {}, lo_at[4] = {};
  v8i at = { 0, 1, 2, 3, 4, 5, 6, 7 };
  const std::size_t full = n / 8 * 8;
  for (std::size_t i = 0; i < full; i += 8, at += 8)
  {
    const v8f px = load8(x + i), py = load8(y + i);
    const v8f sc[4] = { px, px + py, py, py - px };
    for (int d = 0; d < 4; ++d)
    {
      const v8i up = sc[d] > hi[d], down = sc[d] < lo[d];
      hi[d] = up ? sc[d] : hi[d], hi_at[d] = up ? at : hi_at[d];
      lo[d] = down ? sc[d] : lo[d], lo_at[d] = down ? at : lo_at[d];
    }
  }
  float h[4], l[4];
  int32_t hk[4], lk[4];
  for (int d = 0; d < 4; ++d)
  {
    h[d] = hi[d][0], l[d] = lo[d][0], hk[d] = hi_at[d][0], lk[d] = lo_at[d][0];
    for (int k = 1; k < 8; ++k)
    {
      if (hi[d][k] > h[d] || (hi[d][k] == h[d] && hi_at[d][k] < hk[d]))
        h[d] = hi[d][k], hk[d] = hi_at[d][k];
      if (lo[d][k] < l[d] || (lo[d][k] == l[d] && lo_at[d][k] < lk[d]))
        l[d] = lo[d][k], lk[d] = lo_at[d][k];
    }
  }
  for (std::size_t i = full; i < n; ++i)  // later than every vectorised point: strict only
  {
    const float sc[4] = { x[i], x[i] + y[i], y[i], y[i] - x[i] };
    for (int d = 0; d < 4; ++d)
    {
      if (sc[d] > h[d])
        h[d] = sc[d], hk[d] = static_cast<int32_t>(i);
      if (sc[d] < l[d])
        l[d] = sc[d], lk[d] = static_cast<int32_t>(i);
    }
  }
  for (int d = 0; d < 4; ++d)
    best[d] = h[d], best[d + 4] = -l[d], first[d] = hk[d], first[d + 4] = lk[d];
}
}  // namespace detail

namespace
{

/// Working memory of the fits of one thread, reused from box to box: a sweep fits hundreds of
/// boxes, and fresh vectors for each cost more than the small ones' fits.
struct Scratch
{
  std::vector<float> x, y, z;        // the cluster's points, structure of arrays (padded by 8)
  std::vector<float> ex, ey;         // extent points: the hull (padded by 8)
  std::vector<float> sx, sy;         // closeness sample (padded by 8)
  std::vector<int32_t> outside;      // interior filter's verdict per point
  std::vector<Eigen::Vector2f> pts;  // hull candidates
  std::vector<float> score;          // one per heading
};

Scratch& scratch()
{
  thread_local Scratch s;
  return s;
}

template <class V>
void reserveFor(V& v, std::size_t n)
{
  if (v.size() < n + 8)
    v.resize(n + 8);
}

/**
 * Akl-Toussaint: the points of x, y [0, n) that are not well inside the polygon of the extreme
 * points in eight directions (points inside cannot be hull vertices), appended to @p pts.
 * The polygon's edges are computed in double from the exact input floats; the point test runs
 * in float with a margin of 1 mm, far above its rounding (1e-4 m at 500 m from the first
 * extreme point), so a point that might be a vertex is always kept. Clouds more than 500 m
 * across keep every point.
 */
void hullCandidates(const float* x, const float* y, std::size_t n, Scratch& s, std::vector<Eigen::Vector2f>& pts)
{
  const auto keepAll = [&] {
    for (std::size_t i = 0; i < n; ++i)
      pts.emplace_back(x[i], y[i]);
  };
  if (n < 32)
    return keepAll();
  // Extremes in the directions 0, 45, ..., 315 degrees, counter-clockwise around the hull, and
  // the first point reaching each.
  float best[8];
  int32_t ext[8];
  detail::extremeScores(x, y, n, best, ext);
  if (best[0] + best[4] > 500.0f || best[2] + best[6] > 500.0f)
    return keepAll();
  // The polygon, relative to its first vertex; edges of zero length skipped.
  const double ox = x[ext[0]], oy = y[ext[0]];
  Eigen::Vector2d v[8];
  int m = 0;
  for (int d = 0; d < 8; ++d)
  {
    const Eigen::Vector2d q(x[ext[d]] - ox, y[ext[d]] - oy);
    if (m == 0 || (q - v[m - 1]).norm() > 1e-6)
      v[m++] = q;
  }
  while (m > 1 && (v[m - 1] - v[0]).norm() <= 1e-6)
    --m;
  if (m < 3)
    return keepAll();
  float nx[8], ny[8], off[8];
  for (int k = 0; k < m; ++k)
  {
    const Eigen::Vector2d edge = v[(k + 1) % m] - v[k];
    const Eigen::Vector2d normal = Eigen::Vector2d(-edge.y(), edge.x()) / edge.norm();  // points inwards
    nx[k] = static_cast<float>(normal.x()), ny[k] = static_cast<float>(normal.y());
    off[k] = static_cast<float>(normal.dot(v[k]) + kHullMargin);
  }
  reserveFor(s.outside, n);
  detail::outsidePolygon(x, y, n, static_cast<float>(ox), static_cast<float>(oy), nx, ny, off, m, s.outside.data());
  // Branch-free compaction: every point is written, the kept ones advance.
  const std::size_t first = pts.size();
  pts.resize(first + n);
  Eigen::Vector2f* out = pts.data() + first;
  std::size_t kept = 0;
  for (std::size_t i = 0; i < n; ++i)
  {
    out[kept] = Eigen::Vector2f(x[i], y[i]);
    kept += static_cast<std::size_t>(s.outside[i] & 1);
  }
  pts.resize(first + kept);
}

/// quickFilterStep()'s recursion depth, beyond which a set is kept whole.
constexpr int kMaxDepth = 48;

/// Signed distance of @p q to the directed line a -> b (positive on the left), in double.
inline double leftOf(const Eigen::Vector2d& a, const Eigen::Vector2d& u, const Eigen::Vector2f& q)
{
  return u.x() * (q.y() - a.y()) - u.y() * (q.x() - a.x());
}

/**
 * One quickhull step as a filter: of @p set (points left of a -> b by more than -margin), the
 * farthest point p from the line is a hull vertex, and the points inside the triangle a, p, b by
 * more than the margin are not; the rest go on to the edges a -> p and p -> b. Small or flat
 * sets are kept whole.
 */
void quickFilterStep(std::vector<Eigen::Vector2f>& set, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                     std::vector<Eigen::Vector2f>& out, std::vector<std::vector<Eigen::Vector2f>>& levels, int depth)
{
  const double len = (b - a).norm();
  if (set.size() <= 16 || depth > kMaxDepth || len < 1e-6)
  {
    out.insert(out.end(), set.begin(), set.end());
    return;
  }
  const Eigen::Vector2d u = (b - a) / len;
  double far = -1.0;
  std::size_t ip = 0;
  for (std::size_t i = 0; i < set.size(); ++i)
  {
    const double d = leftOf(a, u, set[i]);
    if (d > far)
      far = d, ip = i;
  }
  if (far <= 2 * kHullMargin)
  {
    out.insert(out.end(), set.begin(), set.end());
    return;
  }
  const Eigen::Vector2d p = set[ip].cast<double>();
  const double l1 = (p - a).norm(), l2 = (b - p).norm();
  const Eigen::Vector2d u1 = (p - a) / l1, u2 = (b - p) / l2;
  // The two sub-sets in this depth's buffers (sized by quickFilter for every depth, so that
  // @p set, a buffer of the depth above, never moves); the recursion into the first uses deeper
  // levels only, so the second stays intact.
  std::vector<Eigen::Vector2f>& s1 = levels[2 * depth];
  std::vector<Eigen::Vector2f>& s2 = levels[2 * depth + 1];
  s1.clear(), s2.clear();
  for (const auto& q : set)
  {
    if (leftOf(a, u1, q) > -kHullMargin)
      s1.push_back(q);
    if (leftOf(p, u2, q) > -kHullMargin)
      s2.push_back(q);
  }
  out.push_back(set[ip]);
  quickFilterStep(s1, a, p, out, levels, depth + 1);
  quickFilterStep(s2, p, b, out, levels, depth + 1);
}

/**
 * Drops points of @p pts that cannot be hull vertices, quickhull-style (each step drops the
 * points inside a triangle of input points by more than 1 mm). Cheaper than the sort it saves
 * for the many points of a wall or a near car side, which lie close to the hull's edges where
 * the eight-direction polygon keeps them all. The hull of what is left is the same.
 */
void quickFilter(std::vector<Eigen::Vector2f>& pts)
{
  if (pts.size() <= 64)
    return;
  std::size_t il = 0, ir = 0;
  for (std::size_t i = 1; i < pts.size(); ++i)
  {
    if (lexLess(pts[i], pts[il]))
      il = i;
    if (lexLess(pts[ir], pts[i]))
      ir = i;
  }
  const Eigen::Vector2d l = pts[il].cast<double>(), r = pts[ir].cast<double>();
  const double len = (r - l).norm();
  if (len < 1e-6)
    return;
  const Eigen::Vector2d u = (r - l) / len;
  // Working memory kept from fit to fit: the two halves, the result, and two sub-sets per depth
  // (quickFilterStep goes no deeper than kMaxDepth).
  thread_local std::vector<Eigen::Vector2f> upper, lower, out;
  thread_local std::vector<std::vector<Eigen::Vector2f>> levels(2 * kMaxDepth + 2);
  upper.clear(), lower.clear(), out.clear();
  out.push_back(pts[il]), out.push_back(pts[ir]);
  for (const auto& q : pts)
  {
    const double d = leftOf(l, u, q);
    if (d > -kHullMargin)
      upper.push_back(q);
    if (d < kHullMargin)
      lower.push_back(q);
  }
  quickFilterStep(upper, l, r, out, levels, 0);
  quickFilterStep(lower, r, l, out, levels, 0);
  pts.swap(out);  // out keeps the old storage for the next fit
}

/// A float's bits as an unsigned key in the float's order (-0 taken as +0).
inline uint32_t orderedKey(float v)
{
  v += 0.0f;
  uint32_t u;
  std::memcpy(&u, &v, sizeof u);
  return (u & 0x80000000u) ? ~u : (u | 0x80000000u);
}

inline float fromOrderedKey(uint32_t k)
{
  const uint32_t u = (k & 0x80000000u) ? (k & 0x7fffffffu) : ~k;
  float v;
  std::memcpy(&v, &u, sizeof v);
  return v;
}

/// @p pts sorted by x, then y (lexLess), duplicates dropped: as 64-bit keys, whose comparisons
/// cost far less than the points' two-step ones.
void sortUnique(std::vector<Eigen::Vector2f>& pts)
{
  thread_local std::vector<uint64_t> keys;
  keys.resize(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i)
    keys[i] = (static_cast<uint64_t>(orderedKey(pts[i].x())) << 32) | orderedKey(pts[i].y());
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  pts.resize(keys.size());
  for (std::size_t i = 0; i < keys.size(); ++i)
    pts[i] = Eigen::Vector2f(fromOrderedKey(static_cast<uint32_t>(keys[i] >> 32)),
                             fromOrderedKey(static_cast<uint32_t>(keys[i])));
}

/// Andrew's monotone chain over @p pts (reordered), counter-clockwise from the lowest-x point,
/// strict vertices only; with @p filter, quickFilter() first.
std::vector<Eigen::Vector2f> monotoneChain(std::vector<Eigen::Vector2f>& pts, bool filter = true)
{
  if (filter)
    quickFilter(pts);
  sortUnique(pts);
  if (pts.size() < 3)
    return pts;
  auto cross = [](const Eigen::Vector2f& o, const Eigen::Vector2f& a, const Eigen::Vector2f& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  std::vector<Eigen::Vector2f> hull(2 * pts.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < pts.size(); ++i)
  {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0)
      --k;
    hull[k++] = pts[i];
  }
  for (std::size_t i = pts.size() - 1, t = k + 1; i > 0; --i)
  {
    while (k >= t && cross(hull[k - 2], hull[k - 1], pts[i - 1]) <= 0)
      --k;
    hull[k++] = pts[i - 1];
  }
  hull.resize(k - 1);
  return hull;
}
}  // namespace

namespace detail
{
std::vector<Eigen::Vector2f> convexHull(std::vector<Eigen::Vector2f> pts, bool drop_interior)
{
  if (drop_interior)
  {
    std::vector<float> x(pts.size() + 8, 0.0f), y(pts.size() + 8, 0.0f);
    for (std::size_t i = 0; i < pts.size(); ++i)
      x[i] = pts[i].x(), y[i] = pts[i].y();
    std::vector<Eigen::Vector2f> candidates;
    hullCandidates(x.data(), y.data(), pts.size(), scratch(), candidates);
    return monotoneChain(candidates);
  }
  return monotoneChain(pts, false);
}
}  // namespace detail

namespace
{
/// The headings of the search and their sines and cosines, for one step (computed once per step:
/// the search is the same for every box of a sweep). cos / sin are padded to a multiple of 16
/// with copies of the first heading.
struct HeadingTable
{
  float step = -1.0f;
  std::vector<float> theta, cos, sin;
};

const HeadingTable& headingTable(float step)
{
  thread_local HeadingTable table;
  if (table.step != step)
  {
    table.step = step;
    table.theta.clear(), table.cos.clear(), table.sin.clear();
    for (float theta = 0.0f; theta < static_cast<float>(M_PI_2) - 1e-6f; theta += step)
    {
      table.theta.push_back(theta);
      table.cos.push_back(std::cos(theta));
      table.sin.push_back(std::sin(theta));
    }
    while (table.cos.size() % 16)
      table.cos.push_back(table.cos[0]), table.sin.push_back(table.sin[0]);
  }
  return table;
}
}  // namespace

namespace detail
{
// Sixteen headings at a time with GCC vector types: AVX-512 where the CPU has it, two AVX or four
// SSE quarters otherwise (clones chosen at load time). Contraction into fused multiply-adds is
// off (AVX-512 brings FMA, AVX2 and SSE do not), so the lanes, and the scores, are the same
// in every clone.
__attribute__((target_clones("avx512f", "avx2", "default"), optimize("fp-contract=off")))
void closenessScores(const float* ex, const float* ey, std::size_t n_extent, const float* x, const float* y,
                     std::size_t n, const float* cos, const float* sin, std::size_t headings, float* score)
{
  for (std::size_t h = 0; h < headings; h += 16)
  {
    const v16f c = load16(cos + h), s = load16(sin + h);
    // The rectangle at each heading: the extent of the hull along its two axes.
    v16f min1 = splat16(std::numeric_limits<float>::max()), max1 = -min1, min2 = min1, max2 = -min1;
    for (std::size_t k = 0; k < n_extent; ++k)
    {
      const v16f px = splat16(ex[k]), py = splat16(ey[k]);
      const v16f a = c * px + s * py, b = c * py - s * px;
      min1 = a < min1 ? a : min1, max1 = a > max1 ? a : max1;
      min2 = b < min2 ? b : min2, max2 = b > max2 ? b : max2;
    }
    // Closeness: every sample point scores 1 / its distance to the nearest edge (at least 5 cm).
    v16f acc = {};
    for (std::size_t i = 0; i < n; ++i)
    {
      const v16f px = splat16(x[i]), py = splat16(y[i]);
      const v16f a = c * px + s * py, b = c * py - s * px;
      const v16f d1 = max1 - a, d2 = a - min1, d3 = max2 - b, d4 = b - min2;
      const v16f m12 = d1 < d2 ? d1 : d2, m34 = d3 < d4 ? d3 : d4;
      v16f d = m12 < m34 ? m12 : m34;
      d = d > 0.05f ? d : 0.05f;
      acc += 1.0f / d;
    }
    std::memcpy(score + h, &acc, sizeof acc);
  }
}

// Sixteen points at a time (AVX-512, AVX2 or SSE clones, contraction off as above): every
// clone, and the plain loop over the tail, computes each point's coordinates with the same
// roundings, and minima, maxima and counts do not depend on the order.
__attribute__((target_clones("avx512f", "avx2", "default"), optimize("fp-contract=off")))
AxisExtents axisExtents(const float* x, const float* y, const float* z, std::size_t n, float c, float s,
                        float base_top, float high)
{
  typedef int32_t v16i __attribute__((vector_size(64)));
  const float big = std::numeric_limits<float>::max();
  v16f lo1 = splat16(big), hi1 = -lo1, lo2 = lo1, hi2 = -lo1, blo1 = lo1, bhi1 = -lo1, blo2 = lo1, bhi2 = -lo1;
  v16i n_high = {};
  const v16f vc = splat16(c), vs = splat16(s), vtop = splat16(base_top), vhigh = splat16(high);
  const v16f vbig = splat16(big);
  std::size_t k = 0;
  for (; k + 16 <= n; k += 16)
  {
    const v16f px = load16(x + k), py = load16(y + k), pz = load16(z + k);
    n_high -= pz > vhigh;  // a true comparison is -1
    const v16f a = vc * px + vs * py, b = -vs * px + vc * py;
    lo1 = a < lo1 ? a : lo1, hi1 = a > hi1 ? a : hi1;
    lo2 = b < lo2 ? b : lo2, hi2 = b > hi2 ? b : hi2;
    const v16i base = pz < vtop;
    const v16f a_lo = base ? a : vbig, a_hi = base ? a : -vbig, b_lo = base ? b : vbig, b_hi = base ? b : -vbig;
    blo1 = a_lo < blo1 ? a_lo : blo1, bhi1 = a_hi > bhi1 ? a_hi : bhi1;
    blo2 = b_lo < blo2 ? b_lo : blo2, bhi2 = b_hi > bhi2 ? b_hi : bhi2;
  }
  AxisExtents e;
  e.lo[0] = e.lo[1] = e.base_lo[0] = e.base_lo[1] = big;
  e.hi[0] = e.hi[1] = e.base_hi[0] = e.base_hi[1] = -big;
  e.high = 0;
  for (int j = 0; j < 16; ++j)
  {
    e.lo[0] = std::min(e.lo[0], lo1[j]), e.hi[0] = std::max(e.hi[0], hi1[j]);
    e.lo[1] = std::min(e.lo[1], lo2[j]), e.hi[1] = std::max(e.hi[1], hi2[j]);
    e.base_lo[0] = std::min(e.base_lo[0], blo1[j]), e.base_hi[0] = std::max(e.base_hi[0], bhi1[j]);
    e.base_lo[1] = std::min(e.base_lo[1], blo2[j]), e.base_hi[1] = std::max(e.base_hi[1], bhi2[j]);
    e.high += static_cast<std::size_t>(n_high[j]);
  }
  for (; k < n; ++k)
  {
    e.high += z[k] > high;
    const float a = c * x[k] + s * y[k], b = -s * x[k] + c * y[k];
    e.lo[0] = std::min(e.lo[0], a), e.hi[0] = std::max(e.hi[0], a);
    e.lo[1] = std::min(e.lo[1], b), e.hi[1] = std::max(e.hi[1], b);
    if (z[k] < base_top)
    {
      e.base_lo[0] = std::min(e.base_lo[0], a), e.base_hi[0] = std::max(e.base_hi[0], a);
      e.base_lo[1] = std::min(e.base_lo[1], b), e.base_hi[1] = std::max(e.base_hi[1], b);
    }
  }
  return e;
}
}  // namespace detail

namespace
{
/**
 * fitBox() given the cluster's points in the scratch buffers (s.x, s.y, s.z [0, n)) and its hull
 * candidates in s.pts (every point, the interior-filtered points, or the vertices of hulls whose
 * union holds the cluster).
 */
FittedBox fitGathered(std::size_t n, float min_z, float max_z, const Eigen::Vector3f& sum, float angle_step_deg,
                      Scratch& s)
{
  FittedBox box;
  box.num_points = static_cast<uint32_t>(n);
  box.centroid = sum / static_cast<float>(n);
  box.min_z = box.lowest_z = min_z;
  box.footprint = monotoneChain(s.pts);
  // The extreme points of the hull carry the rectangle's extent, so the extent at each heading
  // is taken over the hull only. The closeness score needs the points themselves, but a strided
  // subsample of a few hundred judges a wall of thousands just as well (KITTI eval unchanged).
  constexpr std::size_t kMaxScorePoints = 256;
  const std::size_t stride = std::max<std::size_t>(1, n / kMaxScorePoints);
  std::size_t n_extent;
  if (box.footprint.size() >= 3)
  {
    n_extent = box.footprint.size();
    reserveFor(s.ex, n_extent), reserveFor(s.ey, n_extent);
    for (std::size_t k = 0; k < n_extent; ++k)
      s.ex[k] = box.footprint[k].x(), s.ey[k] = box.footprint[k].y();
  }
  else
  {
    n_extent = n;
    reserveFor(s.ex, n), reserveFor(s.ey, n);
    std::copy(s.x.begin(), s.x.begin() + n, s.ex.begin());
    std::copy(s.y.begin(), s.y.begin() + n, s.ey.begin());
  }
  const std::size_t samples = (n + stride - 1) / stride;
  reserveFor(s.sx, samples), reserveFor(s.sy, samples);
  for (std::size_t k = 0; k < samples; ++k)
    s.sx[k] = s.x[k * stride], s.sy[k] = s.y[k * stride];
  // An exhaustive search at angle_step_deg: a coarse-to-fine search was measured to pick worse
  // headings on KITTI (speed RMSE 0.41 -> 0.58 m/s through the tracker).
  const float step = std::max(0.1f, angle_step_deg) * static_cast<float>(M_PI) / 180.0f;
  const HeadingTable& headings = headingTable(step);
  s.score.resize(headings.cos.size());
  detail::closenessScores(s.ex.data(), s.ey.data(), n_extent, s.sx.data(), s.sy.data(), samples, headings.cos.data(),
                          headings.sin.data(), headings.cos.size(), s.score.data());
  float best_score = -1.0f, best_theta = 0.0f;
  for (std::size_t h = 0; h < headings.theta.size(); ++h)
    if (s.score[h] > best_score)
      best_score = s.score[h], best_theta = headings.theta[h];
  const float c = std::cos(best_theta), sn = std::sin(best_theta);
  // Extent of all points and of the base (points in the lowest kBaseBand) along each axis of
  // the box, and the points above kHighBand.
  const detail::AxisExtents e =
      detail::axisExtents(s.x.data(), s.y.data(), s.z.data(), n, c, sn, min_z + kBaseBand, min_z + kHighBand);
  const float min1 = e.lo[0], max1 = e.hi[0], min2 = e.lo[1], max2 = e.hi[1];
  const float base_lo1 = e.base_lo[0], base_hi1 = e.base_hi[0], base_lo2 = e.base_lo[1], base_hi2 = e.base_hi[1];
  const std::size_t n_high = e.high;
  const float mid1 = 0.5f * (min1 + max1), mid2 = 0.5f * (min2 + max2);
  float length = max1 - min1, width = max2 - min2, yaw = best_theta;
  float base_length = base_hi1 - base_lo1;
  if (width > length)
  {
    std::swap(length, width);
    yaw += static_cast<float>(M_PI_2);
    base_length = base_hi2 - base_lo2;
  }
  box.base_fraction = length > 1e-3f ? std::max(0.0f, base_length) / length : 1.0f;
  box.high_fraction = static_cast<float>(n_high) / static_cast<float>(n);
  if (yaw > static_cast<float>(M_PI_2))
    yaw -= static_cast<float>(M_PI);
  box.yaw = yaw;
  box.dimensions = Eigen::Vector3f(length, width, max_z - min_z);
  box.center = Eigen::Vector3f(c * mid1 - sn * mid2, sn * mid1 + c * mid2, 0.5f * (min_z + max_z));
  return box;
}

/// The cluster's points into the scratch buffers; z range and sum.
void gather(const Cloud& cloud, const std::vector<int>& indices, Scratch& s, float& min_z, float& max_z,
            Eigen::Vector3f& sum)
{
  const std::size_t n = indices.size();
  reserveFor(s.x, n), reserveFor(s.y, n), reserveFor(s.z, n);
  min_z = std::numeric_limits<float>::max(), max_z = -min_z;
  sum = Eigen::Vector3f::Zero();
  for (std::size_t k = 0; k < n; ++k)
  {
    const auto& p = cloud.points[indices[k]];
    s.x[k] = p.x, s.y[k] = p.y, s.z[k] = p.z;
    min_z = std::min(min_z, p.z);
    max_z = std::max(max_z, p.z);
    sum += p.getVector3fMap();
  }
  std::fill(s.x.begin() + n, s.x.begin() + n + 8, 0.0f);  // the filter's padded loads
  std::fill(s.y.begin() + n, s.y.begin() + n + 8, 0.0f);
}

/// The fit of a cluster whose hull candidates @p candidates(scratch) appends to scratch.pts.
template <class Candidates>
FittedBox fitWith(const Cloud& cloud, const std::vector<int>& indices, float angle_step_deg, Candidates candidates)
{
  if (indices.empty())
    return FittedBox();
  Scratch& s = scratch();
  float min_z, max_z;
  Eigen::Vector3f sum;
  gather(cloud, indices, s, min_z, max_z, sum);
  s.pts.clear();
  candidates(s);
  return fitGathered(indices.size(), min_z, max_z, sum, angle_step_deg, s);
}
}  // namespace

FittedBox fitBox(const Cloud& cloud, const std::vector<int>& indices, float angle_step_deg)
{
  return fitWith(cloud, indices, angle_step_deg,
                 [&](Scratch& s) { hullCandidates(s.x.data(), s.y.data(), indices.size(), s, s.pts); });
}

namespace detail
{
FittedBox fitBoxWithHulls(const Cloud& cloud, const std::vector<int>& indices, const std::vector<Eigen::Vector2f>& hull_a,
                          const std::vector<Eigen::Vector2f>& hull_b, float angle_step_deg)
{
  return fitWith(cloud, indices, angle_step_deg, [&](Scratch& s) {
    s.pts.insert(s.pts.end(), hull_a.begin(), hull_a.end());
    s.pts.insert(s.pts.end(), hull_b.begin(), hull_b.end());
  });
}
}  // namespace detail

bool standOnGround(FittedBox& box, const GroundHeightGrid& ground, float radius, float fallback_radius)
{
  if (box.footprint.empty())
    return false;
  Eigen::Vector2f lo = box.footprint.front(), hi = lo;
  for (const auto& v : box.footprint)
    lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  float g = ground.heightNear(lo, hi, radius);
  const bool far = std::isnan(g) && fallback_radius > radius;
  if (far)
    g = ground.heightNear(lo, hi, fallback_radius);
  if (!(g < box.min_z))  // NaN (no ground near) or ground above the lowest point
    return false;
  box.ground_far = far;
  const float top = box.top();
  box.min_z = g;
  box.dimensions.z() = top - g;
  box.center.z() = 0.5f * (top + g);
  return true;
}

uint8_t classify(const FittedBox& box, const ClassifierConfig& cfg, float& confidence)
{
  confidence = 0.5f;
  const bool person_height = box.pointsHeight() >= cfg.person_min_points_height;
  if (person_height && cfg.pedestrian.fits(box.dimensions))
    return kClassPedestrian;
  if (person_height && cfg.cyclist.fits(box.dimensions))
    return kClassCyclist;
  const bool base = box.base_fraction >= cfg.vehicle_min_base_fraction ||
                    (cfg.vehicle_base_max_length > 0.0f && box.dimensions.x() >= cfg.vehicle_base_max_length);
  if (base && box.pointsHeight() >= cfg.vehicle_min_points_height && box.high_fraction >= cfg.vehicle_min_high_fraction)
  {
    if (cfg.car.fits(box.dimensions))
      return kClassCar;
    if (cfg.truck.fits(box.dimensions))
      return kClassTruck;
    if (cfg.bus.fits(box.dimensions))
      return kClassBus;
  }
  confidence = 0.0f;
  return kClassUnknown;
}
}  // namespace lidar_tracking

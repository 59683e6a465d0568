#include "lidar_tracking/sim/shapes.h"

#include <algorithm>
#include <cmath>

namespace lidar_tracking
{
namespace sim
{
void Shape::finalize()
{
  cos_yaw = std::cos(yaw);
  sin_yaw = std::sin(yaw);
  switch (kind)
  {
    case ShapeKind::Box:
      radius = std::hypot(ex, ey);
      break;
    case ShapeKind::Cylinder:
      radius = ex;
      break;
    case ShapeKind::Ellipsoid:
      radius = std::max(ex, ey);
      z0 = cz - ez;
      z1 = cz + ez;
      break;
  }
}

Shape Shape::placed(double x, double y, double z, double heading) const
{
  Shape out = *this;
  const double c = std::cos(heading), s = std::sin(heading);
  out.cx = x + c * cx - s * cy;
  out.cy = y + s * cx + c * cy;
  out.cz = z + cz;
  out.z0 = z + z0;
  out.z1 = z + z1;
  out.yaw = yaw + heading;
  out.finalize();
  return out;
}

Shape makeBox(double cx, double cy, double yaw, double length, double width, double z0, double z1,
              uint32_t surface)
{
  Shape s;
  s.kind = ShapeKind::Box;
  s.cx = cx;
  s.cy = cy;
  s.yaw = yaw;
  s.ex = 0.5 * length;
  s.ey = 0.5 * width;
  s.z0 = z0;
  s.z1 = z1;
  s.surface = surface;
  s.finalize();
  return s;
}

Shape makeCylinder(double cx, double cy, double radius, double z0, double z1, uint32_t surface)
{
  Shape s;
  s.kind = ShapeKind::Cylinder;
  s.cx = cx;
  s.cy = cy;
  s.ex = s.ey = radius;
  s.z0 = z0;
  s.z1 = z1;
  s.surface = surface;
  s.finalize();
  return s;
}

Shape makeEllipsoid(double cx, double cy, double cz, double a, double b, double c, double yaw,
                    uint32_t surface)
{
  Shape s;
  s.kind = ShapeKind::Ellipsoid;
  s.cx = cx;
  s.cy = cy;
  s.cz = cz;
  s.ex = a;
  s.ey = b;
  s.ez = c;
  s.yaw = yaw;
  s.surface = surface;
  s.finalize();
  return s;
}

bool columnSpan(const Shape& sh, double ox, double oy, double dx, double dy, Span* span)
{
  // Work in the shape's frame: p' = R^T (o - c), d' = R^T d.
  const double rx = ox - sh.cx, ry = oy - sh.cy;
  const double lx = sh.cos_yaw * rx + sh.sin_yaw * ry;
  const double ly = -sh.sin_yaw * rx + sh.cos_yaw * ry;
  const double ldx = sh.cos_yaw * dx + sh.sin_yaw * dy;
  const double ldy = -sh.sin_yaw * dx + sh.cos_yaw * dy;
  span->shape = &sh;
  span->ox = ox;
  span->oy = oy;
  span->dx = dx;
  span->dy = dy;
  switch (sh.kind)
  {
    case ShapeKind::Box:
    {
      // Slab method; the entry normal is the axis whose slab is entered last.
      double t_in = -std::numeric_limits<double>::infinity();
      double t_out = std::numeric_limits<double>::infinity();
      double nlx = 0, nly = 0;
      const double o[2] = { lx, ly }, d[2] = { ldx, ldy }, e[2] = { sh.ex, sh.ey };
      for (int k = 0; k < 2; ++k)
      {
        if (std::abs(d[k]) < 1e-12)
        {
          if (std::abs(o[k]) > e[k])
            return false;
          continue;
        }
        double t1 = (-e[k] - o[k]) / d[k], t2 = (e[k] - o[k]) / d[k];
        if (t1 > t2)
          std::swap(t1, t2);
        if (t1 > t_in)
        {
          t_in = t1;
          nlx = (k == 0) ? (d[k] > 0 ? -1.0 : 1.0) : 0.0;
          nly = (k == 1) ? (d[k] > 0 ? -1.0 : 1.0) : 0.0;
        }
        t_out = std::min(t_out, t2);
      }
      if (t_in > t_out || t_out < 0)
        return false;
      span->t_in = t_in;
      span->t_out = t_out;
      span->nx = static_cast<float>(sh.cos_yaw * nlx - sh.sin_yaw * nly);
      span->ny = static_cast<float>(sh.sin_yaw * nlx + sh.cos_yaw * nly);
      return true;
    }
    case ShapeKind::Cylinder:
    {
      const double b = lx * ldx + ly * ldy;
      const double c = lx * lx + ly * ly - sh.ex * sh.ex;
      const double disc = b * b - c;
      if (disc < 0)
        return false;
      const double root = std::sqrt(disc);
      span->t_in = -b - root;
      span->t_out = -b + root;
      if (span->t_out < 0)
        return false;
      const double px = rx + span->t_in * dx, py = ry + span->t_in * dy;
      span->nx = static_cast<float>(px / sh.ex);
      span->ny = static_cast<float>(py / sh.ex);
      return true;
    }
    case ShapeKind::Ellipsoid:
    {
      const double ia = 1.0 / (sh.ex * sh.ex), ib = 1.0 / (sh.ey * sh.ey);
      span->qa = ldx * ldx * ia + ldy * ldy * ib;
      span->qb = 2.0 * (lx * ldx * ia + ly * ldy * ib);
      span->qc = lx * lx * ia + ly * ly * ib;
      const double disc = span->qb * span->qb - 4.0 * span->qa * (span->qc - 1.0);
      if (disc < 0 || span->qa <= 0)
        return false;
      const double root = std::sqrt(disc);
      span->t_in = (-span->qb - root) / (2.0 * span->qa);
      span->t_out = (-span->qb + root) / (2.0 * span->qa);
      return span->t_out >= 0;
    }
  }
  return false;
}

bool hitSpan(const Span& span, double oz, double s, RayHit* hit)
{
  const Shape& sh = *span.shape;
  if (sh.kind == ShapeKind::Ellipsoid)
  {
    // Add the vertical term to the footprint quadratic: the 3D ellipsoid along this ray.
    const double ic = 1.0 / (sh.ez * sh.ez);
    const double h = oz - sh.cz;
    const double a = span.qa + s * s * ic;
    const double b = span.qb + 2.0 * h * s * ic;
    const double c = span.qc + h * h * ic - 1.0;
    const double disc = b * b - 4.0 * a * c;
    if (disc < 0)
      return false;
    const double root = std::sqrt(disc);
    double t = (-b - root) / (2.0 * a);
    if (t < 0)
      return false;  // origin inside or solid behind: no return
    // Normal: gradient of the implicit function in the local frame, rotated back.
    const double rx = span.ox + t * span.dx - sh.cx, ry = span.oy + t * span.dy - sh.cy;
    const double lx = (sh.cos_yaw * rx + sh.sin_yaw * ry) / (sh.ex * sh.ex);
    const double ly = (-sh.sin_yaw * rx + sh.cos_yaw * ry) / (sh.ey * sh.ey);
    const double lz = (h + s * t) * ic;
    const double gx = sh.cos_yaw * lx - sh.sin_yaw * ly, gy = sh.sin_yaw * lx + sh.cos_yaw * ly;
    const double n = std::sqrt(gx * gx + gy * gy + lz * lz);
    hit->nx = static_cast<float>(gx / n);
    hit->ny = static_cast<float>(gy / n);
    hit->nz = static_cast<float>(lz / n);
    hit->t = t;
    hit->surface = sh.surface;
    return true;
  }
  const double t_in = std::max(span.t_in, 0.0);
  const double z_in = oz + s * t_in;
  if (z_in >= sh.z0 && z_in <= sh.z1)
  {
    if (span.t_in < 0)
      return false;  // origin inside the solid
    hit->t = t_in;
    hit->nx = span.nx;
    hit->ny = span.ny;
    hit->nz = 0;
    hit->surface = sh.surface;
    return true;
  }
  double t_cap;
  float nz;
  if (z_in > sh.z1 && s < 0)
  {
    t_cap = (sh.z1 - oz) / s;
    nz = 1;
  }
  else if (z_in < sh.z0 && s > 0)
  {
    t_cap = (sh.z0 - oz) / s;
    nz = -1;
  }
  else
  {
    return false;
  }
  if (t_cap > span.t_out)
    return false;
  hit->t = t_cap;
  hit->nx = 0;
  hit->ny = 0;
  hit->nz = nz;
  hit->surface = sh.surface;
  return true;
}

RayHit intersect(const Shape& shape, double ox, double oy, double oz, double dx, double dy, double s)
{
  RayHit hit;
  Span span;
  if (columnSpan(shape, ox, oy, dx, dy, &span))
  {
    if (!hitSpan(span, oz, s, &hit))
      hit = RayHit();
  }
  return hit;
}
}  // namespace sim
}  // namespace lidar_tracking

#include "lidar_tracking/ros/cloud_conversion.h"

#include <pcl_conversions/pcl_conversions.h>

#include <cmath>
#include <cstring>
#include <sstream>

namespace lidar_tracking
{
namespace
{
using sensor_msgs::PointField;

std::size_t datatypeSize(uint8_t datatype)
{
  switch (datatype)
  {
    case PointField::INT8:
    case PointField::UINT8:
      return 1;
    case PointField::INT16:
    case PointField::UINT16:
      return 2;
    case PointField::INT32:
    case PointField::UINT32:
    case PointField::FLOAT32:
      return 4;
    case PointField::FLOAT64:
      return 8;
    default:
      return 0;
  }
}

const char* datatypeName(uint8_t datatype)
{
  static const char* const kNames[] = { "?", "INT8", "UINT8", "INT16", "UINT16", "INT32", "UINT32", "FLOAT32", "FLOAT64" };
  return datatype <= 8 ? kNames[datatype] : "?";
}

/// Reads one scalar of any PointField datatype as double.
double readAs(const uint8_t* p, uint8_t datatype)
{
  switch (datatype)
  {
    case PointField::INT8: { int8_t v; std::memcpy(&v, p, 1); return v; }
    case PointField::UINT8: { uint8_t v; std::memcpy(&v, p, 1); return v; }
    case PointField::INT16: { int16_t v; std::memcpy(&v, p, 2); return v; }
    case PointField::UINT16: { uint16_t v; std::memcpy(&v, p, 2); return v; }
    case PointField::INT32: { int32_t v; std::memcpy(&v, p, 4); return v; }
    case PointField::UINT32: { uint32_t v; std::memcpy(&v, p, 4); return v; }
    case PointField::FLOAT32: { float v; std::memcpy(&v, p, 4); return v; }
    case PointField::FLOAT64: { double v; std::memcpy(&v, p, 8); return v; }
    default: return 0.0;
  }
}

bool isInteger(uint8_t datatype)
{
  return datatype >= PointField::INT8 && datatype <= PointField::UINT32;
}

struct FieldRef
{
  const PointField* field = nullptr;
  std::size_t size = 0;
};

FieldRef findField(const sensor_msgs::PointCloud2& msg, std::initializer_list<const char*> names)
{
  for (const char* name : names)
    for (const auto& f : msg.fields)
      if (f.name == name)
        return FieldRef{ &f, datatypeSize(f.datatype) };
  return FieldRef{};
}

ConversionReport fail(ConversionReport report, const std::string& why)
{
  report.ok = false;
  report.error = why;
  return report;
}
}  // namespace

ConversionReport fromPointCloud2(const sensor_msgs::PointCloud2& msg, Cloud& out)
{
  ConversionReport report;
  out.clear();
  pcl_conversions::toPCL(msg.header, out.header);
  report.points_in = static_cast<std::size_t>(msg.width) * msg.height;

  const FieldRef axis[3] = { findField(msg, { "x" }), findField(msg, { "y" }), findField(msg, { "z" }) };
  const char* const axis_names[3] = { "x", "y", "z" };
  for (int a = 0; a < 3; ++a)
  {
    if (!axis[a].field)
      return fail(report, std::string("no '") + axis_names[a] + "' field");
    const uint8_t dt = axis[a].field->datatype;
    if (dt != PointField::FLOAT32 && dt != PointField::FLOAT64)
      return fail(report, std::string("field '") + axis_names[a] + "' has datatype " + datatypeName(dt) +
                              "; coordinates must be FLOAT32 or FLOAT64");
  }
  if (msg.is_bigendian)
    return fail(report, "big-endian point data is not supported");

  const FieldRef intensity = findField(msg, { "intensity", "i", "reflectance" });
  const FieldRef ring = findField(msg, { "ring", "laser_number" });
  const FieldRef label = findField(msg, { "label" });
  report.has_intensity = intensity.field && intensity.size > 0;
  report.has_ring = ring.field && isInteger(ring.field->datatype);
  report.has_label = label.field && isInteger(label.field->datatype);

  for (const auto& f : msg.fields)
  {
    const std::size_t size = datatypeSize(f.datatype);
    if (size == 0 && (&f == axis[0].field || &f == axis[1].field || &f == axis[2].field ||
                      &f == intensity.field))
      return fail(report, "field '" + f.name + "' has unknown datatype " + std::to_string(f.datatype));
    const std::size_t end = static_cast<std::size_t>(f.offset) + size * std::max<uint32_t>(f.count, 1);
    if (size > 0 && end > msg.point_step)
    {
      std::ostringstream os;
      os << "point_step " << msg.point_step << " is smaller than the end of field '" << f.name << "' ("
         << end << " bytes)";
      return fail(report, os.str());
    }
  }
  if (report.points_in == 0)
  {
    report.ok = true;
    return report;
  }
  const std::size_t row_bytes = static_cast<std::size_t>(msg.width) * msg.point_step;
  if (msg.row_step < row_bytes)
  {
    std::ostringstream os;
    os << "row_step " << msg.row_step << " is smaller than width * point_step (" << row_bytes << ")";
    return fail(report, os.str());
  }
  const std::size_t expected = static_cast<std::size_t>(msg.height) * msg.row_step;
  if (msg.data.size() < expected)
  {
    std::ostringstream os;
    os << "data holds " << msg.data.size() << " bytes, expected height * row_step = " << expected;
    return fail(report, os.str());
  }

  out.points.reserve(report.points_in);
  const bool f32 = axis[0].field->datatype == PointField::FLOAT32 && axis[1].field->datatype == PointField::FLOAT32 &&
                   axis[2].field->datatype == PointField::FLOAT32;
  for (uint32_t row = 0; row < msg.height; ++row)
  {
    const uint8_t* row_ptr = msg.data.data() + static_cast<std::size_t>(row) * msg.row_step;
    for (uint32_t col = 0; col < msg.width; ++col)
    {
      const uint8_t* p = row_ptr + static_cast<std::size_t>(col) * msg.point_step;
      PointXYZIRL pt;
      if (f32)
      {
        std::memcpy(&pt.x, p + axis[0].field->offset, 4);
        std::memcpy(&pt.y, p + axis[1].field->offset, 4);
        std::memcpy(&pt.z, p + axis[2].field->offset, 4);
      }
      else
      {
        pt.x = static_cast<float>(readAs(p + axis[0].field->offset, axis[0].field->datatype));
        pt.y = static_cast<float>(readAs(p + axis[1].field->offset, axis[1].field->datatype));
        pt.z = static_cast<float>(readAs(p + axis[2].field->offset, axis[2].field->datatype));
      }
      if (!std::isfinite(pt.x) || !std::isfinite(pt.y) || !std::isfinite(pt.z))
      {
        ++report.non_finite;
        continue;
      }
      pt.data[3] = 1.0f;
      pt.intensity = report.has_intensity ? static_cast<float>(readAs(p + intensity.field->offset, intensity.field->datatype)) : 0.0f;
      if (!std::isfinite(pt.intensity))
        pt.intensity = 0.0f;
      pt.ring = report.has_ring ? static_cast<uint16_t>(readAs(p + ring.field->offset, ring.field->datatype)) : kRingUnknown;
      pt.label = report.has_label ? static_cast<uint32_t>(readAs(p + label.field->offset, label.field->datatype)) : 0u;
      out.points.push_back(pt);
    }
  }
  out.width = static_cast<uint32_t>(out.points.size());
  out.height = 1;
  out.is_dense = true;
  report.points_out = out.points.size();
  report.ok = true;
  return report;
}

void toPointCloud2(const Cloud& cloud, sensor_msgs::PointCloud2& msg)
{
  pcl_conversions::fromPCL(cloud.header, msg.header);
  msg.height = 1;
  msg.width = static_cast<uint32_t>(cloud.points.size());
  msg.fields.clear();
  auto add = [&msg](const char* name, uint32_t offset, uint8_t type) {
    PointField f;
    f.name = name;
    f.offset = offset;
    f.datatype = type;
    f.count = 1;
    msg.fields.push_back(f);
  };
  add("x", 0, PointField::FLOAT32);
  add("y", 4, PointField::FLOAT32);
  add("z", 8, PointField::FLOAT32);
  add("intensity", 12, PointField::FLOAT32);
  add("ring", 16, PointField::UINT16);
  add("label", 18, PointField::UINT32);
  msg.point_step = 22;
  msg.row_step = msg.point_step * msg.width;
  msg.is_bigendian = false;
  msg.is_dense = true;
  msg.data.resize(static_cast<std::size_t>(msg.row_step));
  uint8_t* p = msg.data.data();
  for (const auto& pt : cloud.points)
  {
    std::memcpy(p, &pt.x, 4);
    std::memcpy(p + 4, &pt.y, 4);
    std::memcpy(p + 8, &pt.z, 4);
    std::memcpy(p + 12, &pt.intensity, 4);
    std::memcpy(p + 16, &pt.ring, 2);
    std::memcpy(p + 18, &pt.label, 4);
    p += msg.point_step;
  }
}
}  // namespace lidar_tracking

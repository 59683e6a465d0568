/**
 * @file camera_list.h
 * @brief The `cameras` parameter of the camera nodelets: a list whose entries are either a
 * camera name (its topics are then `/<name>/image_raw`, `/<name>/camera_info`,
 * `/<name>/instance_mask` and `/<name>/detections_2d`, where camera drivers put them) or a
 * dictionary naming the topics explicitly (`name` plus any of `image`, `camera_info`, `mask`,
 * `boxes`; relative names resolve in the nodelet's namespace).
 */
#pragma once

#include <ros/ros.h>
#include <xmlrpcpp/XmlRpcValue.h>

#include <string>
#include <utility>
#include <vector>

namespace lidar_tracking
{
struct CameraTopics
{
  std::string name;
  std::string image, camera_info, mask, boxes;
};

/// Topics of the camera called @p name under the default layout.
inline CameraTopics defaultCameraTopics(const std::string& name)
{
  std::string root = name;
  while (!root.empty() && root.front() == '/')
    root.erase(0, 1);
  CameraTopics t;
  t.name = root;
  t.image = "/" + root + "/image_raw";
  t.camera_info = "/" + root + "/camera_info";
  t.mask = "/" + root + "/instance_mask";
  t.boxes = "/" + root + "/detections_2d";
  return t;
}

/**
 * @brief Reads the list parameter @p param of @p pnh (default: one camera, @p fallback_name).
 * Malformed entries are skipped and described in @p errors.
 */
inline std::vector<CameraTopics> readCameraList(const ros::NodeHandle& pnh, const std::string& param,
                                                const std::string& fallback_name, std::vector<std::string>& errors)
{
  std::vector<CameraTopics> out;
  XmlRpc::XmlRpcValue list;
  if (!pnh.getParam(param, list))
  {
    out.push_back(defaultCameraTopics(fallback_name));
    return out;
  }
  if (list.getType() != XmlRpc::XmlRpcValue::TypeArray)
  {
    errors.push_back(param + " must be a list of camera names or {name, image, camera_info, mask, boxes} entries");
    return out;
  }
  for (int i = 0; i < list.size(); ++i)
  {
    XmlRpc::XmlRpcValue& e = list[i];
    if (e.getType() == XmlRpc::XmlRpcValue::TypeString)
    {
      const std::string name = static_cast<std::string>(e);
      if (name.empty() || name == "/")
        errors.push_back(param + "[" + std::to_string(i) + "]: empty camera name");
      else
        out.push_back(defaultCameraTopics(name));
      continue;
    }
    if (e.getType() != XmlRpc::XmlRpcValue::TypeStruct || !e.hasMember("name") ||
        e["name"].getType() != XmlRpc::XmlRpcValue::TypeString)
    {
      errors.push_back(param + "[" + std::to_string(i) + "]: neither a name nor a dictionary with a string 'name'");
      continue;
    }
    CameraTopics t = defaultCameraTopics(static_cast<std::string>(e["name"]));
    bool ok = !t.name.empty();
    const std::pair<const char*, std::string*> fields[] = {
      { "image", &t.image }, { "camera_info", &t.camera_info }, { "mask", &t.mask }, { "boxes", &t.boxes }
    };
    for (const auto& f : fields)
    {
      if (!e.hasMember(f.first))
        continue;
      if (e[f.first].getType() != XmlRpc::XmlRpcValue::TypeString || static_cast<std::string>(e[f.first]).empty())
        ok = false;
      else
        *f.second = static_cast<std::string>(e[f.first]);
    }
    if (ok)
      out.push_back(t);
    else
      errors.push_back(param + "[" + std::to_string(i) + "]: empty name or a topic that is not a non-empty string");
  }
  return out;
}
}  // namespace lidar_tracking

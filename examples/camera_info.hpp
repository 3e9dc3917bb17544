// A camera's intrinsics from the ROS camera_info YAML that camera calibration tools write
// (camera_calibration, camera_info_manager): image_width, image_height, camera_matrix (K, row
// major), distortion_model and distortion_coefficients (D). yaml-cpp is the tools' alone.
#pragma once

#include <comap/adapters/tag_pose.hpp>

#include <yaml-cpp/yaml.h>

#include <string>
#include <vector>

namespace tools {

/// A calibrated camera: its model and the image size it was calibrated at [px].
struct CameraInfo {
  comap::PinholeCamera camera;
  int width = 0, height = 0;
};

/// Why a camera_info file was refused: "FILE:LINE:COLUMN: message" (LINE:COLUMN left out when the
/// problem has no place in the file, e.g. it cannot be opened).
struct CameraInfoError {
  std::string text;
};

namespace detail {

inline std::string at(const std::string& file, const YAML::Mark& mark) {
  if (mark.is_null()) return file + ": ";
  return file + ":" + std::to_string(mark.line + 1) + ":" + std::to_string(mark.column + 1) + ": ";
}

/// The numbers of sequence @p node (@p count of them, or any count when @p count < 0).
inline std::vector<double> numbers(const std::string& file, const YAML::Node& node, const std::string& name, int count) {
  if (!node.IsSequence()) throw CameraInfoError{at(file, node.Mark()) + name + ": expected a list of numbers"};
  if (count >= 0 && node.size() != static_cast<std::size_t>(count)) {
    throw CameraInfoError{at(file, node.Mark()) + name + ": expected " + std::to_string(count) + " numbers, got " +
                          std::to_string(node.size())};
  }
  std::vector<double> values;
  for (const YAML::Node& element : node) {
    try {
      values.push_back(element.as<double>());
    } catch (const YAML::Exception&) {
      throw CameraInfoError{at(file, element.Mark()) + name + ": '" + (element.IsScalar() ? element.Scalar() : "?") +
                            "' is not a number"};
    }
    if (!std::isfinite(values.back())) throw CameraInfoError{at(file, element.Mark()) + name + ": not a finite number"};
  }
  return values;
}

/// Field @p key of mapping @p parent; "missing" at the parent's place when it is not there.
inline YAML::Node field(const std::string& file, const YAML::Node& parent, const std::string& key) {
  YAML::Node node = parent[key];
  if (!node.IsDefined() || node.IsNull()) throw CameraInfoError{at(file, parent.Mark()) + "missing '" + key + "'"};
  return node;
}

/// The `data` list of matrix @p key ({rows, cols, data}, as ROS writes them), or a bare list.
inline std::vector<double> matrixData(const std::string& file, const YAML::Node& root, const std::string& key, int count) {
  const YAML::Node node = field(file, root, key);
  return numbers(file, node.IsMap() ? field(file, node, "data") : node, key, count);
}

inline int positiveInteger(const std::string& file, const YAML::Node& root, const std::string& key) {
  const YAML::Node node = field(file, root, key);
  int value = 0;
  try {
    value = node.as<int>();
  } catch (const YAML::Exception&) {
    throw CameraInfoError{at(file, node.Mark()) + key + ": expected a whole number of pixels"};
  }
  if (value <= 0) throw CameraInfoError{at(file, node.Mark()) + key + ": must be positive, got " + std::to_string(value)};
  return value;
}

}  // namespace detail

/// @brief Read a ROS camera_info YAML file: K = [fx 0 cx; 0 fy cy; 0 0 1] (its skew must be 0),
/// distortion_model `plumb_bob` with D = [k1, k2, p1, p2, k3] (fewer coefficients are padded with
/// zeros; `none` or an empty D: no distortion), and the image size.
/// @throw CameraInfoError for a file that cannot be read or parsed, a missing or malformed field,
/// or a model comap does not have (rational_polynomial, equidistant)
inline CameraInfo readCameraInfo(const std::string& file) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(file);
  } catch (const YAML::BadFile&) {
    throw CameraInfoError{file + ": cannot open file for reading"};
  } catch (const YAML::Exception& error) {
    throw CameraInfoError{detail::at(file, error.mark) + error.msg};
  }
  if (!root.IsMap()) throw CameraInfoError{detail::at(file, root.Mark()) + "expected a camera_info mapping (image_width, camera_matrix, ...)"};
  CameraInfo info;
  info.width = detail::positiveInteger(file, root, "image_width");
  info.height = detail::positiveInteger(file, root, "image_height");
  const std::vector<double> k = detail::matrixData(file, root, "camera_matrix", 9);
  if (k[1] != 0.0 || k[3] != 0.0 || k[6] != 0.0 || k[7] != 0.0 || k[8] != 1.0) {
    throw CameraInfoError{detail::at(file, root["camera_matrix"].Mark()) +
                          "camera_matrix: expected [fx, 0, cx, 0, fy, cy, 0, 0, 1] (no skew)"};
  }
  info.camera.fx = k[0];
  info.camera.cx = k[2];
  info.camera.fy = k[4];
  info.camera.cy = k[5];
  if (!(info.camera.fx > 0.0) || !(info.camera.fy > 0.0)) {
    throw CameraInfoError{detail::at(file, root["camera_matrix"].Mark()) + "camera_matrix: fx and fy must be positive"};
  }
  std::string model = "plumb_bob";
  if (const YAML::Node node = root["distortion_model"]; node.IsDefined() && !node.IsNull()) {
    model = node.IsScalar() ? node.Scalar() : "";
    if (model != "plumb_bob" && model != "none") {
      throw CameraInfoError{detail::at(file, node.Mark()) + "distortion_model '" + model +
                            "' is not supported: comap has plumb_bob (k1, k2, p1, p2, k3)"};
    }
  }
  if (const YAML::Node node = root["distortion_coefficients"]; model == "plumb_bob" && node.IsDefined() && !node.IsNull()) {
    const std::vector<double> d = detail::numbers(file, node.IsMap() ? detail::field(file, node, "data") : node,
                                                  "distortion_coefficients", -1);
    if (d.size() > 5) {
      throw CameraInfoError{detail::at(file, node.Mark()) + "distortion_coefficients: plumb_bob has at most 5 (k1, k2, p1, p2, k3), got " +
                            std::to_string(d.size())};
    }
    for (std::size_t i = 0; i < d.size(); ++i) info.camera.distortion[i] = d[i];
  }
  return info;
}

}  // namespace tools

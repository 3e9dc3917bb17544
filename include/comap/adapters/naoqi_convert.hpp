/// @file
/// NAOqi's ALMemory value `LandmarkDetected` to comap MarkDetections, for any SDK value type reached
/// through ValueTraits; no SDK include. Errors name the path and the problem.
#pragma once

#include <comap/core/angles.hpp>
#include <comap/core/naomark.hpp>
#include <comap/core/result.hpp>
#include <comap/core/transform_chain.hpp>
#include <comap/core/types.hpp>

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <limits>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace comap::naoqi {

/// What a value holds, as far as the parser cares.
enum class ValueKind { kList, kNumber, kString, kOther };

/// @brief How the parser reads an SDK value type. Specialize for each type (naoqi.hpp does it for
/// AL::ALValue and qi::AnyValue; tests for a stand-in):
///   static ValueKind kind(const Value&);
///   static std::size_t size(const Value&);             // called only on kList
///   static Child at(const Value&, std::size_t index);  // kList, index < size; Child has traits too
///   static double number(const Value&);                // kNumber: int or float alike
///   static std::string text(const Value&);             // kString
/// Functions may throw (SDK accessors do); the parser turns an exception into a ValueError.
template <typename Value> struct ValueTraits;

/// A parse failure: the Error and a message naming the path, e.g.
/// "LandmarkDetected[1][0][0]: expected 6 numbers, got 4".
struct ValueError {
  Error error = Error::kMalformedInput;
  std::string message;
};

/// TimeStamp of the image: [seconds, microseconds] since the Unix epoch.
struct Timestamp {
  std::int64_t seconds = 0;
  std::int64_t microseconds = 0;  ///< in [0, 999999]
};

/// @brief One `LandmarkDetected` value: the image's time, its marks and where the camera was.
/// Each mark's T_robot_camera is CameraPoseInFrameRobot (the pose when the image was taken).
template <typename Scalar> struct LandmarkImage {
  Timestamp timestamp;
  std::vector<MarkDetection<Scalar>> marks;  ///< in NAOqi's order; empty for the value []
  /// False for [] and the NAOqi 1.x layout [TimeStamp, MarkInfos]: give the camera pose with
  /// withCameraTransform(image, motion.getTransform(camera, 2, true)).
  bool has_camera_pose = false;
  Isometry3<Scalar> T_torso_camera = Isometry3<Scalar>::Identity();  ///< CameraPoseInFrameTorso
  Isometry3<Scalar> T_robot_camera = Isometry3<Scalar>::Identity();  ///< CameraPoseInFrameRobot
  std::string camera_name;  ///< CurrentCameraName, "CameraTop" or "CameraBottom"; empty in 1.x
};

namespace detail {

inline const char* describeKind(ValueKind kind) {
  switch (kind) {
    case ValueKind::kList: return "a list";
    case ValueKind::kNumber: return "a number";
    case ValueKind::kString: return "a string";
    case ValueKind::kOther: return "a value of another type";
  }
  return "a value of another type";
}

inline std::string formatNumber(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.9g", value);
  return buffer;
}

inline std::string indexed(const std::string& path, std::size_t index) {
  return path + "[" + std::to_string(index) + "]";
}

inline ValueError malformed(const std::string& path, const std::string& problem) {
  return {Error::kMalformedInput, path + ": " + problem};
}

template <typename Value> ValueKind kindOf(const Value& value) { return ValueTraits<Value>::kind(value); }

/// The number of elements of a list, or "expected a list, got a number".
template <typename Value> Result<std::size_t, ValueError> listSize(const Value& value, const std::string& path) {
  const ValueKind kind = kindOf(value);
  if (kind != ValueKind::kList) return malformed(path, std::string("expected a list, got ") + describeKind(kind));
  return ValueTraits<Value>::size(value);
}

/// A list of exactly N finite numbers, int or float.
template <std::size_t N, typename Value>
Result<std::array<double, N>, ValueError> readNumbers(const Value& value, const std::string& path) {
  const std::string expected = "expected " + std::to_string(N) + (N == 1 ? " number" : " numbers");
  const ValueKind kind = kindOf(value);
  if (kind != ValueKind::kList) return malformed(path, expected + ", got " + describeKind(kind));
  const std::size_t size = ValueTraits<Value>::size(value);
  if (size != N) return malformed(path, expected + ", got " + std::to_string(size));
  std::array<double, N> numbers{};
  for (std::size_t i = 0; i < N; ++i) {
    const auto element = ValueTraits<Value>::at(value, i);
    const ValueKind element_kind = kindOf(element);
    if (element_kind != ValueKind::kNumber) {
      return malformed(indexed(path, i), std::string("expected a number, got ") + describeKind(element_kind));
    }
    numbers[i] = ValueTraits<std::decay_t<decltype(element)>>::number(element);
    if (!std::isfinite(numbers[i])) {
      return ValueError{Error::kNonFiniteInput, indexed(path, i) + ": not finite (" + formatNumber(numbers[i]) + ")"};
    }
  }
  return numbers;
}

/// An integer in [low, high] that arrived as an int or an integral float.
inline Result<std::int64_t, ValueError> toInteger(double number, double low, double high, const std::string& path,
                                                 const char* what) {
  if (number != std::floor(number) || number < low || number > high) {
    return malformed(path, std::string("expected ") + what + ", got " + formatNumber(number));
  }
  return static_cast<std::int64_t>(number);
}

inline Result<Timestamp, ValueError> toTimestamp(const std::array<double, 2>& numbers, const std::string& path) {
  const auto seconds = toInteger(numbers[0], 0.0, 9.2e18, indexed(path, 0), "whole seconds >= 0");
  if (!seconds) return seconds.error();
  const auto microseconds = toInteger(numbers[1], 0.0, 999999.0, indexed(path, 1), "whole microseconds in [0, 999999]");
  if (!microseconds) return microseconds.error();
  return Timestamp{*seconds, *microseconds};
}

/// The first element of @p numbers (index into @p path) that the Scalar type cannot hold, or N.
template <typename Scalar, std::size_t N> std::size_t firstBeyondScalar(const std::array<double, N>& numbers) {
  for (std::size_t i = 0; i < N; ++i) {
    if (!(std::abs(numbers[i]) <= static_cast<double>(std::numeric_limits<Scalar>::max()))) return i;
  }
  return N;
}

template <typename Scalar> Isometry3<Scalar> toTransform(const std::array<double, 6>& p) {
  return transformFromPosition6D(Scalar(p[0]), Scalar(p[1]), Scalar(p[2]), Scalar(p[3]), Scalar(p[4]), Scalar(p[5]));
}

/// MarkInfo [ShapeInfo, ExtraInfo] = [[_, alpha, beta, sizeX, sizeY, heading], [MarkID]].
template <typename Scalar, typename Value>
Result<MarkDetection<Scalar>, ValueError> parseMarkInfo(const Value& value, const std::string& path) {
  const auto size = listSize(value, path);
  if (!size) return size.error();
  if (*size != 2) return malformed(path, "expected 2 elements [ShapeInfo, ExtraInfo], got " + std::to_string(*size));
  const std::string shape_path = indexed(path, 0);
  const auto shape = readNumbers<6>(ValueTraits<Value>::at(value, 0), shape_path);
  if (!shape) return shape.error();
  const auto extra = readNumbers<1>(ValueTraits<Value>::at(value, 1), indexed(path, 1));
  if (!extra) return extra.error();
  const auto& s = *shape;
  const double half_pi = pi<double> / 2.0;
  const char* angle_names[2] = {"alpha", "beta"};
  for (std::size_t i = 1; i <= 2; ++i) {
    if (std::abs(s[i]) > half_pi) {
      return malformed(indexed(shape_path, i),
                       std::string(angle_names[i - 1]) + " must lie in [-pi/2, pi/2], got " + formatNumber(s[i]));
    }
  }
  const char* size_names[2] = {"sizeX", "sizeY"};
  for (std::size_t i = 3; i <= 4; ++i) {
    // Checked also as stored: in float a tiny double rounds to 0 and one just below pi to pi.
    if (!(s[i] > 0.0 && s[i] < pi<double>) || !(Scalar(s[i]) > Scalar(0) && Scalar(s[i]) < pi<Scalar>)) {
      return ValueError{Error::kAngleOutOfRange, indexed(shape_path, i) + ": " + size_names[i - 3] +
                                                     " must lie in (0, pi), got " + formatNumber(s[i])};
    }
  }
  if (firstBeyondScalar<Scalar>(s) != s.size()) {
    return ValueError{Error::kNonFiniteInput, indexed(shape_path, firstBeyondScalar<Scalar>(s)) + ": " +
                                                  formatNumber(s[firstBeyondScalar<Scalar>(s)]) +
                                                  " does not fit the scalar type"};
  }
  if (!(s[0] == 0.0 || s[0] == 1.0)) {
    return malformed(indexed(shape_path, 0), "expected 0 (NAOqi 1.x) or 1 (2.x), got " + formatNumber(s[0]));
  }
  const auto id = toInteger((*extra)[0], 0.0, 9.2e18, indexed(indexed(path, 1), 0), "a mark id, an integer >= 0");
  if (!id) return id.error();
  MarkDetection<Scalar> mark;
  mark.id = *id;
  mark.alpha = Scalar(s[1]);
  mark.beta = Scalar(s[2]);
  mark.size_x = Scalar(s[3]);
  mark.size_y = Scalar(s[4]);
  mark.heading = Scalar(s[5]);
  return mark;
}

template <typename Scalar, typename Value>
Result<LandmarkImage<Scalar>, ValueError> parseLandmarkDetectedUnguarded(const Value& value, const std::string& key) {
  using Traits = ValueTraits<Value>;
  LandmarkImage<Scalar> image;
  const auto size = listSize(value, key);
  if (!size) return size.error();
  if (*size == 0) return image;
  if (*size != 2 && *size != 5) {
    return malformed(key, "expected 0, 2 or 5 elements, got " + std::to_string(*size));
  }
  const auto stamp = readNumbers<2>(Traits::at(value, 0), indexed(key, 0));
  if (!stamp) return stamp.error();
  const auto timestamp = toTimestamp(*stamp, indexed(key, 0));
  if (!timestamp) return timestamp.error();
  image.timestamp = *timestamp;

  if (*size == 5) {
    const auto torso = readNumbers<6>(Traits::at(value, 2), indexed(key, 2));
    if (!torso) return torso.error();
    const auto robot = readNumbers<6>(Traits::at(value, 3), indexed(key, 3));
    if (!robot) return robot.error();
    const auto name = Traits::at(value, 4);
    const ValueKind name_kind = kindOf(name);
    if (name_kind != ValueKind::kString) {
      return malformed(indexed(key, 4), std::string("expected a string, got ") + describeKind(name_kind));
    }
    for (const std::size_t index : {std::size_t(2), std::size_t(3)}) {
      const auto& pose = index == 2 ? *torso : *robot;
      if (const std::size_t bad = firstBeyondScalar<Scalar>(pose); bad != pose.size()) {
        return ValueError{Error::kNonFiniteInput, indexed(indexed(key, index), bad) + ": " + formatNumber(pose[bad]) +
                                                      " does not fit the scalar type"};
      }
    }
    image.camera_name = ValueTraits<std::decay_t<decltype(name)>>::text(name);
    image.T_torso_camera = toTransform<Scalar>(*torso);
    image.T_robot_camera = toTransform<Scalar>(*robot);
    image.has_camera_pose = true;
  }

  const std::string marks_path = indexed(key, 1);
  const auto marks = Traits::at(value, 1);
  const auto num_marks = listSize(marks, marks_path);
  if (!num_marks) return num_marks.error();
  for (std::size_t i = 0; i < *num_marks; ++i) {
    auto mark = parseMarkInfo<Scalar>(ValueTraits<std::decay_t<decltype(marks)>>::at(marks, i), indexed(marks_path, i));
    if (!mark) return mark.error();
    mark->T_robot_camera = image.T_robot_camera;
    image.marks.push_back(*mark);
  }
  return image;
}

}  // namespace detail

/// @brief Parse a `LandmarkDetected` value (ALLandMarkDetection, NAOqi 2.x documentation):
///   []                                     nothing seen (2.x also sends it when a mark vanishes)
///   [TimeStamp, MarkInfos]                 NAOqi 1.x (ShapeInfo[0] = 0)
///   [TimeStamp, MarkInfos, CameraPoseInFrameTorso, CameraPoseInFrameRobot, CurrentCameraName]
/// TimeStamp [s, us]; MarkInfo [[_, alpha, beta, sizeX, sizeY, heading], [MarkID]]; poses are
/// Position6D [x, y, z, wx, wy, wz] -> transformFromPosition6D. Numbers may be int or float.
/// @param key the name used in error messages
/// @return the image, or a ValueError naming the first problem found:
/// kMalformedInput (wrong kind or length, alpha or beta outside [-pi/2, pi/2], a mark id or time
/// that is not a whole number >= 0, or an exception thrown by the value's accessors),
/// kNonFiniteInput (NaN, Inf), kAngleOutOfRange (sizeX or sizeY outside (0, pi))
template <typename Scalar, typename Value>
Result<LandmarkImage<Scalar>, ValueError> parseLandmarkDetected(const Value& value,
                                                                const std::string& key = "LandmarkDetected") {
  static_assert(comap::detail::kIsSupportedScalar<Scalar>, "comap: Scalar must be float or double");
  try {
    return detail::parseLandmarkDetectedUnguarded<Scalar>(value, key);
  } catch (const std::exception& exception) {
    return ValueError{Error::kMalformedInput, key + ": the value's accessor threw: " + exception.what()};
  } catch (...) {
    return ValueError{Error::kMalformedInput, key + ": the value's accessor threw"};
  }
}

/// @brief Give every mark of @p image the camera pose ALMotion reports now, for values that carry
/// none (NAOqi 1.x): getTransform(camera, 2 = FRAME_ROBOT, true), 16 floats, row-major. This pose
/// belongs to the moment of the call, not of the image: prefer CameraPoseInFrameRobot when present.
/// @return the image with has_camera_pose set, or kInvalidTransform / kNonFiniteInput
/// (transformFromRowMajor) with a message starting "getTransform: "
template <typename Scalar, typename Container>
Result<LandmarkImage<Scalar>, ValueError> withCameraTransform(LandmarkImage<Scalar> image,
                                                              const Container& row_major_transform) {
  const auto T_robot_camera = transformFromRowMajor<Scalar>(row_major_transform);
  if (!T_robot_camera) {
    std::string problem = toString(T_robot_camera.error());
    if (row_major_transform.size() != std::size_t(16)) {
      problem = "expected 16 numbers, got " + std::to_string(row_major_transform.size());
    }
    return ValueError{T_robot_camera.error(), "getTransform: " + problem};
  }
  image.T_robot_camera = *T_robot_camera;
  image.has_camera_pose = true;
  for (auto& mark : image.marks) mark.T_robot_camera = *T_robot_camera;
  return image;
}

}  // namespace comap::naoqi

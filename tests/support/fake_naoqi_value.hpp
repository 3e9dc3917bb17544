/// @file
/// A stand-in for AL::ALValue / qi::AnyValue: a tree of lists, ints, floats and strings, with the
/// ValueTraits the NAOqi adapter reads it through, and the documented LandmarkDetected values.
#pragma once

#include <comap/adapters/naoqi_convert.hpp>

#include <cstddef>
#include <initializer_list>
#include <stdexcept>
#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace comap::test {

/// A value as NAOqi's memory holds it. `Throwing` makes every accessor throw, as an SDK value
/// might on misuse.
struct FakeValue {
  struct Throwing {};
  std::variant<std::vector<FakeValue>, int, double, std::string, Throwing> data;

  FakeValue(int number) : data(number) {}                              // NOLINT
  FakeValue(double number) : data(number) {}                           // NOLINT
  FakeValue(const char* text) : data(std::string(text)) {}            // NOLINT
  FakeValue(Throwing throwing) : data(throwing) {}                     // NOLINT
  FakeValue(std::initializer_list<FakeValue> list) : data(std::vector<FakeValue>(list)) {}
  static FakeValue list(std::vector<FakeValue> elements) {
    FakeValue value{};
    value.data = std::move(elements);
    return value;
  }
};

}  // namespace comap::test

template <> struct comap::naoqi::ValueTraits<comap::test::FakeValue> {
  using Value = comap::test::FakeValue;
  static void throwIfThrowing(const Value& value) {
    if (std::holds_alternative<Value::Throwing>(value.data)) throw std::runtime_error("fake accessor failure");
  }
  static ValueKind kind(const Value& value) {
    throwIfThrowing(value);
    switch (value.data.index()) {
      case 0: return ValueKind::kList;
      case 1:
      case 2: return ValueKind::kNumber;
      case 3: return ValueKind::kString;
      default: return ValueKind::kOther;
    }
  }
  static std::size_t size(const Value& value) { return std::get<0>(value.data).size(); }
  static const Value& at(const Value& value, std::size_t index) { return std::get<0>(value.data).at(index); }
  static double number(const Value& value) {
    if (const int* integer = std::get_if<int>(&value.data)) return *integer;
    return std::get<double>(value.data);
  }
  static std::string text(const Value& value) { return std::get<std::string>(value.data); }
};

namespace comap::test {

/// ShapeInfo of the real robot's value (OpenRoberta/robertalab issue 643): heading came as the int 6.
inline FakeValue realShapeInfo() { return {1, -0.0563, 0.1054, 0.1262, 0.1262, 6}; }
inline FakeValue realTorsoPose() { return {0.0333, 0.0123, 0.2055, 7.5e-09, -0.3012, 0.3528}; }
inline FakeValue realRobotPose() { return {0.0062, 0.0046, 0.5384, -0.0020, -0.3776, 0.3570}; }

/// A MarkInfo [ShapeInfo, ExtraInfo].
inline FakeValue markInfo(const FakeValue& shape, int id) { return {shape, FakeValue{id}}; }

/// A 2.x value with the given marks, the real robot's time and camera poses.
inline FakeValue landmarkValue(std::vector<FakeValue> marks, FakeValue robot_pose = realRobotPose()) {
  return {FakeValue{1507108853, 407227}, FakeValue::list(std::move(marks)), realTorsoPose(), std::move(robot_pose),
          "CameraTop"};
}

/// The real robot's value, element by element as it was printed.
inline FakeValue realRobotValue() { return landmarkValue({markInfo(realShapeInfo(), 64)}); }

}  // namespace comap::test

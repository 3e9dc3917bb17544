// The Motion and Memory interfaces comap::naoqi::scanHeadSweeps needs, on libqi (NAOqi >= 2.5).
// Part of the example, not of comap, and not built by CI (no SDK there). Every qi call here and in
// two_robots.cpp was checked against libqi 4.0.5's headers (tag qi-framework-v4.0.5; README
// "NAOqi" lists them): a syntax-only compile of both against those headers reports nothing in
// these files (libqi 4.0.5 itself wants Boost ~1.83 and -std=gnu++17).
#pragma once

#include <comap/adapters/naoqi.hpp>

#include <qi/anyobject.hpp>
#include <qi/anyvalue.hpp>
#include <qi/signal.hpp>

#include <boost/function.hpp>

#include <functional>
#include <string>
#include <vector>

namespace naoqi_example {

/// ALMotion through a qi::AnyObject (session->service("ALMotion").value()).
class QiMotion {
 public:
  explicit QiMotion(qi::AnyObject motion) : motion_(std::move(motion)) {}

  void setStiffnesses(const std::string& names, float stiffness) {
    motion_.call<void>("setStiffnesses", names, stiffness);
  }
  void angleInterpolation(const std::string& joint, float angle, float seconds, bool absolute) {
    motion_.call<void>("angleInterpolation", joint, angle, seconds, absolute);
  }
  std::vector<float> getAngles(const std::string& joint, bool use_sensors) {
    return motion_.call<std::vector<float>>("getAngles", joint, use_sensors);
  }
  std::vector<float> getTransform(const std::string& name, int space, bool use_sensors) {
    return motion_.call<std::vector<float>>("getTransform", name, space, use_sensors);
  }
  std::vector<float> getRobotPosition(bool use_sensors) {
    return motion_.call<std::vector<float>>("getRobotPosition", use_sensors);
  }
  /// Stiffness on and a standing posture: ALMotion walks only a robot that is awake.
  void wakeUp() { motion_.call<void>("wakeUp"); }
  /// Walks to (x, y, theta) in FRAME_ROBOT [m, m, rad]; blocks until the walk ends.
  void moveTo(float x, float y, float theta) { motion_.call<void>("moveTo", x, y, theta); }

 private:
  qi::AnyObject motion_;
};

/// ALLandMarkDetection's subscription plus ALMemory's LandmarkDetected signal.
class QiLandmarkMemory {
 public:
  using Value = qi::AnyValue;

  QiLandmarkMemory(qi::AnyObject memory, qi::AnyObject landmark_detection)
      : memory_(std::move(memory)), landmark_detection_(std::move(landmark_detection)) {}

  void subscribe(const std::string& subscriber, int period_ms, float precision,
                 std::function<void(const qi::AnyValue&)> on_value) {
    landmark_detection_.call<void>("subscribe", subscriber, period_ms, precision);
    try {
      event_ = memory_.call<qi::AnyObject>("subscriber", std::string("LandmarkDetected"));
      // connect() returns qi::FutureSync<qi::SignalLink>: value() waits for the link (or throws).
      link_ = event_.connect("signal", boost::function<void(qi::AnyValue)>(
                                           [on_value](qi::AnyValue value) { on_value(value); }))
                  .value();
    } catch (...) {
      landmark_detection_.call<void>("unsubscribe", subscriber);
      throw;
    }
  }

  /// Stops the extractor even when disconnecting the signal throws, then rethrows.
  void unsubscribe(const std::string& subscriber) {
    try {
      event_.disconnect(link_).value();  // qi::FutureSync<void>: waits, throws on failure
    } catch (...) {
      event_ = qi::AnyObject();
      landmark_detection_.call<void>("unsubscribe", subscriber);
      throw;
    }
    event_ = qi::AnyObject();  // the signal dies with its subscriber object
    landmark_detection_.call<void>("unsubscribe", subscriber);
  }

 private:
  qi::AnyObject memory_;
  qi::AnyObject landmark_detection_;
  qi::AnyObject event_;
  qi::SignalLink link_ = qi::SignalBase::invalidSignalLink;
};

}  // namespace naoqi_example

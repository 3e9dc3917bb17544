/// @file
/// The study's head sweeps on a NAO (its Pseudocodes 1 and 3), templated on the motion and memory
/// interfaces, recorded through SweepRecorder; no SDK include.
#pragma once

#include <comap/adapters/naoqi_convert.hpp>
#include <comap/core/naomark.hpp>
#include <comap/core/observation.hpp>
#include <comap/core/result.hpp>
#include <comap/core/sweeps.hpp>

#include <cmath>
#include <cstddef>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

namespace comap::naoqi {

/// ALMotion's FRAME_ROBOT, the `space` argument of getTransform.
inline constexpr int kFrameRobot = 2;

/// Options of scanHeadSweeps(); the timings are the study's (its section 4.1).
template <typename Scalar> struct HeadSweepOptions {
  Scalar mark_diameter = Scalar(0);     ///< printed disc diameter [m]: measure your prints, > 0
  NaomarkNoise<Scalar> noise;           ///< angular noise of a detection, for the covariances
  int num_sweeps = 3;                   ///< sweeps of 180 deg; marks seen in every one are kept
  Scalar sweep_seconds = Scalar(10);    ///< one sweep from extreme to extreme [s]
  Scalar pitch_seconds = Scalar(0.5);   ///< HeadPitch to 0 [s]
  Scalar setup_yaw_seconds = Scalar(1.5);  ///< HeadYaw to the nearer extreme [s]
  Scalar yaw_extreme = Scalar(1.57);    ///< |HeadYaw| at the ends of a sweep [rad], <= 2.0857
  std::string subscriber = "comap";     ///< ALLandMarkDetection subscriber name
  int period_ms = 100;                  ///< ALLandMarkDetection period [ms]
  float precision = 0.0f;               ///< ALLandMarkDetection precision
  std::string fallback_camera = "CameraTop";  ///< camera asked for when a value carries no pose (1.x)
  std::size_t max_kept_errors = 16;     ///< errors kept in the report (all are counted)
};

/// What scanHeadSweeps() saw. Feed `sweeps` to fuseSweeps().
template <typename Scalar> struct HeadSweepReport {
  std::vector<std::vector<Observation<Scalar>>> sweeps;  ///< SweepRecorder's, one entry per sweep
  int num_values = 0;           ///< LandmarkDetected values received during the sweeps
  int num_empty = 0;            ///< of which [] or without marks
  int num_recorded = 0;         ///< marks recorded (first sighting of an id in a sweep)
  int num_ignored_no_mark = 0;  ///< marks with id 0
  int num_ignored_repeat = 0;   ///< marks already recorded in the same sweep
  int num_ignored_invalid = 0;  ///< marks SweepRecorder found invalid
  int num_rejected = 0;         ///< values that did not parse, marks that gave no Observation
  int num_outside_sweeps = 0;   ///< values delivered before the first or after the last sweep
  std::vector<ValueError> errors;  ///< the first max_kept_errors rejections, with their reasons
};

namespace detail {

/// What the LandmarkDetected callback shares with the scanner; owned jointly, so that a value the
/// SDK delivers after scanHeadSweeps() returned finds it alive and ignores it.
template <typename Scalar, typename Motion> struct SweepState {
  std::mutex mutex;
  bool recording = false;
  Motion* motion = nullptr;  ///< used only while recording (the scanner is then inside its call)
  HeadSweepOptions<Scalar> options;
  SweepRecorder<Scalar> recorder;
  HeadSweepReport<Scalar> report;

  void reject(ValueError error) {
    ++report.num_rejected;
    if (report.errors.size() < options.max_kept_errors) report.errors.push_back(std::move(error));
  }

  void countRecord(SweepRecord outcome) {
    switch (outcome) {
      case SweepRecord::kRecorded: ++report.num_recorded; break;
      case SweepRecord::kIgnoredNoMark: ++report.num_ignored_no_mark; break;
      case SweepRecord::kIgnoredRepeat: ++report.num_ignored_repeat; break;
      case SweepRecord::kIgnoredInvalid: ++report.num_ignored_invalid; break;
    }
  }

  /// One LandmarkDetected value (Pseudocode 3): parse, observe each mark, record. Never throws.
  template <typename Value> void onValue(const Value& value) noexcept {
    try {
      std::lock_guard<std::mutex> lock(mutex);
      if (!recording) {
        ++report.num_outside_sweeps;
        return;
      }
      ++report.num_values;
      auto image = parseLandmarkDetected<Scalar>(value);
      if (!image) return reject(image.error());
      if (image->marks.empty()) {
        ++report.num_empty;
        return;
      }
      if (!image->has_camera_pose) {
        const std::string& camera = image->camera_name.empty() ? options.fallback_camera : image->camera_name;
        image = withCameraTransform(std::move(*image), motion->getTransform(camera, kFrameRobot, true));
        if (!image) return reject(image.error());
      }
      for (std::size_t i = 0; i < image->marks.size(); ++i) {
        const auto& mark = image->marks[i];
        const auto observation = observeNaomark(mark, options.mark_diameter, options.noise);
        if (!observation) {
          reject({observation.error(), "LandmarkDetected[1][" + std::to_string(i) + "]: mark " +
                                           std::to_string(mark.id) + ": " + toString(observation.error())});
          continue;
        }
        countRecord(recorder.record(*observation));
      }
    } catch (const std::exception& exception) {
      rejectUnlocked(std::string("LandmarkDetected callback: ") + exception.what());
    } catch (...) {
      rejectUnlocked("LandmarkDetected callback: unknown exception");
    }
  }

 private:
  void rejectUnlocked(const std::string& message) noexcept {
    try {
      std::lock_guard<std::mutex> lock(mutex);
      reject({Error::kMalformedInput, message});
    } catch (...) {
    }
  }
};

/// ALLandMarkDetection subscription and LandmarkDetected callback, released on scope exit.
template <typename Memory> class ScopedLandmarkSubscription {
 public:
  template <typename Callback>
  ScopedLandmarkSubscription(Memory& memory, std::string subscriber, int period_ms, float precision,
                             Callback&& on_value)
      : memory_(memory), subscriber_(std::move(subscriber)) {
    memory_.subscribe(subscriber_, period_ms, precision, std::forward<Callback>(on_value));
  }
  ~ScopedLandmarkSubscription() {
    try {
      memory_.unsubscribe(subscriber_);
    } catch (...) {  // a destructor must not throw; the robot drops the subscriber on disconnect
    }
  }
  ScopedLandmarkSubscription(const ScopedLandmarkSubscription&) = delete;
  ScopedLandmarkSubscription& operator=(const ScopedLandmarkSubscription&) = delete;

 private:
  Memory& memory_;
  std::string subscriber_;
};

/// Head stiffness on for one move and off after it: explicitly on success, by the destructor
/// (swallowing any second failure) when the move throws.
template <typename Motion> class HeadMove {
 public:
  explicit HeadMove(Motion& motion) : motion_(motion) { motion_.setStiffnesses("Head", 1.0f); }
  void finish() {
    released_ = true;
    motion_.setStiffnesses("Head", 0.0f);
  }
  ~HeadMove() {
    if (released_) return;
    try {
      motion_.setStiffnesses("Head", 0.0f);
    } catch (...) {
    }
  }
  HeadMove(const HeadMove&) = delete;
  HeadMove& operator=(const HeadMove&) = delete;

 private:
  Motion& motion_;
  bool released_ = false;
};

template <typename Motion> void moveHead(Motion& motion, const std::string& joint, float angle, float seconds) {
  HeadMove<Motion> move(motion);
  motion.angleInterpolation(joint, angle, seconds, true);
  move.finish();
}

/// Stops recording on scope exit, so late values are counted as outside the sweeps.
template <typename State> struct RecordingStop {
  State& state;
  ~RecordingStop() {
    std::lock_guard<std::mutex> lock(state.mutex);
    state.recording = false;
  }
};

}  // namespace detail

/// @brief The study's scan (Pseudocode 1): HeadPitch to 0 in pitch_seconds, HeadYaw to the nearer
/// extreme (+-yaw_extreme) in setup_yaw_seconds, subscribe, then num_sweeps sweeps from extreme to
/// extreme in sweep_seconds each; head stiffness 1 before and 0 after every move. Each
/// LandmarkDetected value is parsed (parseLandmarkDetected), each mark turned into an Observation
/// (observeNaomark) and recorded with SweepRecorder (Pseudocode 3: id 0 and repeats in a sweep are
/// dropped). The subscription is released on return, also when a call throws.
///
/// Motion (ALMotion), calls made from this thread except getTransform (from the callback):
///   void setStiffnesses(const std::string& names, float stiffness);
///   void angleInterpolation(const std::string& joint, float angle, float seconds, bool absolute);  // blocks
///   std::vector<float> getAngles(const std::string& joint, bool use_sensors);
///   std::vector<float> getTransform(const std::string& name, int space, bool use_sensors);  // 1.x values only
/// Memory (ALMemory's LandmarkDetected event plus ALLandMarkDetection's subscription):
///   using Value = ...;  // a type with ValueTraits, e.g. qi::AnyValue or AL::ALValue
///   void subscribe(const std::string& subscriber, int period_ms, float precision,
///                  std::function<void(const Value&)> on_value);  // on_value may run on any thread
///   void unsubscribe(const std::string& subscriber);
/// @return the report, or kInvalidSize (mark_diameter not > 0), kEmptyInput (num_sweeps < 1),
/// kNonFiniteInput (a timing or yaw_extreme not finite and > 0); bad values are counted in the
/// report, not returned. Exceptions thrown by Motion or Memory propagate after the clean-up.
template <typename Scalar, typename Motion, typename Memory>
Result<HeadSweepReport<Scalar>> scanHeadSweeps(Motion& motion, Memory& memory, const HeadSweepOptions<Scalar>& options) {
  static_assert(comap::detail::kIsSupportedScalar<Scalar>, "comap: Scalar must be float or double");
  using Value = typename Memory::Value;
  using State = detail::SweepState<Scalar, Motion>;
  if (!(std::isfinite(options.mark_diameter) && options.mark_diameter > Scalar(0))) return Error::kInvalidSize;
  if (options.num_sweeps < 1) return Error::kEmptyInput;
  for (const Scalar positive : {options.sweep_seconds, options.pitch_seconds, options.setup_yaw_seconds,
                                options.yaw_extreme}) {
    if (!(std::isfinite(positive) && positive > Scalar(0))) return Error::kNonFiniteInput;
  }
  const auto state = std::make_shared<State>();
  state->motion = &motion;
  state->options = options;

  detail::moveHead(motion, "HeadPitch", 0.0f, static_cast<float>(options.pitch_seconds));
  const std::vector<float> yaw = motion.getAngles("HeadYaw", true);
  const float extreme = static_cast<float>(options.yaw_extreme);
  float side = (!yaw.empty() && yaw.front() < 0.0f) ? -extreme : extreme;  // the nearer extreme
  detail::moveHead(motion, "HeadYaw", side, static_cast<float>(options.setup_yaw_seconds));

  {
    // Subscribed only now that the head is in place (the study's section 3.1.3).
    detail::ScopedLandmarkSubscription<Memory> subscription(
        memory, options.subscriber, options.period_ms, options.precision,
        std::function<void(const Value&)>([state](const Value& value) { state->onValue(value); }));
    detail::RecordingStop<State> stop{*state};
    for (int sweep = 0; sweep < options.num_sweeps; ++sweep) {
      {
        std::lock_guard<std::mutex> lock(state->mutex);
        state->recorder.startSweep();
        state->recording = true;
      }
      side = -side;
      detail::moveHead(motion, "HeadYaw", side, static_cast<float>(options.sweep_seconds));
    }
  }
  std::lock_guard<std::mutex> lock(state->mutex);
  HeadSweepReport<Scalar> report = state->report;
  report.sweeps = state->recorder.sweeps();
  return report;
}

}  // namespace comap::naoqi

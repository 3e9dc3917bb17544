/// @file
/// The study's head sweeps on a NAO (its Pseudocodes 1 and 3), templated on the motion and memory
/// interfaces, recorded through SweepRecorder, with ALMotion's odometry pose read around the sweeps
/// (odometryFromReadings() turns it into increments, sweepTrack() into an online estimator's
/// frames and odometry); no SDK include.
#pragma once

#include <comap/adapters/naoqi_convert.hpp>
#include <comap/core/angles.hpp>
#include <comap/core/naomark.hpp>
#include <comap/core/observation.hpp>
#include <comap/core/observation_frame.hpp>
#include <comap/core/odometry.hpp>
#include <comap/core/pose2.hpp>
#include <comap/core/result.hpp>
#include <comap/core/sweeps.hpp>

#include <chrono>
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

/// Seconds since std::chrono::steady_clock's epoch, the default HeadSweepOptions::clock.
inline double steadySeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

/// One reading of ALMotion.getRobotPosition(false) at `time` [s, HeadSweepOptions::clock]: the
/// robot's pose in its odometry frame [m, rad, heading wrapped to (-pi, pi]].
template <typename Scalar> struct OdometryReading {
  double time = 0.0;
  Pose2<Scalar> T_odom_robot;
};

/// When one sweep ran [s, HeadSweepOptions::clock]: t_begin just before its head move (stiffness
/// on, angleInterpolation; recording into it starts then), t_end after it (stiffness off).
struct SweepInterval {
  double t_begin = 0.0;
  double t_end = 0.0;
};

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
  /// the time stamps of odometry readings and sweeps [s], called from the scanning thread; empty:
  /// steadySeconds(). Tests inject a fake one.
  std::function<double()> clock = steadySeconds;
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
  int num_rejected = 0;         ///< values that did not parse, marks that gave no Observation,
                                ///< getRobotPosition readings that were not 3 finite numbers
  int num_outside_sweeps = 0;   ///< values delivered before the first or after the last sweep
  std::vector<ValueError> errors;  ///< the first max_kept_errors rejections, with their reasons
  /// getRobotPosition(false) before the first sweep and after each: num_sweeps + 1 readings in
  /// time order, less those rejected. Feed them to odometryFromReadings().
  std::vector<OdometryReading<Scalar>> odometry;
  std::vector<SweepInterval> sweep_times;  ///< one per sweep, as `sweeps`: when each ran
};

/// @brief An OdometryReading from getRobotPosition(false)'s {x, y, theta} [m, m, rad] read at
/// @p time: T_odom_robot = (x, y, wrapAngle(theta)).
/// @return the reading, or a ValueError: kMalformedInput "getRobotPosition: expected 3 numbers,
/// got N", kNonFiniteInput "getRobotPosition[i]: not finite (nan)"
template <typename Scalar, typename Container>
Result<OdometryReading<Scalar>, ValueError> odometryReading(double time, const Container& robot_position) {
  static_assert(comap::detail::kIsSupportedScalar<Scalar>, "comap: Scalar must be float or double");
  const std::string path = "getRobotPosition";
  if (robot_position.size() != std::size_t(3)) {
    return detail::malformed(path, "expected 3 numbers, got " + std::to_string(robot_position.size()));
  }
  double numbers[3];
  for (std::size_t i = 0; i < 3; ++i) {
    numbers[i] = static_cast<double>(robot_position[i]);
    if (!std::isfinite(numbers[i]) || !std::isfinite(static_cast<Scalar>(numbers[i]))) {
      return ValueError{Error::kNonFiniteInput,
                        detail::indexed(path, i) + ": not finite (" + detail::formatNumber(numbers[i]) + ")"};
    }
  }
  OdometryReading<Scalar> reading;
  reading.time = time;
  reading.T_odom_robot = {static_cast<Scalar>(numbers[0]), static_cast<Scalar>(numbers[1]),
                          wrapAngle(static_cast<Scalar>(numbers[2]))};
  return reading;
}

/// @brief The odometry increments between consecutive readings: increment k is
/// odometryFromPoses(readings[k].T_odom_robot, readings[k + 1].T_odom_robot, readings[k].time,
/// readings[k + 1].time, noise), delta = T_odom_k^-1 T_odom_k+1 (Thrun et al. 2005, Table 5.5
/// covariance), ready for OdometryChain::make().
/// @return readings.size() - 1 increments (none for fewer than 2 readings), or kTimeOrder (a time
/// that does not increase), kNonFiniteInput (a time, pose or noise field not finite),
/// kInvalidCovariance (a negative noise field); the noise is checked whatever the readings
template <typename Scalar>
Result<std::vector<Odometry<Scalar>>> odometryFromReadings(const std::vector<OdometryReading<Scalar>>& readings,
                                                           const OdometryPoseNoise<Scalar>& noise) {
  static_assert(comap::detail::kIsSupportedScalar<Scalar>, "comap: Scalar must be float or double");
  if (const auto valid = odometryFromPoses(Pose2<Scalar>{}, Pose2<Scalar>{}, 0.0, 1.0, noise); !valid) {
    return valid.error();
  }
  std::vector<Odometry<Scalar>> increments;
  if (readings.size() < 2) return increments;
  increments.reserve(readings.size() - 1);
  for (std::size_t k = 1; k < readings.size(); ++k) {
    const OdometryReading<Scalar>& begin = readings[k - 1];
    const OdometryReading<Scalar>& end = readings[k];
    auto increment = odometryFromPoses(begin.T_odom_robot, end.T_odom_robot, begin.time, end.time, noise);
    if (!increment) return increment.error();
    increments.push_back(std::move(*increment));
  }
  return increments;
}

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

/// Time the clock, read getRobotPosition(false) and keep it in the report, or count its rejection.
template <typename Scalar, typename Motion, typename State>
void readOdometry(Motion& motion, const std::function<double()>& clock, State& state) {
  const double time = clock();
  const std::vector<float> position = motion.getRobotPosition(false);
  auto reading = odometryReading<Scalar>(time, position);
  std::lock_guard<std::mutex> lock(state.mutex);
  if (!reading) return state.reject(reading.error());
  state.report.odometry.push_back(*reading);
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
/// dropped). ALMotion's odometry pose getRobotPosition(false) is read before the first sweep and
/// after each (num_sweeps + 1 readings, each stamped with options.clock just before the call) and
/// every sweep's interval is stamped (SweepInterval), so that a walking robot's sweeps are tied by
/// odometryFromReadings(). A reading that is not 3 finite numbers is counted in num_rejected with
/// its ValueError and left out. Values arriving between a sweep's t_end and the next sweep (the
/// odometry read, stiffness on) still go into the sweep just ended, as before. The subscription is released
/// on return, also when a call throws.
///
/// Motion (ALMotion), calls made from this thread except getTransform (from the callback):
///   void setStiffnesses(const std::string& names, float stiffness);
///   void angleInterpolation(const std::string& joint, float angle, float seconds, bool absolute);  // blocks
///   std::vector<float> getAngles(const std::string& joint, bool use_sensors);
///   std::vector<float> getTransform(const std::string& name, int space, bool use_sensors);  // 1.x values only
///   std::vector<float> getRobotPosition(bool use_sensors);  // {x, y, theta} [m, rad], odometry frame; false
/// Memory (ALMemory's LandmarkDetected event plus ALLandMarkDetection's subscription):
///   using Value = ...;  // a type with ValueTraits, e.g. qi::AnyValue or AL::ALValue
///   void subscribe(const std::string& subscriber, int period_ms, float precision,
///                  std::function<void(const Value&)> on_value);  // on_value may run on any thread
///   void unsubscribe(const std::string& subscriber);
/// @return the report, or kInvalidSize (mark_diameter not > 0), kEmptyInput (num_sweeps < 1),
/// kNonFiniteInput (a timing or yaw_extreme not finite and > 0); bad values are counted in the
/// report, not returned. Exceptions thrown by Motion, Memory or the clock propagate after the clean-up.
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
  const std::function<double()> clock = options.clock ? options.clock : std::function<double()>(steadySeconds);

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
    detail::readOdometry<Scalar>(motion, clock, *state);
    for (int sweep = 0; sweep < options.num_sweeps; ++sweep) {
      SweepInterval interval;
      interval.t_begin = clock();
      {
        std::lock_guard<std::mutex> lock(state->mutex);
        state->recorder.startSweep();
        state->recording = true;
      }
      side = -side;
      detail::moveHead(motion, "HeadYaw", side, static_cast<float>(options.sweep_seconds));
      interval.t_end = clock();
      {
        std::lock_guard<std::mutex> lock(state->mutex);
        state->report.sweep_times.push_back(interval);
      }
      detail::readOdometry<Scalar>(motion, clock, *state);
    }
  }
  std::lock_guard<std::mutex> lock(state->mutex);
  HeadSweepReport<Scalar> report = state->report;
  report.sweeps = state->recorder.sweeps();
  return report;
}

/// What one scan gives an online estimator (e.g. FixedLagSmoother's addFrame() and addOdometry()),
/// both in time order; feedSweepTrack() adds them in the order such an estimator needs.
template <typename Scalar> struct SweepTrack {
  /// One per sweep, at the middle of its SweepInterval, with that sweep's observations (empty when
  /// it recorded none): a robot standing during the sweep makes the time immaterial, one walking
  /// is best placed at the sweep's middle. Times strictly increasing.
  std::vector<ObservationFrame<Scalar>> frames;
  /// odometryFromReadings() of the readings (after `since`, when given): from at or before the
  /// first sweep's t_begin to at or after the last one's t_end, so every frame is covered.
  std::vector<Odometry<Scalar>> odometry;
};

namespace detail {

template <typename Scalar>
Result<SweepTrack<Scalar>> sweepTrackFrom(const HeadSweepReport<Scalar>& report, const OdometryPoseNoise<Scalar>& noise,
                                          const OdometryReading<Scalar>* since) {
  if (report.sweeps.size() != report.sweep_times.size()) return Error::kMalformedInput;
  if (report.sweeps.empty()) return Error::kEmptyInput;
  for (const SweepInterval& interval : report.sweep_times) {
    if (!std::isfinite(interval.t_begin) || !std::isfinite(interval.t_end)) return Error::kNonFiniteInput;
  }
  SweepTrack<Scalar> track;
  track.frames.reserve(report.sweeps.size());
  for (std::size_t k = 0; k < report.sweeps.size(); ++k) {
    const SweepInterval& interval = report.sweep_times[k];
    if (interval.t_end < interval.t_begin) return Error::kTimeOrder;
    if (k > 0 && interval.t_begin < report.sweep_times[k - 1].t_end) return Error::kTimeOrder;
    const double middle = interval.t_begin + 0.5 * (interval.t_end - interval.t_begin);
    if (k > 0 && !(middle > track.frames.back().time)) return Error::kTimeOrder;
    track.frames.push_back({middle, report.sweeps[k]});
  }
  std::vector<OdometryReading<Scalar>> readings;
  readings.reserve(report.odometry.size() + 1);
  if (since != nullptr) readings.push_back(*since);
  readings.insert(readings.end(), report.odometry.begin(), report.odometry.end());
  auto increments = odometryFromReadings(readings, noise);
  if (!increments) return increments.error();
  // The scan's own readings must bracket its sweeps (`since` cannot stand in for a rejected first
  // reading: the walk before the scan would then be spread over the first sweep).
  if (report.odometry.empty() || !(report.odometry.front().time <= report.sweep_times.front().t_begin) ||
      !(report.odometry.back().time >= report.sweep_times.back().t_end)) {
    return Error::kTimeOrder;
  }
  track.odometry = std::move(*increments);
  return track;
}

}  // namespace detail

/// @brief An online estimator's inputs from one scan: frame k at the middle of sweep_times[k]
/// with sweeps[k], and odometryFromReadings(report.odometry, noise), which covers every frame.
/// @return the track, or kMalformedInput (sweeps and sweep_times of different sizes), kEmptyInput
/// (no sweep), kNonFiniteInput (a time, a reading or a noise field not finite), kInvalidCovariance
/// (a negative noise field), kTimeOrder (a sweep ending before it began or beginning before the
/// previous one ended, two sweeps with one middle, readings whose times do not increase, or
/// readings that do not bracket the sweeps: none at or before the first sweep's t_begin or none at
/// or after the last one's t_end, as when scanHeadSweeps() rejected that reading)
template <typename Scalar>
Result<SweepTrack<Scalar>> sweepTrack(const HeadSweepReport<Scalar>& report, const OdometryPoseNoise<Scalar>& noise) {
  static_assert(comap::detail::kIsSupportedScalar<Scalar>, "comap: Scalar must be float or double");
  return detail::sweepTrackFrom(report, noise, static_cast<const OdometryReading<Scalar>*>(nullptr));
}

/// @brief sweepTrack() continuing the robot's odometry from @p since (the previous scan's last
/// reading, or a later one): the first increment runs from it to the report's first reading, so a
/// walk between scans is in the odometry and an estimator sees no gap in it.
/// @return sweepTrack()'s errors; kTimeOrder also when @p since is not before the report's first reading
template <typename Scalar>
Result<SweepTrack<Scalar>> sweepTrack(const HeadSweepReport<Scalar>& report, const OdometryPoseNoise<Scalar>& noise,
                                      const OdometryReading<Scalar>& since) {
  static_assert(comap::detail::kIsSupportedScalar<Scalar>, "comap: Scalar must be float or double");
  return detail::sweepTrackFrom(report, noise, &since);
}

/// @brief Adds @p track to @p estimator for @p robot in time order, each frame before the odometry
/// increment that reaches its time (an online estimator holds a frame until odometry reaches it
/// and refuses one older than its lag): estimator.addFrame(robot, frame) and
/// estimator.addOdometry(robot, increment), each returning a Status (FixedLagSmoother's do).
/// @return the first error of those calls (what was added before it stays added)
template <typename Estimator, typename Scalar>
Status feedSweepTrack(Estimator& estimator, const std::string& robot, const SweepTrack<Scalar>& track) {
  std::size_t next = 0;
  for (const Odometry<Scalar>& increment : track.odometry) {
    for (; next < track.frames.size() && track.frames[next].time <= increment.t_end; ++next) {
      if (const Status added = estimator.addFrame(robot, track.frames[next]); !added) return added;
    }
    if (const Status added = estimator.addOdometry(robot, increment); !added) return added;
  }
  for (; next < track.frames.size(); ++next) {  // past the odometry: only a track made by hand
    if (const Status added = estimator.addFrame(robot, track.frames[next]); !added) return added;
  }
  return {};
}

}  // namespace comap::naoqi

/// @file
/// Walking a list of RobotMoves on a NAO (ALMotion.moveTo, one call per move), with ALMotion's
/// odometry pose read before the first move and after each, templated on the motion interface;
/// no SDK include.
///
/// Motion (ALMotion), every call made from the caller's thread:
///   void moveTo(float x, float y, float theta);  // FRAME_ROBOT [m, m, rad]; blocks until the move ends
///   std::vector<float> getRobotPosition(bool use_sensors);  // {x, y, theta} [m, rad], odometry frame; false
///   void wakeUp();  // optional: called first when Motion has it and WalkOptions::wake_up is set
/// Any of them may throw (a NAOqi call does): walkMoves() catches it and reports it.
#pragma once

#include <comap/adapters/naoqi_convert.hpp>
#include <comap/adapters/naoqi_scanner.hpp>
#include <comap/core/result.hpp>
#include <comap/core/robot_moves.hpp>
#include <comap/core/types.hpp>

#include <cmath>
#include <cstddef>
#include <exception>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace comap::naoqi {

/// Options of walkMoves().
struct WalkOptions {
  /// Call motion.wakeUp() before the first move (ALMotion walks only a robot that is awake), when
  /// Motion has a wakeUp(); a Motion without one is walked as it is.
  bool wake_up = true;
  std::size_t max_kept_errors = 16;  ///< errors kept in the report (all are counted)
  /// the time stamps of the odometry readings [s], as HeadSweepOptions::clock (the same clock, so
  /// that a walk's readings and a scan's follow each other); empty: steadySeconds().
  std::function<double()> clock = steadySeconds;
};

/// @brief What walkMoves() did, whether the walk finished or not: nothing that happened is lost.
/// The walk finished when `failure` is empty, and then moves_done == num_moves; otherwise moves
/// [0, moves_done) were walked, the one at moves_done was refused or interrupted (the robot may have
/// walked part of it: the last reading says where it stopped), and those after it were not sent.
template <typename Scalar> struct [[nodiscard]] WalkReport {
  std::size_t num_moves = 0;   ///< moves asked for
  std::size_t moves_done = 0;  ///< moveTo() calls that returned, in order from the first
  /// getRobotPosition(false) after wakeUp, before the first move, and after each move done (and once
  /// after a moveTo() that threw), each stamped with WalkOptions::clock just before the call, in
  /// time order, less those rejected. Feed them, after the reading before the walk (a scan's last),
  /// to odometryFromReadings(); empty when nothing was walked.
  std::vector<OdometryReading<Scalar>> odometry;
  int num_rejected = 0;  ///< getRobotPosition readings that were not 3 finite numbers, or that threw
                         ///< after a moveTo() that threw
  std::vector<ValueError> errors;    ///< the first max_kept_errors rejections, with their reasons
  /// Why the walk stopped short, empty when it finished: kNonFiniteInput "move 3 of 7: theta not
  /// finite (nan)" (refused before any call, the robot not moved), or kMalformedInput (the code
  /// the scanner gives an SDK failure) with the call and the exception's what(): "wakeUp: ...",
  /// "before move 1 of 7: getRobotPosition: ...", "moveTo 3 of 7: ...", "after move 3 of 7:
  /// getRobotPosition: ...". Moves are counted from 1 in messages.
  std::optional<ValueError> failure;
};

namespace detail {

template <typename Motion, typename = void> struct HasWakeUp : std::false_type {};
template <typename Motion>
struct HasWakeUp<Motion, std::void_t<decltype(std::declval<Motion&>().wakeUp())>> : std::true_type {};

/// "3 of 7" for move index 2 of 7 (counted from 1, as a person reads it).
inline std::string walkMoveOf(std::size_t index, std::size_t count) {
  return std::to_string(index + 1) + " of " + std::to_string(count);
}

/// The what() of the exception being handled; call only inside a catch block.
inline std::string currentExceptionText() {
  try {
    throw;
  } catch (const std::exception& exception) {
    return exception.what();
  } catch (...) {
    return "unknown exception";
  }
}

/// The first field of @p move that is not finite, or that a float (moveTo's argument) cannot hold:
/// "x not finite (nan)", "theta beyond float (1e+300)"; empty when the move can be sent.
template <typename Scalar> std::string walkMoveProblem(const RobotMove<Scalar>& move) {
  const std::pair<const char*, Scalar> fields[3] = {{"x", move.x}, {"y", move.y}, {"theta", move.theta}};
  for (const auto& [name, value] : fields) {
    const double number = static_cast<double>(value);
    if (!std::isfinite(number)) return std::string(name) + " not finite (" + formatNumber(number) + ")";
    if (!(std::abs(number) <= static_cast<double>(std::numeric_limits<float>::max()))) {
      return std::string(name) + " beyond float (" + formatNumber(number) + ")";
    }
  }
  return std::string();
}

template <typename Scalar> void rejectWalkReading(WalkReport<Scalar>& report, std::size_t max_kept, ValueError error) {
  ++report.num_rejected;
  if (report.errors.size() < max_kept) report.errors.push_back(std::move(error));
}

/// Time the clock, read getRobotPosition(false) and keep it in the report, or count its rejection
/// (its message after "<where>: "). Exceptions of the clock and of Motion propagate.
template <typename Scalar, typename Motion>
void readWalkOdometry(Motion& motion, const std::function<double()>& clock, const std::string& where,
                      std::size_t max_kept, WalkReport<Scalar>& report) {
  const double time = clock();
  const auto position = motion.getRobotPosition(false);
  auto reading = odometryReading<Scalar>(time, position);
  if (!reading) {
    return rejectWalkReading(report, max_kept, {reading.error().error, where + ": " + reading.error().message});
  }
  report.odometry.push_back(*reading);
}

}  // namespace detail

/// @brief Walks @p moves on the robot in order: motion.moveTo(x, y, theta) once per move (as float;
/// it blocks until the move ends), after motion.wakeUp() when Motion has it and options.wake_up is
/// set, with getRobotPosition(false) read after the wake-up, before the first move, and after each
/// (num_moves + 1 readings when all goes well), so that an online estimator is fed the walk
/// (odometryFromReadings() of the previous reading and these). A reading that is not 3 finite
/// numbers is counted in num_rejected with its ValueError and left out; the walk goes on.
/// Every move is checked before any call: one that is not finite (or beyond float) is refused with
/// nothing sent, not even wakeUp(). An exception from Motion or the clock stops the walk: no later
/// move is sent; after a moveTo() that threw, getRobotPosition(false) is read once more (its own
/// failure kept in `errors`) for where the robot stopped. No moves: no call at all.
/// See the file comment for the Motion interface.
/// @return the report, always: WalkReport::failure says why the walk stopped short, if it did
template <typename Scalar, typename Motion>
WalkReport<Scalar> walkMoves(Motion& motion, const std::vector<RobotMove<Scalar>>& moves, const WalkOptions& options = {}) {
  static_assert(comap::detail::kIsSupportedScalar<Scalar>, "comap: Scalar must be float or double");
  WalkReport<Scalar> report;
  const std::size_t count = moves.size();
  report.num_moves = count;
  for (std::size_t k = 0; k < count; ++k) {
    if (std::string problem = detail::walkMoveProblem(moves[k]); !problem.empty()) {
      report.failure = ValueError{Error::kNonFiniteInput, "move " + detail::walkMoveOf(k, count) + ": " + problem};
      return report;
    }
  }
  if (count == 0) return report;
  const std::function<double()> clock = options.clock ? options.clock : std::function<double()>(steadySeconds);
  const std::size_t max_kept = options.max_kept_errors;

  std::string step = "wakeUp";  // the call under way, for the failure's message
  bool moving = false;          // whether that call is a moveTo()
  try {
    if constexpr (detail::HasWakeUp<Motion>::value) {
      if (options.wake_up) motion.wakeUp();
    }
    std::string where = "before move " + detail::walkMoveOf(0, count);
    step = where + ": getRobotPosition";
    detail::readWalkOdometry<Scalar>(motion, clock, where, max_kept, report);
    for (std::size_t k = 0; k < count; ++k) {
      const RobotMove<Scalar>& move = moves[k];
      step = "moveTo " + detail::walkMoveOf(k, count);
      moving = true;
      motion.moveTo(static_cast<float>(move.x), static_cast<float>(move.y), static_cast<float>(move.theta));
      moving = false;
      ++report.moves_done;
      where = "after move " + detail::walkMoveOf(k, count);
      step = where + ": getRobotPosition";
      detail::readWalkOdometry<Scalar>(motion, clock, where, max_kept, report);
    }
  } catch (...) {
    report.failure = ValueError{Error::kMalformedInput, step + ": " + detail::currentExceptionText()};
  }
  if (moving) {  // the robot may have walked part of the move: where did it stop?
    const std::string where = "after failed move " + detail::walkMoveOf(report.moves_done, count);
    try {
      detail::readWalkOdometry<Scalar>(motion, clock, where, max_kept, report);
    } catch (...) {
      detail::rejectWalkReading(report, max_kept,
                                {Error::kMalformedInput, where + ": getRobotPosition: " + detail::currentExceptionText()});
    }
  }
  return report;
}

}  // namespace comap::naoqi

/// @file
/// How a robot carries out its velocity commands: the motion starts a delay after the command was
/// logged, at a scale of the speed asked for. A systematic odometry error, fitted on spans of true
/// motion and taken out of the commands before they are dead-reckoned.
#pragma once

#include <comap/core/odometry.hpp>
#include <comap/core/pose2.hpp>
#include <comap/core/result.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <iterator>
#include <limits>
#include <utility>
#include <vector>

namespace comap {

/// The motion a command asks for starts `delay` seconds after it was logged (the drive's latency)
/// and runs at `v_scale` times its forward speed and `w_scale` times its turn rate (wheel radius
/// and track width off their nominal values: Borenstein and Feng, "Measurement and correction of
/// systematic odometry errors in mobile robots", IEEE T-RA 12(6), 1996). The identity by default.
struct CommandResponse {
  double delay = 0.0;    ///< [s], in [0, 5]
  double v_scale = 1.0;  ///< in (0, 10]
  double w_scale = 1.0;  ///< in (0, 10]
};

/// @brief A response that can be right: finite (kNonFiniteInput), a delay in [0, 5] s (kTimeOrder:
/// a negative one would move before the command, a longer one is most likely in milliseconds), scales
/// in (0, 10] (kInvalidWeight).
inline Status checkCommandResponse(const CommandResponse& response) {
  if (!std::isfinite(response.delay) || !std::isfinite(response.v_scale) || !std::isfinite(response.w_scale)) {
    return Error::kNonFiniteInput;
  }
  if (!(response.delay >= 0.0 && response.delay <= 5.0)) return Error::kTimeOrder;
  for (const double scale : {response.v_scale, response.w_scale}) {
    if (!(scale > 0.0 && scale <= 10.0)) return Error::kInvalidWeight;
  }
  return {};
}

/// @brief The commands as the robot carried them out: each at time + delay, with v_scale v and
/// w_scale w.
/// @return checkVelocityCommands()'s and checkCommandResponse()'s errors
inline Result<std::vector<VelocityCommand>> respondedCommands(const std::vector<VelocityCommand>& commands,
                                                              const CommandResponse& response) {
  if (const Status valid = checkVelocityCommands(commands); !valid) return valid.error();
  if (const Status valid = checkCommandResponse(response); !valid) return valid.error();
  std::vector<VelocityCommand> out;
  out.reserve(commands.size());
  for (const VelocityCommand& c : commands) {
    const VelocityCommand carried{c.time + response.delay, response.v_scale * c.v, response.w_scale * c.w};
    // Commands closer than one ulp of time + delay (far out in time) can fall on one time: keep the later.
    if (!out.empty() && !(carried.time > out.back().time)) {
      out.back() = carried;
    } else {
      out.push_back(carried);
    }
  }
  return out;
}

/// A span of true motion: the robot's pose at t_end in its frame at t_begin (a groundtruth's
/// T_begin^-1 T_end) [s, m, rad].
struct MotionSpan {
  double t_begin = 0.0;
  double t_end = 0.0;
  Pose2d truth;
};

/// Options of fitCommandResponse().
struct CommandResponseFitOptions {
  double max_delay = 1.0;     ///< delays tried: 0 to this [s], at most 5
  double delay_step = 0.005;  ///< in steps of this [s]
  int min_spans = 20;         ///< fewer usable spans are kEmptyInput
};

namespace detail {

/// The integrals of v and w over the held commands (zero before the first) from the first command's
/// time, at every command; integral(t) by binary search. O(log n) per query.
class CommandIntegral {
 public:
  explicit CommandIntegral(const std::vector<VelocityCommand>& commands) : commands_(commands) {
    v_.assign(commands.size(), 0.0);
    w_.assign(commands.size(), 0.0);
    for (std::size_t k = 1; k < commands.size(); ++k) {
      const double dt = commands[k].time - commands[k - 1].time;
      v_[k] = v_[k - 1] + commands[k - 1].v * dt;
      w_[k] = w_[k - 1] + commands[k - 1].w * dt;
    }
  }
  CommandIntegral(std::vector<VelocityCommand>&&) = delete;  // it keeps a reference
  /// (integral of v, integral of w) from the first command to @p t.
  std::pair<double, double> at(double t) const {
    const auto after = std::upper_bound(commands_.begin(), commands_.end(), t,
                                        [](double time, const VelocityCommand& c) { return time < c.time; });
    if (after == commands_.begin()) return {0.0, 0.0};
    const auto k = static_cast<std::size_t>(std::distance(commands_.begin(), after) - 1);
    const double dt = t - commands_[k].time;
    return {v_[k] + commands_[k].v * dt, w_[k] + commands_[k].w * dt};
  }

 private:
  const std::vector<VelocityCommand>& commands_;
  std::vector<double> v_, w_;
};

/// The length of the unicycle arc from the origin to @p p's position turning by its heading:
/// chord (phi / 2) / sin(phi / 2), negative when the chord points backwards.
inline double arcLength(const Pose2d& p) {
  const double chord = std::hypot(p.x, p.y), half = 0.5 * p.heading;
  const double factor = std::abs(half) < 1e-6 ? 1.0 + half * half / 6.0 : half / std::sin(half);
  return (p.x < 0.0 ? -chord : chord) * factor;
}

}  // namespace detail

/// @brief The CommandResponse that best explains @p spans by @p commands: for each delay d on the
/// options' grid, the scales by least squares through the origin on the spans' mean speeds (the
/// true arc length / dt and heading change / dt against the mean logged v and w over
/// [t_begin - d, t_end - d]); out, the delay whose forward and turn residual sums of squares, each
/// relative to the logged commands' own (d = 0, scales 1), add up least. A scale the spans do not
/// determine to 10 % (its least-squares standard error sqrt(s^2 / sum c^2) over 0.1: too little
/// commanded on that axis) stays 1.
/// @return checkVelocityCommands()'s errors; kNonFiniteInput (a span or option not finite),
/// kTimeOrder (a span with t_end <= t_begin, a max_delay outside [0, 5] s, a step <= 0, over 10^4
/// delays), kEmptyInput (fewer than min_spans spans from the first command plus max_delay on),
/// kInvalidWeight (a fitted scale outside (0, 10]: the commands do not explain the motion)
inline Result<CommandResponse> fitCommandResponse(const std::vector<VelocityCommand>& commands, const std::vector<MotionSpan>& spans,
                                                  const CommandResponseFitOptions& options = {}) {
  if (const Status valid = checkVelocityCommands(commands); !valid) return valid.error();
  if (!std::isfinite(options.max_delay) || !std::isfinite(options.delay_step)) return Error::kNonFiniteInput;
  if (!(options.max_delay >= 0.0 && options.max_delay <= 5.0) || !(options.delay_step > 0.0) ||
      options.max_delay / options.delay_step > 1e4) {
    return Error::kTimeOrder;
  }
  std::vector<const MotionSpan*> usable;
  for (const MotionSpan& span : spans) {
    if (!std::isfinite(span.t_begin) || !std::isfinite(span.t_end) || !span.truth.isFinite()) return Error::kNonFiniteInput;
    if (!(span.t_end > span.t_begin)) return Error::kTimeOrder;
    // Every delay tried must see commands over the whole span.
    if (!commands.empty() && span.t_begin - options.max_delay >= commands.front().time) usable.push_back(&span);
  }
  if (usable.size() < static_cast<std::size_t>(std::max(options.min_spans, 1))) return Error::kEmptyInput;
  const detail::CommandIntegral integral(commands);
  const double spans_used = static_cast<double>(usable.size());
  struct Sums {
    double cc = 0.0, ct = 0.0, tt = 0.0;  // sum of command^2, command * truth, truth^2
    double residual(double k) const { return tt - 2.0 * k * ct + k * k * cc; }
    double scale(double n) const {
      if (!(cc > 0.0)) return 1.0;
      const double fitted = ct / cc;
      const double variance = std::max(residual(fitted), 0.0) / std::max(n - 1.0, 1.0);
      return std::sqrt(variance / cc) <= 0.1 ? fitted : 1.0;
    }
  };
  const auto sums_at = [&](double delay, Sums& v, Sums& w) {
    for (const MotionSpan* span : usable) {
      const double dt = span->t_end - span->t_begin;
      const auto [v0, w0] = integral.at(span->t_begin - delay);
      const auto [v1, w1] = integral.at(span->t_end - delay);
      const double cv = (v1 - v0) / dt, cw = (w1 - w0) / dt;
      const double tv = detail::arcLength(span->truth) / dt, tw = span->truth.heading / dt;
      v.cc += cv * cv, v.ct += cv * tv, v.tt += tv * tv;
      w.cc += cw * cw, w.ct += cw * tw, w.tt += tw * tw;
    }
  };
  Sums v_logged, w_logged;
  sums_at(0.0, v_logged, w_logged);
  const double v_reference = std::max(v_logged.residual(1.0), 1e-300), w_reference = std::max(w_logged.residual(1.0), 1e-300);
  CommandResponse best;
  double best_cost = std::numeric_limits<double>::infinity();
  const auto steps = static_cast<long>(std::floor(options.max_delay / options.delay_step + 1e-9));
  for (long k = 0; k <= steps; ++k) {
    const double delay = std::min(static_cast<double>(k) * options.delay_step, options.max_delay);
    Sums v, w;
    sums_at(delay, v, w);
    const double v_scale = v.scale(spans_used), w_scale = w.scale(spans_used);
    const double cost = v.residual(v_scale) / v_reference + w.residual(w_scale) / w_reference;
    if (cost < best_cost) {
      best_cost = cost;
      best = {delay, v_scale, w_scale};
    }
  }
  if (const Status valid = checkCommandResponse(best); !valid) return valid.error();
  return best;
}

}  // namespace comap

/// @file
/// A simulated wheeled robot for trajectory tests: true motion from velocity commands with white
/// velocity noise (the OdometryNoise model itself, so the odometry covariances are right), and
/// range-bearing frames of the landmarks in its field of view.
#pragma once

#include <comap/core/angles.hpp>
#include <comap/core/observation.hpp>
#include <comap/core/observation_frame.hpp>
#include <comap/core/odometry.hpp>
#include <comap/core/odometry_chain.hpp>
#include <comap/core/pose2.hpp>

#include <cmath>
#include <map>
#include <random>
#include <vector>

namespace comap::test {

/// Exact motion at the body-frame velocity (vx, vy, w) for dt: the exponential of the twist.
inline Pose2d twistMotion(double vx, double vy, double w, double dt) {
  const double th = w * dt;
  double a = 1.0, b = 0.0;  // sin th / th, (1 - cos th) / th
  if (std::abs(th) > 1e-9) {
    a = std::sin(th) / th;
    b = (1.0 - std::cos(th)) / th;
  }
  return {(a * vx - b * vy) * dt, (b * vx + a * vy) * dt, wrapAngle(th)};
}

/// What a simulated run gives: the commands (as logged), the truth at every command time and at
/// each frame, the frames, and the landmarks.
struct MovingRobotRun {
  std::vector<VelocityCommand> commands;
  std::vector<std::pair<double, Pose2d>> truth;  ///< at every command time, and the end
  std::vector<ObservationFrame<double>> frames;
  std::vector<Pose2d> frame_truth;
};

/// The true pose at @p time by the truth samples (exact at sample times; the motion between is
/// the held command's, reproduced by interpolation error below 1e-4 m for 20 Hz samples).
inline Pose2d truthAt(const MovingRobotRun& run, double time) {
  std::size_t k = 0;
  while (k + 1 < run.truth.size() && run.truth[k + 1].first <= time) ++k;
  if (k + 1 >= run.truth.size()) return run.truth.back().second;
  const double f = (time - run.truth[k].first) / (run.truth[k + 1].first - run.truth[k].first);
  const Pose2d a = run.truth[k].second, b = run.truth[k + 1].second;
  return {a.x + f * (b.x - a.x), a.y + f * (b.y - a.y), wrapAngle(a.heading + f * wrapAngle(b.heading - a.heading))};
}

/// Options of simulateMovingRobot().
struct MovingRobotOptions {
  Pose2d start{2.0, 0.0, 1.5707963267948966};
  double v = 0.3, w = 0.15;  ///< commanded [m/s], [rad/s]: a circle of radius 2 m about the origin
  double duration = 40.0, command_rate = 20.0, frame_rate = 2.0;
  double max_range = 4.5, half_field_of_view = 1.0;
  double sigma_range = 0.04, sigma_bearing = 0.015;
  OdometryNoise<double> noise;
};

/// @brief A run: the truth moves at the commands plus white velocity noise of @p options.noise's
/// spectral densities (held over each command step), the frames see @p landmarks (id -> point)
/// within range and field of view with Gaussian range and bearing noise.
inline MovingRobotRun simulateMovingRobot(const std::map<LandmarkId, Vector2<double>>& landmarks, std::mt19937& rng,
                                          const MovingRobotOptions& options = {}) {
  MovingRobotRun run;
  std::normal_distribution<double> normal;
  const double dt = 1.0 / options.command_rate;
  const int steps = static_cast<int>(std::lround(options.duration * options.command_rate));
  const int frame_every = static_cast<int>(std::lround(options.command_rate / options.frame_rate));
  Pose2d pose = options.start;
  const OdometryNoise<double>& q = options.noise;
  for (int step = 0; step <= steps; ++step) {
    const double time = step * dt;
    run.truth.emplace_back(time, pose);
    if (step % frame_every == frame_every / 2) {
      ObservationFrame<double> frame{time, {}};
      for (const auto& [id, p_map] : landmarks) {
        const Vector2<double> p = pose.inverse() * p_map;
        const double range = p.norm(), bearing = std::atan2(p.y(), p.x());
        if (range > options.max_range || std::abs(bearing) > options.half_field_of_view) continue;
        frame.observations.push_back(Observation<double>::fromRangeBearing(
            id, range + options.sigma_range * normal(rng), wrapAngle(bearing + options.sigma_bearing * normal(rng)),
            options.sigma_range, options.sigma_bearing));
      }
      if (!frame.observations.empty()) {
        run.frames.push_back(frame);
        run.frame_truth.push_back(pose);
      }
    }
    if (step == steps) break;
    run.commands.push_back({time, options.v, options.w});
    const double v = options.v, w = options.w;
    const double q_forward = q.forward_floor + q.alpha1 * v * v + q.alpha2 * w * w;
    const double q_lateral = q.lateral_floor + q.lateral_per_forward * v * v;
    const double q_turn = q.turn_floor + q.alpha3 * v * v + q.alpha4 * w * w;
    // White noise held over a step of dt: a mean velocity error of variance q / dt.
    pose = pose * twistMotion(v + std::sqrt(q_forward / dt) * normal(rng), std::sqrt(q_lateral / dt) * normal(rng),
                              w + std::sqrt(q_turn / dt) * normal(rng), dt);
  }
  return run;
}

}  // namespace comap::test

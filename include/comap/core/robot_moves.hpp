/// @file
/// A walk as the moves a legged robot's walk controller takes: turn on the spot, walk straight,
/// turn to the final heading, each in the robot's own frame (NAO's ALMotion.moveTo(x, y, theta)).
#pragma once

#include <comap/core/angles.hpp>
#include <comap/core/pose2.hpp>
#include <comap/core/types.hpp>

#include <cmath>
#include <vector>

namespace comap {

/// One move in the frame of the robot where it starts, as ALMotion.moveTo(x, y, theta) takes it
/// (FRAME_ROBOT: x forward, y left [m], theta the turn [rad, counter-clockwise, (-pi, pi]]).
template <typename Scalar> struct RobotMove {
  Scalar x = Scalar(0);
  Scalar y = Scalar(0);
  Scalar theta = Scalar(0);
};

/// @brief The moves that walk a robot from @p start through @p waypoints [map, m] in order and
/// leave it at @p final_heading [rad, map]: per leg a turn (0, 0, wrap(phi - heading)), phi =
/// atan2 of the leg, when it exceeds @p min_turn, then a walk (|leg|, 0, 0); last, the turn to
/// the final heading. Legs shorter than @p min_step [m] are skipped. Inputs must be finite.
/// @return the moves, empty when there is nothing to do
template <typename Scalar>
std::vector<RobotMove<Scalar>> movesAlong(const Pose2<Scalar>& start, const std::vector<Vector2<Scalar>>& waypoints,
                                          Scalar final_heading, Scalar min_step = Scalar(1e-4),
                                          Scalar min_turn = Scalar(1e-4)) {
  std::vector<RobotMove<Scalar>> moves;
  Vector2<Scalar> at = start.translation();
  Scalar heading = start.heading;
  const auto turnTo = [&](Scalar target) {
    const Scalar turn = wrapAngle(target - heading);
    if (std::abs(turn) > min_turn) moves.push_back({Scalar(0), Scalar(0), turn});
    heading = target;
  };
  for (const Vector2<Scalar>& next : waypoints) {
    const Vector2<Scalar> leg = next - at;
    const Scalar length = leg.norm();
    if (!(length > min_step)) continue;
    turnTo(std::atan2(leg.y(), leg.x()));
    moves.push_back({length, Scalar(0), Scalar(0)});
    at = next;
  }
  turnTo(wrapAngle(final_heading));
  return moves;
}

/// @brief Where @p moves leave a robot that starts at @p start: each move composed in the frame
/// it starts from, start * (x, y, theta) * ... (dead reckoning, no slip).
template <typename Scalar> Pose2<Scalar> poseAfterMoves(const Pose2<Scalar>& start, const std::vector<RobotMove<Scalar>>& moves) {
  Pose2<Scalar> pose = start;
  for (const RobotMove<Scalar>& move : moves) pose = pose * Pose2<Scalar>{move.x, move.y, move.theta};
  return pose;
}

}  // namespace comap

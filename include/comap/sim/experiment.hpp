/// @file
/// Monte Carlo mapping experiments: the same simulated detections solved by several pose solvers,
/// scored by the study's mean absolute errors (Romero Salas 2017, Table 8).
#pragma once

#include <comap/core/angles.hpp>
#include <comap/core/instantiation.hpp>
#include <comap/map/map_solver.hpp>
#include <comap/sim/pipeline.hpp>
#include <comap/sim/scenario.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <functional>
#include <random>
#include <vector>

namespace comap::sim {

/// Mean absolute errors of one solver over an experiment's trials. A robot that could not be
/// localized, or an unknown mark that was not placed, counts as missing, not as an error.
struct MappingErrors {
  double all_m = 0.0;              ///< positions of robots and unknown marks together [m]
  double robot_position_m = 0.0;   ///< robot positions [m]
  double robot_heading_rad = 0.0;  ///< robot headings, wrapped difference [rad]
  double unknown_m = 0.0;          ///< unknown mark positions [m]
  int trials = 0;
  int robots_localized = 0;        ///< robot poses scored, over all trials
  int robots_missing = 0;          ///< robot poses the solver could not give
  int unknown_placed = 0;          ///< unknown mark positions scored, over all trials
  int unknown_missing = 0;         ///< unknown marks the map did not place
};

/// Options of runExperiment().
template <typename Scalar> struct ExperimentOptions {
  int trials = 1000;
  unsigned seed = 1;
  SweepSimulationOptions<Scalar> sensing;  ///< camera, marks, noise, sweeps of every robot
  std::vector<PoseSolver> solvers = {PoseSolver::kStudyPairwise, PoseSolver::kMaximumLikelihood, PoseSolver::kRobust};
  SharedMapOptions<Scalar> map;            ///< everything but the solver, which `solvers` sets
  std::function<void(int done, int total)> progress;  ///< called after each trial when set
};

namespace detail {

/// Running sums behind MappingErrors.
struct ErrorSums {
  double all = 0.0, robot_position = 0.0, robot_heading = 0.0, unknown = 0.0;
  int robots = 0, robots_missing = 0, unknown_placed = 0, unknown_missing = 0;

  MappingErrors mean(int trials) const {
    const auto ratio = [](double sum, int count) { return count > 0 ? sum / count : 0.0; };
    MappingErrors errors;
    errors.all_m = ratio(all, robots + unknown_placed);
    errors.robot_position_m = ratio(robot_position, robots);
    errors.robot_heading_rad = ratio(robot_heading, robots);
    errors.unknown_m = ratio(unknown, unknown_placed);
    errors.trials = trials;
    errors.robots_localized = robots;
    errors.robots_missing = robots_missing;
    errors.unknown_placed = unknown_placed;
    errors.unknown_missing = unknown_missing;
    return errors;
  }
};

/// Adds the errors of solved @p map against @p scenario's truth to @p sums.
template <typename Scalar> void addErrors(const SharedMap<Scalar>& map, const Scenario<Scalar>& scenario, ErrorSums& sums) {
  for (const auto& robot : scenario.robots) {
    const auto estimate = map.robotPose(robot.name);
    if (!estimate) {
      ++sums.robots_missing;
      continue;
    }
    const Pose2<Scalar>& pose = estimate->T_map_robot;
    const double position = std::hypot(static_cast<double>(pose.x - robot.T_map_robot.x),
                                       static_cast<double>(pose.y - robot.T_map_robot.y));
    sums.robot_position += position;
    sums.all += position;
    sums.robot_heading += std::abs(static_cast<double>(wrapAngle(pose.heading - robot.T_map_robot.heading)));
    ++sums.robots;
  }
  for (const auto& mark : scenario.unknown) {
    const auto& estimates = map.unknownLandmarks();
    const auto found = std::find_if(estimates.begin(), estimates.end(), [&](const auto& e) { return e.id == mark.id; });
    if (found == estimates.end()) {
      ++sums.unknown_missing;
      continue;
    }
    const double error = (found->p_map - mark.p_map).template cast<double>().norm();
    sums.unknown += error;
    sums.all += error;
    ++sums.unknown_placed;
  }
}

}  // namespace detail

/// @brief Runs @p options.trials simulated mapping runs of @p scenario: each trial every robot
/// makes its head sweeps (observeBySweeps among the scenario's walls, one seeded generator for the whole
/// experiment), and the same fused detections are solved by every solver in options.solvers; the
/// errors against the scenario's truth are averaged per solver, as the study's Table 8.
/// @return one MappingErrors per solver, in options.solvers order; kEmptyInput for no trials,
/// solvers or robots; the first error of SharedMap::addKnownLandmark / addRobot
template <typename Scalar>
Result<std::vector<MappingErrors>> runExperiment(const Scenario<Scalar>& scenario, const ExperimentOptions<Scalar>& options) {
  if (options.trials <= 0 || options.solvers.empty() || scenario.robots.empty()) return Error::kEmptyInput;
  std::mt19937 rng(options.seed);
  std::vector<detail::ErrorSums> sums(options.solvers.size());
  const std::vector<ScenarioMark<Scalar>> marks = allMarks(scenario);
  for (int trial = 0; trial < options.trials; ++trial) {
    SharedMap<Scalar> map;
    for (const auto& mark : scenario.known) {
      if (const Status added = map.addKnownLandmark(mark.id, mark.p_map); !added) return added.error();
    }
    for (const auto& robot : scenario.robots) {
      const auto fused = observeBySweeps(robot.T_map_robot, marks, scenario.walls, options.sensing, rng);
      if (const Status added = map.addRobot(robot.name, observationsOf(fused)); !added) return added.error();
    }
    for (std::size_t s = 0; s < options.solvers.size(); ++s) {
      SharedMapOptions<Scalar> map_options = options.map;
      map_options.solver = options.solvers[s];
      map.solve(map_options);
      detail::addErrors(map, scenario, sums[s]);
    }
    if (options.progress) options.progress(trial + 1, options.trials);
  }
  std::vector<MappingErrors> errors;
  errors.reserve(sums.size());
  for (const auto& sum : sums) errors.push_back(sum.mean(options.trials));
  return errors;
}

/// What the study measured on real NAOs (Table 8): relative errors of a 2.40 m map (positions) and
/// of pi (headings), here converted back to metres and radians.
struct StudyReportedErrors {
  double all_m = 0.0;
  double robot_position_m = 0.0;
  double robot_heading_rad = 0.0;
};

/// @brief Table 8 of the study for its experiment @p number (1 to 4): 5.3 / 4.7 / 2.5 %,
/// 6.3 / 4.8 / 4.4 %, 6.3 / 5.2 / 3.6 %, 8.6 / 9.7 / 34.3 % (all / robot position / robot heading);
/// positions relative to 2.40 m, headings to pi. Experiment 1's text gives 12.7 cm, 11.3 cm and
/// 0.08 rad, which these reproduce.
/// @return kInvalidId for another number
inline Result<StudyReportedErrors> studyReportedErrors(int number) {
  constexpr double kSide = 2.40;
  constexpr double kTable[4][3] = {{5.3, 4.7, 2.5}, {6.3, 4.8, 4.4}, {6.3, 5.2, 3.6}, {8.6, 9.7, 34.3}};
  if (number < 1 || number > 4) return Error::kInvalidId;
  const double* row = kTable[number - 1];
  return StudyReportedErrors{row[0] / 100.0 * kSide, row[1] / 100.0 * kSide, row[2] / 100.0 * pi<double>};
}

}  // namespace comap::sim

#ifdef COMAP_SIM_INSTANCE
namespace comap::sim {
COMAP_SIM_INSTANCE Result<std::vector<MappingErrors>> runExperiment(const Scenario<float>&, const ExperimentOptions<float>&);
COMAP_SIM_INSTANCE Result<std::vector<MappingErrors>> runExperiment(const Scenario<double>&, const ExperimentOptions<double>&);
}  // namespace comap::sim
#endif

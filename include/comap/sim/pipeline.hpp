/// @file
/// The study's sensing pipeline on simulated data: sweeps -> Naomark observations -> fused sweeps.
#pragma once

#include <comap/core/geometry.hpp>
#include <comap/core/instantiation.hpp>
#include <comap/core/naomark.hpp>
#include <comap/core/observation.hpp>
#include <comap/core/sweeps.hpp>
#include <comap/map/map_solver.hpp>
#include <comap/sim/nao_sensor.hpp>
#include <comap/sim/scenario.hpp>

#include <random>
#include <vector>

namespace comap::sim {

/// @brief What one robot at T_map_robot reports after its sweeps among @p walls: simulateSweeps(),
/// each detection through observeNaomark() (with the noise model the simulation used), recorded
/// with the study's sweep rules and fused (marks seen in every sweep, positions averaged).
/// @return the fused marks, empty when the robot saw none
template <typename Scalar>
std::vector<FusedObservation<Scalar>> observeBySweeps(const Pose2<Scalar>& T_map_robot,
                                                      const std::vector<ScenarioMark<Scalar>>& marks,
                                                      const std::vector<Segment2<Scalar>>& walls,
                                                      const SweepSimulationOptions<Scalar>& options,
                                                      std::mt19937& rng,
                                                      const SweepFusionOptions& fusion = {}) {
  SweepRecorder<Scalar> recorder;
  for (const auto& sweep : simulateSweeps(T_map_robot, marks, walls, options, rng)) {
    recorder.startSweep();
    for (const auto& detection : sweep) {
      const auto observation = observeNaomark(detection, options.mark_diameter, options.noise);
      if (observation) recorder.record(*observation);
    }
  }
  const auto fused = fuseSweeps(recorder.sweeps(), fusion);
  return fused ? *fused : std::vector<FusedObservation<Scalar>>{};
}

/// @brief observeBySweeps() in an open area (no walls).
template <typename Scalar>
std::vector<FusedObservation<Scalar>> observeBySweeps(const Pose2<Scalar>& T_map_robot,
                                                      const std::vector<ScenarioMark<Scalar>>& marks,
                                                      const SweepSimulationOptions<Scalar>& options,
                                                      std::mt19937& rng,
                                                      const SweepFusionOptions& fusion = {}) {
  return observeBySweeps(T_map_robot, marks, std::vector<Segment2<Scalar>>{}, options, rng, fusion);
}

/// @brief Run the whole study pipeline on a scenario: every robot sweeps over all marks among the
/// scenario's walls (observeBySweeps with allMarks and scenario.walls), the shared map gets the known marks and each robot's fused observations,
/// and is solved with @p map_options. Robots are added in scenario order.
/// @return the solved map, or the first error of SharedMap::addKnownLandmark / addRobot (a
/// duplicate id or robot name, a non-finite position)
template <typename Scalar>
Result<SharedMap<Scalar>> mapScenario(const Scenario<Scalar>& scenario, const SweepSimulationOptions<Scalar>& options,
                              std::mt19937& rng, const SharedMapOptions<Scalar>& map_options = {}) {
  SharedMap<Scalar> map;
  for (const auto& mark : scenario.known) {
    if (const Status added = map.addKnownLandmark(mark.id, mark.p_map); !added) return added.error();
  }
  const std::vector<ScenarioMark<Scalar>> all_marks = allMarks(scenario);
  for (const auto& robot : scenario.robots) {
    const auto fused = observeBySweeps(robot.T_map_robot, all_marks, scenario.walls, options, rng);
    if (const Status added = map.addRobot(robot.name, observationsOf(fused)); !added) return added.error();
  }
  map.solve(map_options);
  return map;
}

}  // namespace comap::sim

#ifdef COMAP_SIM_INSTANCE
namespace comap::sim {
COMAP_SIM_INSTANCE std::vector<FusedObservation<float>> observeBySweeps(const Pose2<float>&, const std::vector<ScenarioMark<float>>&, const std::vector<Segment2<float>>&, const SweepSimulationOptions<float>&, std::mt19937&, const SweepFusionOptions&);
COMAP_SIM_INSTANCE std::vector<FusedObservation<double>> observeBySweeps(const Pose2<double>&, const std::vector<ScenarioMark<double>>&, const std::vector<Segment2<double>>&, const SweepSimulationOptions<double>&, std::mt19937&, const SweepFusionOptions&);
COMAP_SIM_INSTANCE Result<SharedMap<float>> mapScenario(const Scenario<float>&, const SweepSimulationOptions<float>&, std::mt19937&, const SharedMapOptions<float>&);
COMAP_SIM_INSTANCE Result<SharedMap<double>> mapScenario(const Scenario<double>&, const SweepSimulationOptions<double>&, std::mt19937&, const SharedMapOptions<double>&);
}  // namespace comap::sim
#endif

/// @file
/// Landmark-layout planning: the Cramer-Rao bound of a robot's pose from the known marks it would
/// see (the simulator's field of view, range window, tilt limit and walls), over a grid of positions.
#pragma once

#include <comap/core/angles.hpp>
#include <comap/core/correspondence.hpp>
#include <comap/core/crlb.hpp>
#include <comap/core/geometry.hpp>
#include <comap/core/grid.hpp>
#include <comap/core/instantiation.hpp>
#include <comap/core/naomark.hpp>
#include <comap/core/pose_estimate.hpp>
#include <comap/core/result.hpp>
#include <comap/sim/nao_sensor.hpp>
#include <comap/sim/scenario.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace comap::sim {

/// @brief Cramer-Rao bound of the pose of a robot at @p T_map_robot after options.num_sweeps head
/// sweeps: each known mark it can see (sightMark among @p walls) enters with the Naomark covariance
/// of its noise-free detection at the centring head yaw (observeNaomark with options.noise),
/// divided by the number of sweeps (fuseSweeps averages them), and the bound is
/// (sum J_i^T W_i J_i)^-1 (poseInformation).
/// @return kTooFewLandmarks (fewer than 2 known marks visible), kNonFiniteInput, kEmptyInput (no
/// sweeps), or kDegenerateGeometry (singular information: the visible marks coincide as seen from the robot)
template <typename Scalar>
Result<Matrix3<Scalar>> predictSweepCovariance(const Pose2<Scalar>& T_map_robot, const std::vector<ScenarioMark<Scalar>>& known,
                                               const std::vector<Segment2<Scalar>>& walls,
                                               const SweepSimulationOptions<Scalar>& options) {
  if (!T_map_robot.isFinite()) return Error::kNonFiniteInput;
  if (options.num_sweeps < 1) return Error::kEmptyInput;
  std::vector<Correspondence<Scalar>> correspondences;
  for (const auto& mark : known) {
    const MarkSighting<Scalar> sighting = sightMark(T_map_robot, mark, walls, options);
    if (sighting.visibility != Visibility::kVisible) continue;
    const auto observation = observeNaomark(sighting.detection, options.mark_diameter, options.noise);
    if (!observation) return observation.error();
    Correspondence<Scalar> c;
    c.id = mark.id;
    c.p_robot = T_map_robot.inverse() * mark.p_map;
    c.cov_robot = observation->covariance / static_cast<Scalar>(options.num_sweeps);
    c.p_map = mark.p_map;
    correspondences.push_back(c);
  }
  return poseCovarianceBound(correspondences, T_map_robot);
}

/// @brief sqrt(trace of the position block) of predictSweepCovariance(): the predicted RMS
/// position error [m].
template <typename Scalar>
Result<Scalar> predictPositionSigma(const Pose2<Scalar>& T_map_robot, const std::vector<ScenarioMark<Scalar>>& known,
                                    const std::vector<Segment2<Scalar>>& walls, const SweepSimulationOptions<Scalar>& options) {
  const auto covariance = predictSweepCovariance(T_map_robot, known, walls, options);
  if (!covariance) return covariance.error();
  return std::sqrt((*covariance)(0, 0) + (*covariance)(1, 1));
}

/// The largest grid planLayout() computes: 10^7 cells (a 100 m square at 3 cm).
inline constexpr double kMaxPlanCells = 1e7;

/// Options of planLayout().
template <typename Scalar> struct LayoutPlanOptions {
  SweepSimulationOptions<Scalar> sensing;
  Scalar cell_size = Scalar(0.05);  ///< grid spacing [m]
  Scalar heading = pi<Scalar> / Scalar(2);  ///< the robots' heading at every cell [rad] (the study's robots face +y)
  /// Cells closer than this to a wall are left out (NaN): a NAO's body is about 0.15 m from its centre.
  Scalar wall_clearance = Scalar(0.15);
};

/// @brief The predicted position sigma (predictPositionSigma) of a robot at the centre of every cell
/// of a grid over the scenario's area (or the bounding box of its marks and robots when it has
/// none), all at options.heading; NaN where the robot cannot stand (outside the area, within
/// wall_clearance of a wall) or cannot be localized (fewer than 2 known marks in sight).
/// @return kInvalidGrid for a cell size that is not positive or a grid above kMaxPlanCells,
/// kEmptyInput for nothing to span
template <typename Scalar>
Result<Grid2<Scalar>> planLayout(const Scenario<Scalar>& scenario, const LayoutPlanOptions<Scalar>& options = {}) {
  if (!(options.cell_size > Scalar(0)) || !std::isfinite(static_cast<double>(options.cell_size))) return Error::kInvalidGrid;
  Vector2<Scalar> low = Vector2<Scalar>::Constant(std::numeric_limits<Scalar>::infinity());
  Vector2<Scalar> high = -low;
  const auto extend = [&](const Vector2<Scalar>& p) {
    low = low.cwiseMin(p);
    high = high.cwiseMax(p);
  };
  if (!scenario.area.empty()) {
    for (const auto& vertex : scenario.area) extend(vertex);
  } else {
    for (const auto& mark : allMarks(scenario)) extend(mark.p_map);
    for (const auto& robot : scenario.robots) extend(robot.T_map_robot.translation());
  }
  if (!(high.x() > low.x()) || !(high.y() > low.y())) return Error::kEmptyInput;
  Grid2<Scalar> grid;
  grid.min_corner = low;
  grid.cell_size = Vector2<Scalar>::Constant(options.cell_size);
  const double columns = std::ceil(static_cast<double>((high.x() - low.x()) / options.cell_size));
  const double rows = std::ceil(static_cast<double>((high.y() - low.y()) / options.cell_size));
  if (!(columns * rows <= kMaxPlanCells)) return Error::kInvalidGrid;
  grid.columns = std::max(1, static_cast<int>(columns));
  grid.rows = std::max(1, static_cast<int>(rows));
  grid.values.assign(static_cast<std::size_t>(grid.columns) * static_cast<std::size_t>(grid.rows),
                     std::numeric_limits<Scalar>::quiet_NaN());
  for (int row = 0; row < grid.rows; ++row) {
    for (int column = 0; column < grid.columns; ++column) {
      const Vector2<Scalar> centre = grid.cellCentre(column, row);
      if (!scenario.area.empty() && !pointInPolygon(centre, scenario.area)) continue;
      bool clear = true;
      for (const auto& wall : scenario.walls) clear = clear && distanceToSegment(centre, wall) >= options.wall_clearance;
      if (!clear) continue;
      const auto sigma = predictPositionSigma(Pose2<Scalar>{centre.x(), centre.y(), options.heading}, scenario.known,
                                              scenario.walls, options.sensing);
      if (sigma) grid.at(column, row) = *sigma;
    }
  }
  return grid;
}

}  // namespace comap::sim

#ifdef COMAP_SIM_INSTANCE
namespace comap::sim {
COMAP_SIM_INSTANCE Result<Matrix3<float>> predictSweepCovariance(const Pose2<float>&, const std::vector<ScenarioMark<float>>&, const std::vector<Segment2<float>>&, const SweepSimulationOptions<float>&);
COMAP_SIM_INSTANCE Result<Matrix3<double>> predictSweepCovariance(const Pose2<double>&, const std::vector<ScenarioMark<double>>&, const std::vector<Segment2<double>>&, const SweepSimulationOptions<double>&);
COMAP_SIM_INSTANCE Result<Grid2<float>> planLayout(const Scenario<float>&, const LayoutPlanOptions<float>&);
COMAP_SIM_INSTANCE Result<Grid2<double>> planLayout(const Scenario<double>&, const LayoutPlanOptions<double>&);
}  // namespace comap::sim
#endif

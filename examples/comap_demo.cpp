// comap-demo: the study's first experiment end to end on simulated Naomark detections.
// Two NAOs behind a wall sweep their heads three times, localize from the known marks they see,
// place the unknown marks, and share one map (printed as a table, written to demo.csv and drawn
// in demo.svg with the true positions).
// The same detections are solved twice: by the study's pairwise method and by comap's
// maximum-likelihood solver (the default).
#include <comap/comap.hpp>
#include <comap/io/map_csv.hpp>
#include <comap/io/svg_map.hpp>
#include <comap/sim/pipeline.hpp>
#include <comap/sim/scenario.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>

namespace {

constexpr unsigned kSeed = 2017;
constexpr double kAreaSide = 2.40;

struct ErrorSums {
  double all = 0.0, robots = 0.0, headings = 0.0, unknown = 0.0;
  int all_count = 0, robot_count = 0, unknown_count = 0;
};

/// @p value as the table prints it (2 decimals), with -0.00 shown as 0.00.
double shown(double value) { return std::abs(value) < 0.005 ? 0.0 : value; }

/// The estimate of unknown mark @p id in @p map, or nullptr.
const comap::UnknownLandmarkEstimate<double>* findUnknown(const comap::SharedMap<double>& map, comap::LandmarkId id) {
  const auto& estimates = map.unknownLandmarks();
  const auto found = std::find_if(estimates.begin(), estimates.end(), [&](const auto& e) { return e.id == id; });
  return found == estimates.end() ? nullptr : &*found;
}

}  // namespace

int main() {
  const auto scenario = comap::sim::studyExperiment1<double>();
  const comap::sim::SweepSimulationOptions<double> options;  // V5 camera, 0.155 m marks, 3 sweeps
  comap::SharedMapOptions<double> study;
  study.solver = comap::PoseSolver::kStudyPairwise;
  std::mt19937 rng(kSeed);
  const auto study_map = comap::sim::mapScenario(scenario, options, rng, study);
  if (!study_map) {
    std::fprintf(stderr, "comap-demo: %s\n", comap::toString(study_map.error()));
    return 1;
  }
  comap::SharedMap<double> ml_map = *study_map;  // same detections, solved again
  comap::SharedMapOptions<double> ml;
  ml.solver = comap::PoseSolver::kMaximumLikelihood;
  ml_map.solve(ml);
  const comap::SharedMap<double>* maps[2] = {&*study_map, &ml_map};

  std::printf("comap demo: %s, %.2f m x %.2f m area, origin bottom-left\n", scenario.name.c_str(), kAreaSide,
              kAreaSide);
  std::printf("simulated: %d sweeps per robot, marks %.3f m, camera %.2f m high, noise %.2f mrad "
              "(half a QVGA pixel) on alpha, beta and sizeX, seed %u\n\n",
              options.num_sweeps, options.mark_diameter,
              comap::sim::cameraInRobot(options.camera, 0.0).translation().z(), options.noise.sigma_alpha * 1e3,
              kSeed);
  std::printf("%-16s %-10s %-22s | %-31s | %-31s\n", "", "", "Real", "Study pairwise", "comap maximum likelihood");
  std::printf("%-16s %-10s %6s %6s %8s |", "Type", "ID", "X(m)", "Y(m)", "Or.(rad)");
  for (int m = 0; m < 2; ++m) std::printf(" %6s %6s %8s %7s |", "X(m)", "Y(m)", "Or.(rad)", "Err(m)");
  std::printf("\n");

  ErrorSums sums[2];
  bool complete = true;
  for (const auto& robot : scenario.robots) {
    const auto& truth = robot.T_map_robot;
    std::printf("%-16s %-10s %6.2f %6.2f %8.2f |", "Robot", robot.name.c_str(), truth.x, truth.y, truth.heading);
    for (int m = 0; m < 2; ++m) {
      const auto estimate = maps[m]->robotPose(robot.name);
      if (!estimate) {
        std::printf(" %-31s |", comap::toString(estimate.error()));
        complete = false;
        continue;
      }
      const auto& pose = estimate->T_map_robot;
      const double error = std::hypot(pose.x - truth.x, pose.y - truth.y);
      sums[m].robots += error;
      sums[m].all += error;
      sums[m].headings += std::abs(comap::wrapAngle(pose.heading - truth.heading));
      ++sums[m].robot_count;
      ++sums[m].all_count;
      std::printf(" %6.2f %6.2f %8.2f %7.3f |", shown(pose.x), shown(pose.y), shown(pose.heading), error);
    }
    std::printf("\n");
  }
  for (const auto& mark : scenario.unknown) {
    const std::string id = "[" + std::to_string(mark.id) + "]";
    std::printf("%-16s %-10s %6.2f %6.2f %8s |", "UnknownLandmark", id.c_str(), mark.p_map.x(), mark.p_map.y(), "");
    for (int m = 0; m < 2; ++m) {
      const auto* found = findUnknown(*maps[m], mark.id);
      if (found == nullptr) {
        std::printf(" %-31s |", "not mapped");
        complete = false;
        continue;
      }
      const double error = (found->p_map - mark.p_map).norm();
      sums[m].unknown += error;
      sums[m].all += error;
      ++sums[m].unknown_count;
      ++sums[m].all_count;
      std::printf(" %6.2f %6.2f %8s %7.3f |", shown(found->p_map.x()), shown(found->p_map.y()), found->conflict ? "conflict" : "",
                  error);
    }
    std::printf("\n");
  }
  for (const auto& mark : scenario.known) {
    const std::string id = "[" + std::to_string(mark.id) + "]";
    std::printf("%-16s %-10s %6.2f %6.2f\n", "KnownLandmark", id.c_str(), mark.p_map.x(), mark.p_map.y());
  }

  std::printf("\nmean absolute error (Euclidean)   all positions     robots   headings    unknown\n");
  const char* names[2] = {"study pairwise", "comap maximum likelihood"};
  for (int m = 0; m < 2; ++m) {
    const auto& s = sums[m];
    const double all = s.all_count ? s.all / s.all_count : 0.0;
    std::printf("%-32s %7.3f m (%4.1f %%) %8.3f m %6.3f rad %8.3f m\n", names[m], all, 100.0 * all / kAreaSide,
                s.robot_count ? s.robots / s.robot_count : 0.0, s.robot_count ? s.headings / s.robot_count : 0.0,
                s.unknown_count ? s.unknown / s.unknown_count : 0.0);
  }
  if (const auto pose = ml_map.robotPose("bluenao")) {
    const auto diagnostics = comap::diagnose(pose->cov_pose);
    std::printf("bluenao's ML pose: sigma %.3f m in position, %.3f rad in heading (condition number %.0f)\n",
                diagnostics.position_sigma, diagnostics.heading_sigma, diagnostics.condition_number);
  }

  if (const auto relative = ml_map.whereIsRobot("bluenao", "orangenao")) {
    std::printf("bluenao: orangenao is %s (along the map axes, as the study says it);\n",
                comap::studyPhrase(*relative).c_str());
    std::printf("         in my own frame it is %s\n", comap::describeRelativePosition(*relative).c_str());
  }

  const std::string path = "demo.csv";
  if (const comap::Status written = comap::io::writeMapCsvFile(ml_map, path); !written) {
    std::fprintf(stderr, "comap-demo: %s: %s\n", path.c_str(), comap::toString(written.error()));
    return 1;
  }
  std::printf("map (maximum likelihood) written to %s\n", std::filesystem::absolute(path).string().c_str());

  comap::io::MapSvgScene<double> scene;
  scene.walls = scenario.walls;
  scene.area = scenario.area;
  for (const auto& robot : scenario.robots) scene.true_robots.push_back({robot.name, robot.T_map_robot});
  for (const auto& mark : scenario.unknown) scene.true_unknown.push_back({mark.id, mark.p_map});
  comap::io::MapSvgOptions svg_options;
  svg_options.title = "comap demo: " + scenario.name + " (maximum likelihood)";
  const std::string svg_path = "demo.svg";
  if (const comap::Status drawn = comap::io::writeMapSvgFile(ml_map, svg_path, scene, svg_options); !drawn) {
    std::fprintf(stderr, "comap-demo: %s: %s\n", svg_path.c_str(), comap::toString(drawn.error()));
    return 1;
  }
  std::printf("map picture written to %s\n", std::filesystem::absolute(svg_path).string().c_str());
  return complete ? 0 : 1;
}

// comap-demo: the study's first experiment end to end on simulated Naomark detections.
// Two NAOs behind a wall sweep their heads three times, localize from the known marks they see,
// place the unknown marks, and share one map (printed as a table, written to demo.csv and drawn
// in demo.svg with the true positions, in the current folder or --out-dir).
// The same detections are solved twice: by the study's pairwise method and by comap's
// maximum-likelihood solver (the default).
#include "command_line.hpp"

#include <comap/comap.hpp>
#include <comap/io/file_output.hpp>
#include <comap/io/map_csv.hpp>
#include <comap/io/svg_map.hpp>
#include <comap/sim/pipeline.hpp>
#include <comap/sim/scenario.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <random>
#include <string>

namespace {

constexpr unsigned kSeed = 2017;
constexpr double kAreaSide = 2.40;

const char* const kHelp = R"(Usage: comap-demo [--out-dir DIR]

Run the study's first experiment (two NAOs, three known and five unknown Naomarks, a
2.40 m square) on simulated detections, solve it with the study's pairwise method and
with comap's maximum-likelihood solver, and print both maps next to the truth.

Options:
  --out-dir DIR   write demo.csv (the maximum-likelihood map, comap-map's CSV) and
                  demo.svg (its picture, with the true positions) into DIR, which must
                  exist (default: the current folder)
  -h, --help      print this help and exit
Both files are written whole or not at all; standard error says which were written.

Exit status:
  0  both maps complete and both files written
  1  a robot or mark missing from a map, or a file could not be written
  2  bad command line
)";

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

int main(int argc, char** argv) try {
  tools::CommandLine command_line("comap-demo", kHelp);
  std::string out_dir;
  command_line.app().add_option("--out-dir", out_dir);
  if (const auto stop = command_line.parse(argc, argv)) return *stop;
  if (command_line.app().count("--out-dir") > 0 && out_dir.empty()) {
    return command_line.fail("option '--out-dir' needs a non-empty value");
  }

  const auto scenario = comap::sim::studyExperiment1<double>();
  const comap::sim::SweepSimulationOptions<double> options;  // V5 camera, 0.155 m marks, 3 sweeps
  comap::SharedMapOptions<double> study;
  study.solver = comap::PoseSolver::kStudyPairwise;
  std::mt19937 rng(kSeed);
  const auto study_map = comap::sim::mapScenario(scenario, options, rng, study);
  if (!study_map) {
    command_line.say(comap::toString(study_map.error()));
    return 1;
  }
  comap::SharedMap<double> ml_map = *study_map;  // same detections, solved again
  comap::SharedMapOptions<double> ml;
  ml.solver = comap::PoseSolver::kMaximumLikelihood;
  ml_map.solve(ml);
  const comap::SharedMap<double>* maps[2] = {&*study_map, &ml_map};
  command_line.say(std::string("solvers: ") + comap::toString(study_map->solverUsed()) + " (the study's), then " +
                   comap::toString(ml_map.solverUsed()) + " (maximum likelihood: the map written)");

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

  comap::io::MapSvgScene<double> scene;
  scene.walls = scenario.walls;
  scene.area = scenario.area;
  for (const auto& robot : scenario.robots) scene.true_robots.push_back({robot.name, robot.T_map_robot});
  for (const auto& mark : scenario.unknown) scene.true_unknown.push_back({mark.id, mark.p_map});
  comap::io::MapSvgOptions svg_options;
  svg_options.title = "comap demo: " + scenario.name + " (maximum likelihood)";
  const auto svg = comap::io::mapSvgString(ml_map, scene, svg_options);
  if (!svg) {
    command_line.say(std::string("cannot draw the map: ") + comap::toString(svg.error()) + "; nothing written");
    return 1;
  }
  const auto inFolder = [&](const char* name) {
    return out_dir.empty() ? std::string(name) : (std::filesystem::path(out_dir) / name).string();
  };
  const comap::io::OutputReport report = comap::io::writeOutputs(
      {{inFolder("demo.csv"), comap::io::mapCsvString(ml_map)}, {inFolder("demo.svg"), *svg}});
  command_line.say(comap::io::describe(report));
  if (!report.ok()) return 1;
  return complete ? 0 : 1;
} catch (const std::exception& error) {  // CLI11 or the standard library, never comap
  std::fprintf(stderr, "%s: internal error: %s\n", "comap-demo", error.what());
  return tools::kExitBadInput;
}

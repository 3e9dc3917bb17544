// comap-demo: the study's first experiment end to end on simulated Naomark detections.
// Two NAOs behind a wall sweep their heads three times, localize from the known marks they see,
// place the unknown marks, and share one map (printed as a table and written to demo.csv).
#include <comap/comap.hpp>
#include <comap/io/map_csv.hpp>
#include <comap/sim/pipeline.hpp>
#include <comap/sim/scenario.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>

namespace {

constexpr unsigned kSeed = 2017;
constexpr double kAreaSide = 2.40;

struct ErrorSums {
  double sum = 0.0;
  int count = 0;
  void add(double value) { sum += value; ++count; }
  double mean() const { return count > 0 ? sum / count : 0.0; }
};

}  // namespace

int main() {
  const auto scenario = comap::sim::studyExperiment1<double>();
  const comap::sim::SweepSimulationOptions<double> options;  // V5 camera, 0.155 m marks, 3 sweeps
  std::mt19937 rng(kSeed);
  const auto map = comap::sim::mapScenario(scenario, options, rng);
  if (!map) {
    std::fprintf(stderr, "comap-demo: %s\n", comap::toString(map.error()));
    return 1;
  }

  std::printf("comap demo: %s, %.2f m x %.2f m area, origin bottom-left\n", scenario.name.c_str(), kAreaSide,
              kAreaSide);
  std::printf("simulated: %d sweeps per robot, marks %.3f m, camera %.2f m high, noise %.2f mrad "
              "(half a QVGA pixel) on alpha, beta and sizeX, seed %u\n",
              options.num_sweeps, options.mark_diameter,
              comap::sim::cameraInRobot(options.camera, 0.0).translation().z(), options.noise.sigma_alpha * 1e3,
              kSeed);
  std::printf("solver: the study's pairwise method, circular heading mean\n\n");
  std::printf("%-16s %-10s %7s %7s %9s | %7s %7s %9s | %8s\n", "Type", "ID", "X(m)", "Y(m)", "Or.(rad)", "X(m)",
              "Y(m)", "Or.(rad)", "Error(m)");

  ErrorSums all, robots, headings, unknown;
  bool complete = true;
  for (const auto& robot : scenario.robots) {
    const auto estimate = map->robotPose(robot.name);
    const auto& truth = robot.T_map_robot;
    if (!estimate) {
      std::printf("%-16s %-10s %7.2f %7.2f %9.2f | not localized: %s\n", "Robot", robot.name.c_str(), truth.x,
                  truth.y, truth.heading, comap::toString(estimate.error()));
      complete = false;
      continue;
    }
    const auto& pose = estimate->T_map_robot;
    const double error = std::hypot(pose.x - truth.x, pose.y - truth.y);
    robots.add(error);
    all.add(error);
    headings.add(std::abs(comap::wrapAngle(pose.heading - truth.heading)));
    std::printf("%-16s %-10s %7.2f %7.2f %9.2f | %7.2f %7.2f %9.2f | %8.3f\n", "Robot", robot.name.c_str(), truth.x,
                truth.y, truth.heading, pose.x, pose.y, pose.heading, error);
  }
  for (const auto& mark : scenario.unknown) {
    const std::string id = "[" + std::to_string(mark.id) + "]";
    const auto& estimates = map->unknownLandmarks();
    const auto found = std::find_if(estimates.begin(), estimates.end(), [&](const auto& e) { return e.id == mark.id; });
    if (found == estimates.end()) {
      std::printf("%-16s %-10s %7.2f %7.2f %9s | not mapped\n", "UnknownLandmark", id.c_str(), mark.p_map.x(),
                  mark.p_map.y(), "");
      complete = false;
      continue;
    }
    const double error = (found->p_map - mark.p_map).norm();
    unknown.add(error);
    all.add(error);
    std::printf("%-16s %-10s %7.2f %7.2f %9s | %7.2f %7.2f %9s | %8.3f\n", "UnknownLandmark", id.c_str(),
                mark.p_map.x(), mark.p_map.y(), "", found->p_map.x(), found->p_map.y(), "", error);
  }
  for (const auto& mark : scenario.known) {
    const std::string id = "[" + std::to_string(mark.id) + "]";
    std::printf("%-16s %-10s %7.2f %7.2f\n", "KnownLandmark", id.c_str(), mark.p_map.x(), mark.p_map.y());
  }

  std::printf("\naverage absolute error (Euclidean): all positions %.3f m (%.1f %% of %.2f m), robots %.3f m, "
              "unknown landmarks %.3f m; robot headings %.3f rad\n",
              all.mean(), 100.0 * all.mean() / kAreaSide, kAreaSide, robots.mean(), unknown.mean(), headings.mean());

  const auto relative = map->whereIsRobot("bluenao", "orangenao");
  if (relative) {
    std::printf("bluenao: orangenao is %s (along the map axes, as the study says it);\n", comap::studyPhrase(*relative).c_str());
    std::printf("         in my own frame it is %s\n", comap::describeRelativePosition(*relative).c_str());
  }

  const std::string path = "demo.csv";
  if (const comap::Status written = comap::io::writeMapCsvFile(*map, path); !written) {
    std::fprintf(stderr, "comap-demo: %s: %s\n", path.c_str(), comap::toString(written.error()));
    return 1;
  }
  std::printf("map written to %s\n", std::filesystem::absolute(path).string().c_str());
  return complete ? 0 : 1;
}

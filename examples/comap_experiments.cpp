// comap-experiments: the study's four experiments (or any scenario file) as Monte Carlo runs on
// simulated Naomark sweeps, each trial's detections solved by the study's pairwise method and by
// comap's maximum-likelihood and misread-proof solvers; the mean absolute errors are printed next
// to what the study measured on real NAOs (its Table 8). --walking: a NAO that walks a route in
// the study's room between its sweeps, tracked from odometry and sweeps, against its Cramer-Rao bound.
#include "command_line.hpp"

#include <comap/io/csv.hpp>
#include <comap/io/scenario_csv.hpp>
#include <comap/sim/experiment.hpp>
#include <comap/sim/scenario.hpp>
#include <comap/sim/walking_experiment.hpp>

#include <cstdio>
#include <exception>
#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

#if __has_include(<unistd.h>)
#include <unistd.h>
#define COMAP_HAS_ISATTY 1
#endif

namespace {

constexpr const char* kUsage =
    "usage: comap-experiments [--trials N] [--seed S] [--scenario FILE]... [--format table|csv]\n"
    "       comap-experiments --walking [--trials N] [--seed S] [--format table|csv]\n"
    "\n"
    "Runs N simulated mapping trials (default 1000) of each scenario and prints the mean absolute\n"
    "errors of the study's pairwise solver and of comap's maximum-likelihood (ml) and misread-proof\n"
    "(robust) solvers, all on the same simulated detections of each trial.\n"
    "\n"
    "  --trials N        trials per scenario (default 1000)\n"
    "  --seed S          seed of the simulation (default 1); a run is reproducible from it\n"
    "  --scenario FILE   a scenario CSV (rows Wall, KnownLandmark, UnknownLandmark, Robot; see\n"
    "                    examples/scenarios); repeatable; default: the study's four experiments\n"
    "  --format csv      one row per scenario and method, header\n"
    "                    scenario,method,trials,all_m,robot_position_m,robot_heading_rad,unknown_m,\n"
    "                    localized,placed (as in the table: robot poses and unknown marks the\n"
    "                    solver gave over all trials, out of how many, e.g. 40/40)\n"
    "  --walking         a NAO walks 6 stops in experiment 1's room (turn, walk, turn at 0.1 m/s,\n"
    "                    three sweeps at each stop, odometry drifting 7 % of the distance and 10 %\n"
    "                    of each turn), tracked by the trajectory solver; its stops' RMSE against\n"
    "                    their Cramer-Rao bound and the NEES (3 when the covariances are right).\n"
    "                    CSV header scenario,trials,stops,stops_missing,position_rmse_m,\n"
    "                    position_crlb_m,heading_rmse_rad,heading_crlb_rad,mean_nees,unknown_placed,\n"
    "                    unknown_missing,unknown_mean_m\n"
    "  --help            this text\n"
    "\n"
    "Simulation: NAO V5 top camera, 0.155 m Naomarks, three head sweeps per robot, half a QVGA\n"
    "pixel (1.66 mrad) of noise on alpha, beta and sizeX, walls occlude. Errors: all = robots'\n"
    "and unknown marks' positions together, robot heading as wrapped difference. The study's\n"
    "figures were measured on real robots (one run each) and are shown for reference only.\n"
    "Exit status: 0 done, 2 bad arguments or scenario file.\n";

struct Arguments {
  int trials = 1000;
  unsigned seed = 1;
  std::vector<std::string> scenario_files;
  bool csv = false;
  bool walking = false;
};

/// Parse the command line. @return the exit status to stop with (help printed, or a bad command
/// line reported), or nothing to go on
std::optional<int> parseArguments(int argc, char** argv, tools::CommandLine& command_line, Arguments& arguments) {
  CLI::App& app = command_line.app();
  std::string format = "table";
  app.add_option("--trials", arguments.trials)->check(CLI::Range(1, 100000000));
  app.add_option("--seed", arguments.seed);
  app.add_option("--scenario", arguments.scenario_files);
  app.add_option("--format", format)->check(CLI::IsMember({"table", "csv"}));
  app.add_flag("--walking", arguments.walking);
  if (const auto stop = command_line.parse(argc, argv)) return stop;
  if (arguments.walking && !arguments.scenario_files.empty()) {
    return command_line.fail("--walking walks the study's room: it takes no --scenario");
  }
  arguments.csv = format == "csv";
  return std::nullopt;
}

/// A scenario to run and, for the study's own four, the number of its experiment.
struct Run {
  comap::Scenario<double> scenario;
  int study_experiment = 0;
};

const char* methodLabel(comap::PoseSolver solver) {
  switch (solver) {
    case comap::PoseSolver::kStudyPairwise: return "study pairwise (simulated)";
    case comap::PoseSolver::kClosedForm: return "comap closed form";
    case comap::PoseSolver::kMaximumLikelihood: return "comap maximum likelihood";
    case comap::PoseSolver::kRobust: return "comap misread-proof";
    case comap::PoseSolver::kJoint: return "comap joint";
    case comap::PoseSolver::kAuto: return "comap joint when shared, else ML";
  }
  return "?";
}

/// "given/(given + missing)", as the table and the CSV show a count, e.g. "38/40".
std::string countText(int given, int missing) { return std::to_string(given) + "/" + std::to_string(given + missing); }

bool stderrIsTerminal() {
#ifdef COMAP_HAS_ISATTY
  return isatty(fileno(stderr)) != 0;
#else
  return false;
#endif
}

/// --walking: the walking NAO's Monte Carlo, printed as a table or one CSV row. @return the exit status
int runWalking(const Arguments& arguments) {
  const auto scenario = comap::sim::studyExperiment1<double>();
  const auto route = comap::sim::studyWalkingRoute<double>();
  comap::sim::WalkingExperimentOptions<double> options;
  options.trials = arguments.trials;
  options.seed = arguments.seed;
  const auto errors = comap::sim::runWalkingExperiment(scenario, route, options);
  if (!errors) {
    std::fprintf(stderr, "comap-experiments: walking: %s\n", comap::toString(errors.error()));
    return 2;
  }
  const auto& e = *errors;
  if (arguments.csv) {
    std::printf("scenario,trials,stops,stops_missing,position_rmse_m,position_crlb_m,heading_rmse_rad,heading_crlb_rad,"
                "mean_nees,unknown_placed,unknown_missing,unknown_mean_m\n");
    std::printf("%s,%d,%d,%d,%.6f,%.6f,%.6f,%.6f,%.4f,%d,%d,%.6f\n", comap::io::quoteCsvField(scenario.name + ", walking").c_str(),
                e.trials, e.stops, e.stops_missing, e.position_rmse_m, e.position_crlb_m, e.heading_rmse_rad,
                e.heading_crlb_rad, e.mean_nees, e.unknown_placed, e.unknown_missing, e.unknown_mean_m);
    return 0;
  }
  std::printf("comap experiments, walking: %d trials, seed %u; a NAO walks %zu stops in %s's room, sweeping\n"
              "three times at each; odometry read per leg drifts as OdometryPoseNoise::walkingNao(). Errors at the stops.\n\n",
              e.trials, options.seed, route.size(), scenario.name.c_str());
  std::printf("%-22s %10s %12s %8s\n", "", "RMSE", "Cramer-Rao", "ratio");
  std::printf("%-22s %10.4f %12.4f %8.3f\n", "position (m)", e.position_rmse_m, e.position_crlb_m,
              e.position_rmse_m / e.position_crlb_m);
  std::printf("%-22s %10.4f %12.4f %8.3f\n", "heading (rad)", e.heading_rmse_rad, e.heading_crlb_rad,
              e.heading_rmse_rad / e.heading_crlb_rad);
  std::printf("%-22s %10.3f\n", "NEES (3: consistent)", e.mean_nees);
  std::printf("stops localized %s; unknown marks placed %s, mean error %.4f m\n", countText(e.stops, e.stops_missing).c_str(),
              countText(e.unknown_placed, e.unknown_missing).c_str(), e.unknown_mean_m);
  return 0;
}

}  // namespace

int main(int argc, char** argv) try {
  tools::CommandLine command_line("comap-experiments", kUsage);
  Arguments arguments;
  if (const auto stop = parseArguments(argc, argv, command_line, arguments)) return *stop;
  if (arguments.walking) return runWalking(arguments);
  std::vector<Run> runs;
  if (arguments.scenario_files.empty()) {
    runs = {{comap::sim::studyExperiment1<double>(), 1}, {comap::sim::studyExperiment2<double>(), 2},
            {comap::sim::studyExperiment3<double>(), 3}, {comap::sim::studyExperiment4<double>(), 4}};
  }
  for (const auto& file : arguments.scenario_files) {
    auto scenario = comap::io::readScenarioCsvFile<double>(file);
    if (!scenario) {
      std::fprintf(stderr, "%s\n", comap::io::toString(scenario.error()).c_str());
      return 2;
    }
    runs.push_back({std::move(*scenario), 0});
  }

  comap::sim::ExperimentOptions<double> options;
  options.trials = arguments.trials;
  options.seed = arguments.seed;
  const bool progress = stderrIsTerminal();
  std::string solvers;
  for (const comap::PoseSolver solver : options.solvers) solvers += (solvers.empty() ? "" : ", ") + std::string(comap::toString(solver));
  command_line.say("solvers: " + solvers + ", each on the same simulated detections of every trial");
  if (arguments.csv) {
    std::printf("scenario,method,trials,all_m,robot_position_m,robot_heading_rad,unknown_m,localized,placed\n");
  } else {
    std::printf("comap experiments: %d trials per scenario, seed %u; simulated NAO V5, %.3f m marks, %d sweeps,\n"
                "%.2f mrad noise on alpha, beta and sizeX. Mean absolute errors; \"localized\" and \"placed\" count\n"
                "robot poses and unknown marks the solver gave, over all trials.\n\n",
                options.trials, options.seed, options.sensing.mark_diameter, options.sensing.num_sweeps,
                options.sensing.noise.sigma_alpha * 1e3);
    std::printf("%-36s %8s %10s %12s %10s %10s %10s\n", "scenario / method", "all (m)", "robot (m)", "heading (rad)",
                "unknown (m)", "localized", "placed");
  }
  for (std::size_t r = 0; r < runs.size(); ++r) {
    const Run& run = runs[r];
    if (progress) {
      options.progress = [&](int done, int total) {
        if (done % 10 == 0 || done == total) {
          std::fprintf(stderr, "\rscenario %zu/%zu (%s): trial %d/%d ", r + 1, runs.size(), run.scenario.name.c_str(),
                       done, total);
          std::fflush(stderr);
        }
      };
    }
    const auto errors = comap::sim::runExperiment(run.scenario, options);
    if (progress) std::fprintf(stderr, "\r\033[K");
    if (!errors) {
      std::fprintf(stderr, "comap-experiments: %s: %s\n", run.scenario.name.c_str(), comap::toString(errors.error()));
      return 2;
    }
    const std::string name = run.scenario.name;
    if (arguments.csv) {
      for (std::size_t s = 0; s < errors->size(); ++s) {
        const auto& e = (*errors)[s];
        std::printf("%s,%s,%d,%.6f,%.6f,%.6f,%.6f,%s,%s\n", comap::io::quoteCsvField(name).c_str(),
                    comap::toString(options.solvers[s]), e.trials, e.all_m, e.robot_position_m, e.robot_heading_rad,
                    e.unknown_m, countText(e.robots_localized, e.robots_missing).c_str(),
                    countText(e.unknown_placed, e.unknown_missing).c_str());
      }
      continue;
    }
    std::printf("%s\n", name.c_str());
    if (const auto study = comap::sim::studyReportedErrors(run.study_experiment)) {
      std::printf("  %-34s %8.3f %10.3f %12.3f %10s %10s %10s\n", "study on real NAOs (Table 8)", study->all_m,
                  study->robot_position_m, study->robot_heading_rad, "-", "1 run", "");
    }
    for (std::size_t s = 0; s < errors->size(); ++s) {
      const auto& e = (*errors)[s];
      std::printf("  %-34s %8.3f %10.3f %12.3f %10.3f %10s %10s\n", methodLabel(options.solvers[s]), e.all_m,
                  e.robot_position_m, e.robot_heading_rad, e.unknown_m,
                  countText(e.robots_localized, e.robots_missing).c_str(), countText(e.unknown_placed, e.unknown_missing).c_str());
    }
  }
  return 0;
} catch (const std::exception& error) {  // CLI11 or the standard library, never comap
  std::fprintf(stderr, "%s: internal error: %s\n", "comap-experiments", error.what());
  return tools::kExitBadInput;
}

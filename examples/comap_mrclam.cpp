// comap-mrclam: comap on the real robots of the UTIAS MR.CLAM dataset. Each still moment of a
// robot that saw 3+ landmarks is a snapshot; the robot is localized from the landmarks the split
// calls known, the others are mapped and fused over all snapshots, and everything is scored
// against the Vicon groundtruth. --track estimates every robot's whole trajectory instead (batch
// smoothing with odometry, beside the EKF baseline), --calibrate fits the noise model.
#include "command_line.hpp"

#include <comap/core/angles.hpp>
#include <comap/io/file_output.hpp>
#include <comap/io/map_csv.hpp>
#include <comap/io/mrclam.hpp>
#include <comap/io/mrclam_evaluation.hpp>
#include <comap/io/mrclam_tracking.hpp>
#include <comap/io/svg_map.hpp>
#include <comap/io/svg_noise_plot.hpp>
#include <comap/io/svg_trajectories.hpp>
#include <comap/map/map_solver.hpp>

#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace {

constexpr int kExitOk = 0;
constexpr int kExitBadInput = tools::kExitBadInput;
constexpr int kExitCannotWrite = 3;

const char* const kHelp = R"(Usage: comap-mrclam --dataset DIR [--dataset DIR ...] [--split A|B|both]
                    [--solver robust|ml|closed|pairwise|joint|all] [--noise-from DIR]
                    [--format table|csv] [--svg FILE] [--ellipses] [--map-csv FILE]
       comap-mrclam --track --dataset DIR [--dataset DIR ...] [--split A|B|both]
                    [--noise-from DIR] [--format table|csv] [--svg FILE]
       comap-mrclam --calibrate --dataset DIR [--svg FILE]

Localize MR.CLAM robots from partly known landmarks and map the others, scored against the
dataset's groundtruth. A snapshot is a window of at most 1 s in which a robot stood still
(groundtruth within 1 cm and 0.01 rad) and saw at least 3 distinct landmarks.

Options:
  --dataset DIR    an MR.CLAM dataset folder as published (Barcodes.dat, ...); repeatable
  --split A|B|both A: landmarks whose subject number is divisible by 3 are known, the others
                   unknown; B: the other way round (default A)
  --solver NAME    robust (default) ML on the consensus, misread ids rejected; ml; closed;
                   pairwise (the study's); joint: every snapshot, unknown landmark and
                   robot-to-robot sighting in one estimate; all: one row each
  --joint          the same as --solver joint
  --noise-from DIR fit the noise model on dataset DIR (all its landmarks) and use it on every
                   --dataset; without it each dataset is calibrated on the split's known
                   landmarks only, so the unknown ones' groundtruth is used for scoring alone
  --format FORMAT  table (default) or csv: one row per dataset, split and solver
  --svg FILE       the fused map as SVG (one dataset, split and solver): landmarks with
                   their ids, unknown ones joined to their true position, every localized
                   snapshot's pose coloured by robot and joined to its true pose, a legend,
                   and a panel of the landmark errors magnified; with --calibrate the range
                   noise plot
  --ellipses       also draw the 95 % ellipses in the --svg map (off by default: hundreds
                   of snapshot ellipses hide the map)
  --map-csv FILE   the fused map as the study's CSV (one dataset, split and solver)
  --track          every robot over the whole run, not only its still moments: its odometry
                   and every camera frame in one batch smoothing (method batch), beside the
                   per-robot EKF baseline (method ekf, started at comap's first fix of each
                   robot), both scored on a 10 Hz grid against the groundtruth (no sample across
                   a groundtruth gap over 0.25 s, none before a robot's first fix: their share
                   is reported). The noise models (range-bearing, odometry, sighting biases) are
                   fitted on the split's known landmarks and the groundtruth, or on --noise-from,
                   and so is how each robot carries out its velocity commands (a delay and a
                   scale of v and w, printed on stderr), which every method dead-reckons.
                   A folder without RobotK_Groundtruth.dat is tracked and mapped, its robots
                   unscored (it needs --noise-from). --svg draws the estimated and true
                   trajectories over the map
  --online         with --track, also replay the run in time order through the online
                   fixed-lag smoother (method online): each 10 Hz sample scored with the
                   estimate it had at that time; its time per update (median, p99) and what
                   it held are printed on stderr
  --causal N       with --online, also solve the batch on the data up to each of N random
                   times (seed 1) and read it there, the best any causal estimate of the model
                   can do, and print its median error beside the online and batch ones on
                   stderr (one batch solve per time, about a second each)
  --lag S          the online smoother's lag [s] (default 2)
  --bias-memory S  the online smoother forgets a robot's sighting bias for a mark unseen
                   this long [s] (default 60; inf keeps every one, as the batch does)
  --commands-as-logged
                   with --track, dead-reckon the velocity commands as logged (no delay, no
                   scale), as before that fit
  --calibrate      print the noise model fitted on --dataset and stop
  -h, --help       print this help and exit

FILE '-' is standard output, which then carries that file alone (no table, no noise model).
Files are written whole or not at all; stderr names those written. Exit status: 0 done,
2 bad option or dataset (file and line on stderr; nothing written), 3 an output file could
not be written.
)";

void complain(const std::string& text) { std::fprintf(stderr, "comap-mrclam: %s\n", text.c_str()); }

struct Arguments {
  std::vector<std::string> datasets;
  std::vector<comap::io::MrclamSplit> splits{comap::io::MrclamSplit::kA};
  std::vector<comap::PoseSolver> solvers{comap::PoseSolver::kRobust};
  std::string noise_from, format = "table", svg, map_csv;
  bool calibrate = false;
  bool ellipses = false;
  bool track = false;
  bool online = false;
  bool commands_as_logged = false;
  int causal = 0;
  double lag = 2.0;
  double bias_memory = comap::FixedLagOptions<double>{}.bias_memory;
};

/// Parse the command line. @return the exit status to stop with (help printed, or a bad command
/// line reported), or nothing to go on
std::optional<int> parseArguments(int argc, char** argv, tools::CommandLine& command_line, Arguments& arguments) {
  using comap::PoseSolver;
  CLI::App& app = command_line.app();
  std::string split, solver;
  bool joint = false;
  app.add_option("--dataset", arguments.datasets);
  app.add_option("--split", split);
  app.add_option("--solver", solver);
  app.add_flag("--joint", joint);
  app.add_option("--noise-from", arguments.noise_from);
  app.add_option("--format", arguments.format);
  app.add_option("--svg", arguments.svg);
  app.add_flag("--ellipses", arguments.ellipses);
  app.add_option("--map-csv", arguments.map_csv);
  app.add_flag("--calibrate", arguments.calibrate);
  app.add_flag("--track", arguments.track);
  app.add_flag("--online", arguments.online);
  app.add_flag("--commands-as-logged", arguments.commands_as_logged);
  app.add_option("--lag", arguments.lag);
  app.add_option("--causal", arguments.causal);
  app.add_option("--bias-memory", arguments.bias_memory);
  if (const auto stop = command_line.parse(argc, argv)) return stop;
  if (arguments.track && (app.count("--solver") > 0 || joint || arguments.calibrate || arguments.ellipses ||
                          !arguments.map_csv.empty())) {
    return command_line.fail("--track takes no --solver, --joint, --calibrate, --ellipses or --map-csv");
  }
  if ((arguments.online || arguments.commands_as_logged || app.count("--lag") > 0 || app.count("--bias-memory") > 0) &&
      !arguments.track) {
    return command_line.fail("--online, --commands-as-logged, --lag and --bias-memory go with --track");
  }
  if (app.count("--causal") > 0 && !arguments.online) return command_line.fail("--causal goes with --track --online");
  if (app.count("--causal") > 0 && !(arguments.causal >= 1 && arguments.causal <= 10000)) {
    return command_line.fail("--causal must be a number of times from 1 to 10000");
  }
  if (!(arguments.lag > 0.0) || !std::isfinite(arguments.lag)) return command_line.fail("--lag must be a positive number of seconds");
  if (!(arguments.bias_memory > 0.0)) return command_line.fail("--bias-memory must be a positive number of seconds, or inf");
  if (app.count("--split") > 0) {
    if (split == "A" || split == "a") {
      arguments.splits = {comap::io::MrclamSplit::kA};
    } else if (split == "B" || split == "b") {
      arguments.splits = {comap::io::MrclamSplit::kB};
    } else if (split == "both") {
      arguments.splits = {comap::io::MrclamSplit::kA, comap::io::MrclamSplit::kB};
    } else {
      return command_line.fail("--split must be A, B or both, not '" + split + "'");
    }
  }
  if (app.count("--solver") > 0) {
    const std::vector<PoseSolver> all{PoseSolver::kRobust, PoseSolver::kMaximumLikelihood, PoseSolver::kClosedForm,
                                      PoseSolver::kStudyPairwise, PoseSolver::kJoint};
    arguments.solvers.clear();
    for (const PoseSolver candidate : all) {
      if (solver == "all" || solver == comap::toString(candidate)) arguments.solvers.push_back(candidate);
    }
    if (arguments.solvers.empty()) {
      return command_line.fail("--solver must be robust, ml, closed, pairwise, joint or all, not '" + solver + "'");
    }
  }
  if (joint) arguments.solvers = {PoseSolver::kJoint};
  if (arguments.format != "table" && arguments.format != "csv") {
    return command_line.fail("--format must be table or csv, not '" + arguments.format + "'");
  }
  if (arguments.datasets.empty()) return command_line.fail("--dataset DIR is required");
  const bool one_run = arguments.datasets.size() == 1 && arguments.splits.size() == 1 && (arguments.track || arguments.solvers.size() == 1);
  if ((!arguments.svg.empty() || !arguments.map_csv.empty()) && !one_run && !arguments.calibrate) {
    return command_line.fail("--svg and --map-csv need one dataset, one split and one solver");
  }
  if (arguments.svg == "-" && arguments.map_csv == "-") {
    return command_line.fail("'--svg -' and '--map-csv -' would both go to standard output");
  }
  return std::nullopt;
}

/// The dataset's name in tables: its folder's last component.
std::string datasetName(const std::string& folder) {
  std::filesystem::path path(folder);
  if (path.filename().empty()) path = path.parent_path();
  return path.filename().string();
}

const char* splitName(comap::io::MrclamSplit split) { return split == comap::io::MrclamSplit::kA ? "A" : "B"; }

constexpr double kDegrees = 180.0 / comap::pi<double>;

void printNoise(const std::string& name, const comap::RangeBearingNoise<double>& noise) {
  std::printf("noise model fitted on %s:\n", name.c_str());
  std::printf("  range sigma  %.4f + %.4f r m (at 1 m %.3f, at 4 m %.3f), bias %+.4f m\n", noise.range_sigma_at_zero,
              noise.range_sigma_per_metre, noise.rangeSigma(1.0), noise.rangeSigma(4.0), noise.range_bias);
  std::printf("  bearing sigma %.3f deg per sighting + %.3f deg common to a frame, bias %+.3f deg\n",
              noise.bearing_sigma * kDegrees, noise.bearing_common_sigma * kDegrees, noise.bearing_bias * kDegrees);
}

struct Row {
  std::string dataset;
  comap::io::MrclamSplit split;
  comap::PoseSolver solver;
  comap::io::MrclamEvaluation evaluation;
};

void printCsv(const std::vector<Row>& rows) {
  std::printf("dataset,split,solver,snapshots,localized,pos_median_m,pos_p90_m,heading_median_deg,coverage95,map_mapped,"
              "map_unknown,map_mean_m,robot1_map_mean_m\n");
  for (const Row& row : rows) {
    const auto& e = row.evaluation;
    std::printf("%s,%s,%s,%d,%d,%.4f,%.4f,%.3f,%.4f,%zu,%d,%.4f,%.4f\n", row.dataset.c_str(), splitName(row.split),
                comap::toString(row.solver), e.snapshots, e.localized, e.position_median, e.position_p90,
                e.heading_median * kDegrees, e.coverage95, e.map.landmarks.size(), e.map.unknown,
                e.map.mean_error, e.robot1_map.mean_error);
  }
}

void printTable(const std::vector<Row>& rows) {
  std::printf("%-10s %-5s %-8s %9s %9s %9s %8s %8s %9s %8s %10s %8s %9s\n", "dataset", "split", "solver", "snapshots",
              "2+ known", "localized", "pos med", "pos p90", "head med", "in 95%", "mapped", "map err", "robot 1");
  for (const Row& row : rows) {
    const auto& e = row.evaluation;
    char mapped[32];
    std::snprintf(mapped, sizeof mapped, "%zu / %d", e.map.landmarks.size(), e.map.unknown);
    std::printf("%-10s %-5s %-8s %9d %9d %9d %7.3fm %7.3fm %7.2fdeg %7.1f%% %10s %7.3fm %8.3fm\n", row.dataset.c_str(),
                splitName(row.split), comap::toString(row.solver), e.snapshots, e.with_two_known, e.localized,
                e.position_median, e.position_p90, e.heading_median * kDegrees, 100.0 * e.coverage95,
                mapped, e.map.mean_error, e.robot1_map.mean_error);
  }
  if (!rows.empty()) {
    std::printf("robot-to-robot sightings in the snapshots: %d, %d of them tied to the seen robot's snapshot (used by "
                "the joint solver only); measurements of barcodes without a subject: %d\n",
                rows.front().evaluation.robot_sightings, rows.front().evaluation.tied_sightings,
                rows.front().evaluation.unknown_barcodes);
  }
}

/// The fused map's picture: landmarks with their ids, the unknown ones joined to their survey and
/// their errors magnified beside the map, the localized snapshots coloured by robot and joined to
/// their groundtruth poses; the snapshots' 95 % ellipses with @p ellipses only.
comap::Result<std::string> mapSvg(const comap::io::MrclamDataset& dataset, const Row& row, bool ellipses) {
  const comap::SharedMap<double>& map = row.evaluation.shared_map;
  comap::io::MapSvgScene<double> scene;
  for (const auto& landmark : dataset.landmarks) {
    if (!comap::io::isKnownInSplit(landmark.subject, row.split)) {
      scene.true_unknown.push_back({static_cast<comap::LandmarkId>(landmark.subject), {landmark.x, landmark.y}});
    }
  }
  // The map holds one robot per snapshot, named robotK@TIME; evaluation.poses the localized ones
  // in the same order, with their groundtruth.
  const auto& poses = row.evaluation.poses;
  std::size_t next = 0;
  for (const auto& robot : map.robots()) {
    scene.robot_groups.push_back(robot.name.substr(0, robot.name.find('@')));
    if (!robot.estimate || next >= poses.size()) continue;
    const auto& pose = poses[next++];
    if (pose.estimate.translation() == robot.estimate->T_map_robot.translation()) {
      scene.true_robots.push_back({robot.name, pose.truth});
    }
  }
  comap::io::MapSvgOptions options;
  char error[32];
  std::snprintf(error, sizeof error, "%.1f cm", 100.0 * row.evaluation.map.mean_error);
  options.title = "MR.CLAM " + datasetName(dataset.folder) + ", split " + splitName(row.split) + ", " +
                  comap::toString(row.solver) + ": mean map error " + error;
  options.ellipses = ellipses;
  options.robot_scale = 0.4;  // hundreds of snapshots
  options.plot_size_px = 800.0;
  return comap::io::mapSvgString(map, scene, options);
}

struct TrackRow {
  std::string dataset;
  comap::io::MrclamSplit split;
  comap::io::MrclamTrackScore score;
};

/// A number, or nothing for a robot left unscored (no groundtruth) or a value that does not exist.
std::string field(bool scored, double value, const char* format) {
  if (!scored || !std::isfinite(value)) return "";
  char text[32];
  std::snprintf(text, sizeof text, format, value);
  return text;
}

void printTrackCsv(const std::vector<TrackRow>& rows) {
  std::printf("dataset,split,method,robots,samples,localized_fraction,pos_rmse_m,pos_median_m,pos_p90_m,heading_median_deg,"
              "coverage95,map_mapped,map_unknown,map_mean_m\n");
  for (const TrackRow& row : rows) {
    const auto& s = row.score;
    std::printf("%s,%s,%s,%d,%d,%s,%s,%s,%s,%s,%s,%d,%d,%s\n", row.dataset.c_str(), splitName(row.split), s.method.c_str(),
                s.robots, s.samples, field(s.scored, s.localized_fraction, "%.4f").c_str(),
                field(s.scored, s.pos_rmse, "%.4f").c_str(), field(s.scored, s.pos_median, "%.4f").c_str(),
                field(s.scored, s.pos_p90, "%.4f").c_str(), field(s.scored, s.heading_median_deg, "%.3f").c_str(),
                field(s.scored, s.coverage95, "%.4f").c_str(), s.map_mapped, s.map_unknown,
                field(true, s.map_mean, "%.4f").c_str());
  }
}

void printTrackTable(const std::vector<TrackRow>& rows) {
  std::printf("%-10s %-5s %-6s %6s %8s %9s %10s %8s %8s %8s %9s %7s %8s %8s\n", "dataset", "split", "method", "robots",
              "samples", "localized", "before fix", "pos rmse", "pos med", "pos p90", "head med", "in 95%", "mapped",
              "map err");
  for (const TrackRow& row : rows) {
    const auto& s = row.score;
    char mapped[32];
    std::snprintf(mapped, sizeof mapped, "%d / %d", s.map_mapped, s.map_unknown);
    if (!s.scored) {
      std::printf("%-10s %-5s %-6s %6d %8s %9s %10s %8s %8s %8s %9s %7s %8s %7.3fm\n", row.dataset.c_str(), splitName(row.split),
                  s.method.c_str(), s.robots, "unscored", "-", "-", "-", "-", "-", "-", "-", mapped, s.map_mean);
      continue;
    }
    std::printf("%-10s %-5s %-6s %6d %8d %8.1f%% %9.1f%% %7.3fm %7.3fm %7.3fm %6.2fdeg %6.1f%% %8s ", row.dataset.c_str(),
                splitName(row.split), s.method.c_str(), s.robots, s.samples, 100.0 * s.localized_fraction,
                100.0 * s.before_fix_fraction, s.pos_rmse, s.pos_median, s.pos_p90, s.heading_median_deg, 100.0 * s.coverage95,
                mapped);
    if (std::isfinite(s.map_mean)) {
      std::printf("%7.3fm\n", s.map_mean);
    } else {
      std::printf("%8s\n", "-");
    }
  }
}

/// The tracked run's picture: every robot's estimated trajectory (at the 10 Hz grid) and its
/// groundtruth over the map of known, mapped and surveyed unknown landmarks.
comap::Result<std::string> trackSvg(const comap::io::MrclamDataset& dataset, const comap::io::MrclamTracking& tracking,
                                    comap::io::MrclamSplit split) {
  comap::io::TrajectorySvgScene scene;
  for (const auto& landmark : dataset.landmarks) {
    const comap::Vector2<double> p(landmark.x, landmark.y);
    auto& list = comap::io::isKnownInSplit(landmark.subject, split) ? scene.known : scene.true_unknown;
    list.emplace_back(static_cast<comap::LandmarkId>(landmark.subject), p);
  }
  for (const auto& landmark : tracking.solution.landmarks) {
    if (landmark.determined) scene.mapped.emplace_back(landmark.id, landmark.p_map);
  }
  const double gap = std::nan("");
  for (std::size_t r = 0; r < dataset.robots.size(); ++r) {
    comap::io::TrajectorySvgRobot robot;
    robot.name = "robot " + std::to_string(dataset.robots[r].subject);
    const auto& trajectory = tracking.solution.robots[r];
    const auto& odometry = tracking.problem.problem.robots[r].odometry;
    const auto& groundtruth = dataset.robots[r].groundtruth;
    if (trajectory.keyframes.empty()) continue;
    const double begin = trajectory.keyframes.front().time, end = trajectory.keyframes.back().time;
    for (double t = std::ceil(begin * 10.0) / 10.0; t <= end; t += 0.1) {
      const auto pose = comap::poseAt(trajectory, odometry, t);
      robot.estimated.push_back(pose ? pose->T_map_robot.translation() : comap::Vector2<double>(gap, gap));
      const auto truth = comap::io::interpolateGroundtruth(groundtruth, t);
      robot.truth.push_back(truth ? truth->translation() : comap::Vector2<double>(gap, gap));
    }
    scene.robots.push_back(std::move(robot));
  }
  comap::io::TrajectorySvgOptions options;
  char error[48];
  std::snprintf(error, sizeof error, "median %.1f cm", 100.0 * tracking.scores.front().pos_median);
  options.title = "MR.CLAM " + datasetName(dataset.folder) + ", split " + splitName(split) + ", whole run, batch: " +
                  (tracking.scores.front().scored ? std::string(error) : std::string("unscored"));
  return comap::io::trajectorySvgString(scene, options);
}

/// Write @p outputs all or nothing and say on stderr what was written. @return whether all were
bool writeAll(const std::vector<comap::io::OutputFile>& outputs) {
  const comap::io::OutputReport report = comap::io::writeOutputs(outputs);
  complain(comap::io::describe(report));
  return report.ok();
}

}  // namespace

int main(int argc, char** argv) try {
  tools::CommandLine command_line("comap-mrclam", kHelp);
  Arguments arguments;
  if (const auto stop = parseArguments(argc, argv, command_line, arguments)) return *stop;
  // Every dataset is read before anything is printed or written.
  std::vector<comap::io::MrclamDataset> datasets;
  for (const auto& folder : arguments.datasets) {
    auto dataset = comap::io::readMrclamDataset(folder);
    if (!dataset) {
      complain(comap::io::toString(dataset.error()));
      return kExitBadInput;
    }
    datasets.push_back(std::move(*dataset));
  }

  if (arguments.calibrate) {
    const auto& dataset = datasets.front();
    const auto residuals = comap::io::mrclamResiduals(dataset, comap::io::mrclamAllSnapshots(dataset), [](int) { return true; });
    const auto noise = comap::fitRangeBearingNoise(residuals);
    const auto bins = comap::rangeNoiseBins(residuals);
    if (!noise || !bins) {
      complain("cannot fit a noise model on " + dataset.folder + ": " + comap::toString(noise ? bins.error() : noise.error()));
      return kExitBadInput;
    }
    if (!arguments.svg.empty()) {
      comap::io::NoisePlotOptions options;
      options.title = "Range noise, " + datasetName(dataset.folder) + " (" + std::to_string(residuals.size()) + " sightings)";
      auto svg = comap::io::noiseFitSvgString(residuals, *bins, *noise, options);
      if (!svg) {
        complain("cannot draw the noise plot: " + std::string(comap::toString(svg.error())) + "; nothing written");
        return kExitCannotWrite;
      }
      if (!writeAll({{arguments.svg, std::move(*svg)}})) return kExitCannotWrite;
    }
    if (arguments.svg == "-") return kExitOk;  // standard output carries the plot alone
    printNoise(datasetName(dataset.folder), *noise);
    std::printf("  %zu sightings; range bins (true range, count, median error, robust sigma):\n", residuals.size());
    for (const auto& bin : *bins) std::printf("    %5.2f m %5d %+.4f m %.4f m\n", bin.range, bin.count, bin.bias, bin.sigma);
    return kExitOk;
  }

  std::optional<comap::RangeBearingNoise<double>> shared_noise;
  if (!arguments.noise_from.empty()) {
    const auto source = comap::io::readMrclamDataset(arguments.noise_from);
    if (!source) {
      complain(comap::io::toString(source.error()));
      return kExitBadInput;
    }
    const auto noise = comap::io::calibrateMrclamNoise(*source);
    if (!noise) {
      complain("cannot fit a noise model on " + arguments.noise_from + ": " + comap::toString(noise.error()));
      return kExitBadInput;
    }
    shared_noise = *noise;
  }

  if (arguments.track) {
    std::optional<comap::io::MrclamDataset> calibration;
    if (!arguments.noise_from.empty()) {
      auto source = comap::io::readMrclamDataset(arguments.noise_from);
      if (!source) {
        complain(comap::io::toString(source.error()));
        return kExitBadInput;
      }
      calibration = std::move(*source);
    }
    std::vector<TrackRow> rows;
    std::optional<comap::io::MrclamTracking> first;
    for (const auto& dataset : datasets) {
      for (const auto split : arguments.splits) {
        const auto options =
            comap::io::calibratedMrclamTrackOptions(calibration ? *calibration : dataset, split, !arguments.commands_as_logged);
        if (!options) {
          complain(comap::io::toString(options.error()) + (calibration ? "" : " (a dataset without groundtruth needs --noise-from)"));
          return kExitBadInput;
        }
        if (!options->command_responses.empty()) {
          std::string responses;
          for (std::size_t r = 0; r < options->command_responses.size(); ++r) {
            const comap::CommandResponse& c = options->command_responses[r];
            char text[96];
            if (c.delay == 0.0 && c.v_scale == 1.0 && c.w_scale == 1.0) {
              std::snprintf(text, sizeof text, "%srobot %zu as logged", r > 0 ? "; " : "", r + 1);
            } else {
              std::snprintf(text, sizeof text, "%srobot %zu %.3f s, v x%.3f, w x%.3f", r > 0 ? "; " : "", r + 1, c.delay, c.v_scale,
                            c.w_scale);
            }
            responses += text;
          }
          std::fprintf(stderr, "commands carried out (split %s): %s\n", splitName(split), responses.c_str());
        }
        comap::io::MrclamTrackOptions track_options = *options;
        track_options.online = arguments.online;
        track_options.online_lag = arguments.lag;
        track_options.online_bias_memory = arguments.bias_memory;
        auto tracking = comap::io::trackMrclam(dataset, track_options);
        if (!tracking) {
          complain(comap::io::toString(tracking.error()));
          return kExitBadInput;
        }
        for (const auto& score : tracking->scores) rows.push_back({datasetName(dataset.folder), split, score});
        if (arguments.online) {
          const auto& cost = tracking->online;
          const auto& held = cost.statistics;
          std::fprintf(stderr,
                       "online %s split %s: %ld updates, per update median %.1f us, p99 %.1f us, max %.1f us; "
                       "frames and sightings (%ld) median %.1f us, p99 %.1f us; held at the end: %zu keyframes, "
                       "%zu prior variables, %zu landmarks, %zu odometry increments (%.0f KiB), %ld marginalizations\n",
                       datasetName(dataset.folder).c_str(), splitName(split), cost.updates,
                       cost.median_us, cost.p99_us, cost.max_us, cost.frame_updates, cost.frame_median_us, cost.frame_p99_us,
                       held.window_keyframes, held.prior_variables, held.landmarks, held.odometry_held, double(held.bytes) / 1024.0,
                       held.marginalizations);
        }
        if (arguments.causal > 0) {
          const auto compared = comap::io::compareMrclamCausal(dataset, track_options, arguments.causal);
          if (!compared) {
            complain(comap::io::toString(compared.error()));
            return kExitBadInput;
          }
          std::fprintf(stderr,
                       "causal %s split %s: %d times, %d samples: median online %.4f m, batch on the data up to each "
                       "time %.4f m, batch %.4f m (online %.2fx, causal %.2fx the batch)\n",
                       datasetName(dataset.folder).c_str(), splitName(split), compared->times, compared->samples,
                       compared->online_median, compared->causal_median, compared->batch_median,
                       compared->online_median / compared->batch_median, compared->causal_median / compared->batch_median);
        }
        if (!first) first = std::move(*tracking);
      }
    }
    if (!arguments.svg.empty()) {
      auto svg = trackSvg(datasets.front(), *first, arguments.splits.front());
      if (!svg) {
        complain("cannot draw the trajectories: " + std::string(comap::toString(svg.error())) + "; nothing written");
        return kExitCannotWrite;
      }
      if (!writeAll({{arguments.svg, std::move(*svg)}})) return kExitCannotWrite;
      if (arguments.svg == "-") return kExitOk;
    }
    if (arguments.format == "csv") {
      printTrackCsv(rows);
    } else {
      printTrackTable(rows);
    }
    return kExitOk;
  }

  std::vector<Row> rows;
  for (const auto& dataset : datasets) {
    for (const auto split : arguments.splits) {
      comap::io::MrclamEvaluationOptions options;
      options.split = split;
      if (shared_noise) {
        options.noise = *shared_noise;
      } else {
        const auto noise = comap::io::calibrateMrclamNoise(
            dataset, [split](int subject) { return comap::io::isKnownInSplit(subject, split); });
        if (!noise) {
          complain("cannot fit a noise model on the known landmarks of " + dataset.folder + ": " +
                   comap::toString(noise.error()));
          return kExitBadInput;
        }
        options.noise = *noise;
      }
      for (const auto solver : arguments.solvers) {
        options.map.solver = solver;
        rows.push_back({datasetName(dataset.folder), split, solver, comap::io::evaluateMrclam(dataset, options)});
      }
    }
  }

  // Files first, built whole: a failure leaves nothing half-written and prints no table.
  std::vector<comap::io::OutputFile> outputs;
  if (!arguments.svg.empty()) {
    auto svg = mapSvg(datasets.front(), rows.front(), arguments.ellipses);
    if (!svg) {
      complain("cannot draw the map: " + std::string(comap::toString(svg.error())) + "; nothing written");
      return kExitCannotWrite;
    }
    outputs.push_back({arguments.svg, std::move(*svg)});
  }
  if (!arguments.map_csv.empty()) outputs.push_back({arguments.map_csv, comap::io::mapCsvString(rows.front().evaluation.shared_map)});
  if (!outputs.empty() && !writeAll(outputs)) return kExitCannotWrite;
  if (arguments.svg == "-" || arguments.map_csv == "-") return kExitOk;  // standard output carries that file alone
  if (arguments.format == "csv") {
    printCsv(rows);
  } else {
    if (shared_noise) printNoise(datasetName(arguments.noise_from), *shared_noise);
    printTable(rows);
  }
  return kExitOk;
} catch (const std::exception& error) {  // CLI11 or the standard library, never comap
  std::fprintf(stderr, "%s: internal error: %s\n", "comap-mrclam", error.what());
  return tools::kExitBadInput;
}

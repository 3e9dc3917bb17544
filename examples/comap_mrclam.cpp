// comap-mrclam: comap on the real robots of the UTIAS MR.CLAM dataset. Each still moment of a
// robot that saw 3+ landmarks is a snapshot; the robot is localized from the landmarks the split
// calls known, the others are mapped and fused over all snapshots, and everything is scored
// against the Vicon groundtruth. --calibrate fits the range-bearing noise model instead.
#include "command_line.hpp"

#include <comap/core/angles.hpp>
#include <comap/io/file_output.hpp>
#include <comap/io/map_csv.hpp>
#include <comap/io/mrclam.hpp>
#include <comap/io/mrclam_evaluation.hpp>
#include <comap/io/svg_map.hpp>
#include <comap/io/svg_noise_plot.hpp>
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
  if (const auto stop = command_line.parse(argc, argv)) return stop;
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
  const bool one_run = arguments.datasets.size() == 1 && arguments.splits.size() == 1 && arguments.solvers.size() == 1;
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

// comap-tags: map a room from the robots' camera images of AprilTags. Reads the camera's ROS
// camera_info YAML, the known tags and per robot one or more images, detects the tags with
// libapriltag, turns each into an oriented observation (adapters/apriltag.hpp), localizes every
// robot, places and fuses the unknown tags, and writes the map CSV and, on request, its SVG:
// comap-map's solvers, outputs and exit statuses, from pixels.
#include "camera_image.hpp"
#include "camera_info.hpp"
#include "map_report.hpp"

#include <comap/adapters/apriltag.hpp>
#include <comap/adapters/apriltag_detector.hpp>
#include <comap/core/angles.hpp>
#include <comap/core/fit_test.hpp>
#include <comap/io/known_landmarks_csv.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace {

const char* const kHelp = R"(Usage: comap-tags --camera FILE --size METRES --known FILE
                  --robot NAME=IMAGE[@PAN] [--robot NAME=IMAGE[@PAN] ...]
                  [--family NAME] [--mount X,Y,Z[,PITCH]] [--pixel-sigma PX] [--id-offset N]
                  [--solver auto|joint|ml|closed|pairwise|robust] [--joint] [--out FILE]
                  [--svg FILE] [--with-std] [--precision N]

Detect the AprilTags in each robot's images, localize each robot from the known tags it saw
(one known tag with its yaw is enough), place the unknown tags it saw in the map, fuse the
robots' placements, and print the shared map as CSV, as comap-map does.

Options:
  --camera FILE         the camera's intrinsics: a ROS camera_info YAML (image_width,
                        image_height, camera_matrix, distortion_model plumb_bob or none,
                        distortion_coefficients), as camera calibration tools write it
  --size METRES         the tags' size: the side of the square whose corners the detector
                        finds (tag36h11: the black border's outer edge; see libapriltag for
                        the other families); required, every tag the same size
  --known FILE          known tags, map frame: CSV id,x,y[,yaw] (yaw [rad]: the direction of
                        the tag's outward normal, e.g. a tag on a wall facing +x has yaw 0;
                        '-' or left out: a point); ids are comap ids (see --id-offset)
  --robot NAME=IMAGE[@PAN]
                        one raw (unrectified) image a robot took: binary PNM (P5 grey, P6
                        colour), JPEG or PNG, colour made grey; give --robot again with the
                        same NAME for more images from the same spot. PAN [rad]: the camera
                        turned by PAN from its mount,
                        counter-clockwise, about the z axis through the robot's origin (the
                        mount's X, Y turn with it; a NAO's head yaw); 0 if left out; a file
                        name with '@' in it needs '@0'. The same file and pan twice is refused
  --family NAME         tag family (default tag36h11): tag36h11, tag25h9, tag16h5,
                        tagStandard41h12, tagStandard52h13, tagCircle21h7, tagCircle49h12,
                        tagCustom48h12
  --mount X,Y,Z[,PITCH] the camera in the robot frame (x forward, y left, z up) [m], and its
                        pitch [rad, down positive]; default 0,0,0,0: at the robot's origin,
                        looking along its x axis
  --pixel-sigma PX      each corner coordinate's standard deviation (default 0.14 px, measured
                        on sharp renders: a real camera's blur and noise need more; measure)
  --id-offset N         the comap id is the tag's id + N (default 0; comap's id 0 means "no
                        mark", so a tag 0 needs N > 0); --known and the map CSV use comap ids
  --solver NAME, --joint, --out FILE, --svg FILE, --with-std, --precision N
                        as comap-map (see comap-map --help)
  -h, --help            print this help and exit
Options that take a value also accept --option=VALUE.

One camera_info and one mount serve every robot. Each image must have camera_info's size (K
and D are used; R, P, binning and ROI are not). A tag seen in several images of one robot is
fused (information-weighted, its yaw too, the images' errors taken as independent); views that
disagree beyond chi-square's 0.999 quantile are left out with a warning (a wrong pan?), and so
is an id twice in one image. A detection too small, too oblique or of a tag on the floor is
left out with a note; a tag whose yaw the image cannot tell (the planar ambiguity of a small
or distant tag) is used as a point.

Output, messages and exit status as comap-map: the map CSV (Type,ID,X,Y,Orientation; a
tag's Orientation is its yaw), notes on standard error ("FILE: ..."), exit 0 every robot
localized, 1 not every robot, 2 bad command line or input (an unreadable, truncated or damaged
image, bad intrinsics, an unknown family: "FILE: message"; nothing written), 3 an output not
written.
)";

struct ImageArgument {
  std::string robot;
  std::string file;
  double pan = 0.0;
};

struct Arguments {
  std::string camera_file;
  std::string known_file;
  std::vector<ImageArgument> images;
  comap::AprilTagFamily family = comap::AprilTagFamily::kTag36h11;
  double tag_size = 0.0;
  Eigen::Vector4d mount = Eigen::Vector4d::Zero();  // x, y, z, pitch
  double pixel_sigma = comap::TagObservationOptions{}.pixel_sigma;
  comap::LandmarkId id_offset = 0;
  comap::PoseSolver solver = comap::PoseSolver::kAuto;
  tools::MapOutputs outputs;
};

std::optional<int> parseArguments(int argc, char** argv, tools::CommandLine& command_line, Arguments& arguments) {
  CLI::App& app = command_line.app();
  std::vector<std::string> camera, known, robots;
  std::string family, size, mount, pixel_sigma, id_offset, solver, precision;
  bool joint = false;
  app.add_option("--camera", camera);
  app.add_option("--known", known);
  app.add_option("--robot", robots);
  app.add_option("--family", family);
  app.add_option("--size", size);
  app.add_option("--mount", mount);
  app.add_option("--pixel-sigma", pixel_sigma);
  app.add_option("--id-offset", id_offset);
  app.add_option("--solver", solver);
  app.add_flag("--joint", joint);
  app.add_option("--out", arguments.outputs.out_file);
  app.add_option("--svg", arguments.outputs.svg_file);
  app.add_flag("--with-std", arguments.outputs.csv.with_std);
  app.add_option("--precision", precision);
  if (const auto stop = command_line.parse(argc, argv)) return stop;
  if (camera.size() > 1) return command_line.fail("option '--camera' given twice");
  if (known.size() > 1) return command_line.fail("option '--known' given twice");
  if (camera.empty()) return command_line.fail("missing '--camera FILE'");
  if (known.empty()) return command_line.fail("missing '--known FILE'");
  arguments.camera_file = camera.front();
  arguments.known_file = known.front();
  if (app.count("--size") == 0) return command_line.fail("missing '--size METRES'");
  const auto tag_size = tools::finiteNumber(size);
  if (!tag_size || !(*tag_size > 0.0)) return command_line.fail("'--size " + size + "': expected a size > 0 in metres");
  if (*tag_size > 10.0) return command_line.fail("'--size " + size + "': a tag over 10 m? comap takes metres (0.16, not 160)");
  arguments.tag_size = *tag_size;
  if (!family.empty()) {
    const auto named = comap::aprilTagFamilyNamed(family);
    if (!named) return command_line.fail("unknown tag family '" + family + "' (expected " + comap::aprilTagFamilyNames() + ")");
    arguments.family = *named;
  }
  if (!mount.empty()) {
    std::vector<double> values;
    std::size_t start = 0;
    for (std::size_t comma = 0; comma != std::string::npos; start = comma + 1) {
      comma = mount.find(',', start);
      const auto value = tools::finiteNumber(mount.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
      if (!value) return command_line.fail("'--mount " + mount + "': expected X,Y,Z or X,Y,Z,PITCH (metres, radians)");
      values.push_back(*value);
    }
    if (values.size() != 3 && values.size() != 4) return command_line.fail("'--mount " + mount + "': expected 3 or 4 numbers");
    if (values.size() == 4 && !(std::abs(values[3]) < comap::pi<double> / 2.0)) {
      return command_line.fail("'--mount " + mount + "': the pitch must be within (-pi/2, pi/2) rad (given in degrees?)");
    }
    for (std::size_t k = 0; k < values.size(); ++k) arguments.mount(static_cast<Eigen::Index>(k)) = values[k];
  }
  if (!pixel_sigma.empty()) {
    const auto sigma = tools::finiteNumber(pixel_sigma);
    if (!sigma || !(*sigma > 0.0)) return command_line.fail("'--pixel-sigma " + pixel_sigma + "': expected a number > 0 [px]");
    arguments.pixel_sigma = *sigma;
  }
  if (!id_offset.empty()) {
    const auto offset = tools::finiteNumber(id_offset);
    if (!offset || *offset < 0.0 || *offset != std::floor(*offset) || *offset > 1e9) {
      return command_line.fail("'--id-offset " + id_offset + "': expected a whole number >= 0");
    }
    arguments.id_offset = static_cast<comap::LandmarkId>(*offset);
  }
  for (const std::string& value : robots) {
    const std::size_t equals = value.find('=');
    if (equals == std::string::npos || equals == 0 || equals + 1 == value.size()) {
      return command_line.fail("'--robot " + value + "': expected NAME=IMAGE[@PAN]");
    }
    ImageArgument image{value.substr(0, equals), value.substr(equals + 1)};
    if (const std::size_t at = image.file.rfind('@'); at != std::string::npos) {
      const auto pan = tools::finiteNumber(image.file.substr(at + 1));
      if (!pan || at == 0) return command_line.fail("'--robot " + value + "': expected NAME=IMAGE@PAN, PAN in radians");
      if (!(std::abs(*pan) <= comap::pi<double>)) {
        return command_line.fail("'--robot " + value + "': PAN must be within [-pi, pi] rad (given in degrees?)");
      }
      image.pan = *pan;
      image.file = image.file.substr(0, at);
    }
    arguments.images.push_back(image);
  }
  if (arguments.images.empty()) return command_line.fail("missing '--robot NAME=IMAGE'");
  if (const auto stop = tools::parseSolverAndPrecision(command_line, solver, joint, app.count("--precision") > 0 ? &precision : nullptr,
                                                         arguments.solver, arguments.outputs.csv.precision)) {
    return stop;
  }
  const tools::MapOutputs& outputs = arguments.outputs;
  if ((app.count("--out") > 0 && outputs.out_file.empty()) || (app.count("--svg") > 0 && outputs.svg_file.empty())) {
    return command_line.fail(std::string("option '") + (outputs.out_file.empty() && app.count("--out") > 0 ? "--out" : "--svg") +
                             "' needs a non-empty value");
  }
  if (!outputs.out_file.empty() && outputs.out_file == outputs.svg_file) return command_line.fail("'--out' and '--svg' name the same file");
  if (outputs.svg_file == "-" && (outputs.out_file.empty() || outputs.out_file == "-")) {
    return command_line.fail("'--svg -' and the map CSV would both go to standard output: give '--out FILE'");
  }
  return std::nullopt;
}

/// The camera's optical frame in the robot's for @p mount (x, y, z, pitch) turned by @p pan about z.
Eigen::Isometry3d cameraPose(const Eigen::Vector4d& mount, double pan) {
  Eigen::Isometry3d T_robot_camera = Eigen::Isometry3d::Identity();
  T_robot_camera.linear() = Eigen::AngleAxisd(pan, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                            Eigen::AngleAxisd(mount(3), Eigen::Vector3d::UnitY()).toRotationMatrix() *
                            comap::TagObservationOptions::forwardLookingCamera().linear();
  T_robot_camera.translation() = Eigen::AngleAxisd(pan, Eigen::Vector3d::UnitZ()) * mount.head<3>();
  return T_robot_camera;
}

/// One view of a tag: what an image gave, and which image.
struct TagView {
  comap::Observation<double> observation;
  std::string file;
};

/// @brief One robot's views of one tag fused: the points by their information, the yaws (of the
/// views that have one) by theirs, around the first; the views' noises taken as independent.
/// @param chi_square set to sum_i r_i^T S_i^-1 r_i of the views about the fused value (points,
/// and yaws of oriented views), @param dof to its degrees of freedom (0 for one view)
comap::Observation<double> fuseViews(const std::vector<TagView>& views, double& chi_square, int& dof) {
  chi_square = 0.0;
  dof = 0;
  if (views.size() == 1) return views.front().observation;
  Eigen::Matrix2d information = Eigen::Matrix2d::Zero();
  Eigen::Vector2d weighted = Eigen::Vector2d::Zero();
  double yaw_information = 0.0, yaw_weighted = 0.0, reference = 0.0;
  int oriented = 0;
  for (const auto& view : views) {
    const comap::Observation<double>& o = view.observation;
    const Eigen::Matrix2d view_information = o.covariance.inverse();
    information += view_information;
    weighted += view_information * o.p_robot;
    if (!o.oriented) continue;
    if (oriented++ == 0) reference = o.yaw;
    yaw_information += 1.0 / o.yaw_variance;
    yaw_weighted += comap::wrapAngle(o.yaw - reference) / o.yaw_variance;
  }
  const Eigen::Matrix2d covariance = information.inverse();
  const Eigen::Vector2d p = covariance * weighted;
  auto fused = comap::Observation<double>::fromPoint(views.front().observation.id, p, 0.5 * (covariance + covariance.transpose()));
  const double yaw = comap::wrapAngle(reference + yaw_weighted / yaw_information);
  if (oriented > 0) fused = fused.withYaw(yaw, 1.0 / yaw_information);
  for (const auto& view : views) {
    const comap::Observation<double>& o = view.observation;
    const Eigen::Vector2d r = o.p_robot - p;
    chi_square += r.dot(o.covariance.ldlt().solve(r));
    if (o.oriented) chi_square += std::pow(comap::wrapAngle(o.yaw - yaw), 2) / o.yaw_variance;
  }
  dof = 2 * (int(views.size()) - 1) + std::max(0, oriented - 1);
  return fused;
}

/// Why observeAprilTag() refused a detection, in a tag's terms.
std::string refusal(comap::Error error, int tag_id) {
  switch (error) {
    case comap::Error::kTooSmall: return "too small in the image (an edge under 10 px)";
    case comap::Error::kTooOblique: return "seen too far off its normal (over 70 deg)";
    case comap::Error::kDegenerateGeometry: return "its corners give no pose, or its normal is near vertical (a tag on the floor has no yaw)";
    case comap::Error::kNoConvergence: return "its corners do not undistort, or its pose did not converge";
    case comap::Error::kInvalidId:
      return "tag " + std::to_string(tag_id) + " would be comap id 0, which means \"no mark\": give --id-offset N > 0";
    default: return comap::toString(error);
  }
}

}  // namespace

int main(int argc, char** argv) try {
  tools::CommandLine command_line("comap-tags", kHelp);
  Arguments arguments;
  if (const auto stop = parseArguments(argc, argv, command_line, arguments)) return *stop;

  tools::CameraInfo camera;
  try {
    camera = tools::readCameraInfo(arguments.camera_file);
  } catch (const tools::CameraInfoError& error) {
    std::fprintf(stderr, "%s\n", error.text.c_str());
    return tools::kExitBadInput;
  }
  if (const comap::Status valid = comap::checkCamera(camera.camera); !valid) {
    command_line.say(arguments.camera_file + ": " + comap::toString(valid.error()));
    return tools::kExitBadInput;
  }
  const auto known = comap::io::readKnownLandmarksCsvFile<double>(arguments.known_file);
  if (!known) {
    std::fprintf(stderr, "%s\n", comap::io::toString(known.error()).c_str());
    return tools::kExitBadInput;
  }
  comap::SharedMap<double> map;
  if (!tools::addKnownLandmarks(command_line, map, *known, arguments.known_file)) return tools::kExitBadInput;

  // Every image is read and checked before any is used: a bad one stops the run, nothing written.
  std::vector<tools::GrayImage> images;
  for (std::size_t k = 0; k < arguments.images.size(); ++k) {
    const ImageArgument& argument = arguments.images[k];
    for (std::size_t earlier = 0; earlier < k; ++earlier) {
      const ImageArgument& other = arguments.images[earlier];
      if (other.file == argument.file && other.pan == argument.pan) {
        command_line.say(argument.file + ": given twice with pan " + std::to_string(argument.pan) +
                         " (one picture is one measurement: its errors would count twice)");
        return tools::kExitBadInput;
      }
    }
    tools::ImageRead read = tools::readGrayImage(argument.file, camera.width, camera.height);
    if (!read.error.empty()) {
      std::string why = read.error;
      if (const std::size_t at = why.find("the camera is calibrated"); at != std::string::npos) {
        why.replace(at, std::string("the camera").size(), arguments.camera_file);
      }
      std::fprintf(stderr, "%s: %s\n", argument.file.c_str(), why.c_str());
      return tools::kExitBadInput;
    }
    images.push_back(std::move(read.image));
  }

  const comap::AprilTagDetector detector(arguments.family);
  comap::TagObservationOptions options;
  options.tag_size = arguments.tag_size;
  options.pixel_sigma = arguments.pixel_sigma;
  // Robots in the order first named; per robot, per comap id, its views.
  std::vector<std::string> robot_names;
  std::map<std::string, std::map<comap::LandmarkId, std::vector<TagView>>> views;
  std::map<std::string, std::string> sources;
  for (std::size_t k = 0; k < images.size(); ++k) {
    const ImageArgument& argument = arguments.images[k];
    if (views.find(argument.robot) == views.end()) robot_names.push_back(argument.robot);
    auto& robot_views = views[argument.robot];
    std::string& source = sources[argument.robot];
    source += (source.empty() ? "" : ", ") + argument.file;
    options.T_robot_camera = cameraPose(arguments.mount, argument.pan);
    const std::vector<apriltag_detection_t> detections =
        detector.detect(images[k].pixels.data(), images[k].width, images[k].height, images[k].width);
    std::map<int, int> in_image;  // tag id -> detections of it in this image
    for (const apriltag_detection_t& detection : detections) ++in_image[detection.id];
    int used = 0;
    for (const apriltag_detection_t& detection : detections) {
      const std::string tag = "tag " + std::to_string(detection.id);
      int& count = in_image[detection.id];
      if (count == -1) continue;  // a repeated id, said below once
      if (count > 1) {
        command_line.say("note: " + argument.file + ": " + tag + " is in the image " + std::to_string(count) +
                         " times (two tags with one id, or a misread): left out");
        count = -1;
        continue;
      }
      const auto measurement = comap::observeAprilTag(detection, camera.camera, options, arguments.id_offset);
      if (!measurement) {
        command_line.say("note: " + argument.file + ": " + tag + " left out: " + refusal(measurement.error(), detection.id));
        continue;
      }
      if (measurement->yaw_ambiguous) {
        command_line.say("note: " + argument.file + ": " + tag + ": its yaw is ambiguous (two poses fit its corners), used as a point");
      }
      robot_views[measurement->observation.id].push_back({measurement->observation, argument.file});
      ++used;
    }
    command_line.say(argument.file + " (" + argument.robot + "): " + std::to_string(used) + " tag(s)");
  }
  std::vector<std::string> robot_sources;
  for (const std::string& name : robot_names) {
    std::vector<comap::Observation<double>> observations;
    for (const auto& [id, tag_views] : views[name]) {
      double chi_square = 0.0;
      int dof = 0;
      const comap::Observation<double> fused = fuseViews(tag_views, chi_square, dof);
      // Views that no single tag position explains (a wrong pan, a misread id): none is trusted.
      if (dof > 0 && chi_square > comap::chiSquareQuantile(dof, 0.999)) {
        std::string files;
        for (const auto& view : tag_views) files += (files.empty() ? "" : ", ") + view.file;
        char statistic[32];
        std::snprintf(statistic, sizeof(statistic), "%.1f", chi_square);
        std::string warning = "warning: robot '";
        warning.append(name).append("': comap id ").append(std::to_string(id)).append(": its views in ").append(files);
        warning.append(" disagree (chi-square ").append(statistic).append(" for ").append(std::to_string(dof));
        warning.append(" degrees of freedom; a wrong pan, or two tags with one id?): left out");
        command_line.say(warning);
        continue;
      }
      observations.push_back(fused);
    }
    if (const comap::Status added = map.addRobot(name, observations); !added) {
      command_line.say(sources[name] + ": robot '" + name + "': " + comap::toString(added.error()));
      return tools::kExitBadInput;
    }
    robot_sources.push_back(sources[name]);
  }

  comap::SharedMapOptions<double> solve_options;
  solve_options.solver = arguments.solver;
  map.solve(solve_options);
  command_line.say(tools::solverLine(map.solverUsed(), arguments.solver));
  const bool all_localized = tools::reportRobots(command_line, map, robot_sources);
  arguments.outputs.svg_title = std::string("comap-tags: ") + comap::toString(arguments.family) + ", " +
                                comap::toString(map.solverUsed()) + " solver";
  if (const int written = tools::writeMap(command_line, map, arguments.outputs); written != tools::kExitMapComplete) return written;
  return all_localized ? tools::kExitMapComplete : tools::kExitRobotNotLocalized;
} catch (const std::exception& error) {  // CLI11, yaml-cpp or the standard library, never comap
  std::fprintf(stderr, "%s: internal error: %s\n", "comap-tags", error.what());
  return tools::kExitBadInput;
}

#include <comap/sim/nao_sensor.hpp>

#include <comap/core/angular_size.hpp>
#include <comap/core/naomark.hpp>

#include <doctest/doctest.h>

#include "support/checks.hpp"
#include "support/tolerance.hpp"

#include <random>
#include <string>
#include <vector>

namespace {

template <typename Scalar> comap::sim::SweepSimulationOptions<Scalar> noiseFree() {
  comap::sim::SweepSimulationOptions<Scalar> options;
  options.noise = {Scalar(0), Scalar(0), Scalar(0)};
  return options;
}

}  // namespace

TEST_SUITE("sim/nao_sensor") {
TEST_CASE_TEMPLATE("the camera sits 0.50 m up and 0.0587 m ahead of the neck with the head level", Scalar, float,
                   double) {
  const comap::sim::NaoCamera<Scalar> camera;
  const auto T_robot_camera = comap::sim::cameraInRobot(camera, Scalar(0));
  CHECK(T_robot_camera.translation().x() == doctest::Approx(0.05871).epsilon(1e-6));
  CHECK(T_robot_camera.translation().z() == doctest::Approx(0.50).epsilon(1e-5));
  // Turning the head left by 90 deg swings the camera onto the robot's +y axis.
  const auto turned = comap::sim::cameraInRobot(camera, comap::pi<Scalar> / Scalar(2));
  CHECK(turned.translation().y() == doctest::Approx(0.05871).epsilon(1e-5));
  CHECK(std::abs(turned.translation().x()) < Scalar(1e-6));
}

TEST_CASE_TEMPLATE("noise-free detections chain back to the mark's exact robot-frame position", Scalar, float,
                   double) {
  std::mt19937 rng(42);
  const comap::Pose2<Scalar> T_map_robot{Scalar(0.4), Scalar(-0.3), Scalar(2.0)};
  std::vector<comap::ScenarioMark<Scalar>> marks;
  for (int i = 0; i < 12; ++i) {
    const Scalar angle = Scalar(2.0) + Scalar(0.25) * Scalar(i - 6);  // around the robot's heading
    const Scalar range = Scalar(0.9) + Scalar(0.15) * Scalar(i % 5);
    marks.push_back({100 + i, T_map_robot * comap::Vector2<Scalar>(range * std::cos(angle - Scalar(2.0)),
                                                                    range * std::sin(angle - Scalar(2.0))),
                     Scalar(0.35)});
  }
  const auto options = noiseFree<Scalar>();
  const auto sweeps = comap::sim::simulateSweeps(T_map_robot, marks, options, rng);
  REQUIRE(sweeps.size() == 3);
  REQUIRE(sweeps[0].size() == marks.size());
  const auto T_robot_map = T_map_robot.inverse();
  for (const auto& detection : sweeps[1]) {
    CAPTURE(detection.id);
    const auto distance = comap::distanceFromAngularSize(options.mark_diameter, detection.size_x);
    REQUIRE(distance);
    const comap::Vector3<Scalar> p_robot =
        comap::landmarkInRobot(detection.T_robot_camera, *distance, detection.alpha, detection.beta);
    const auto& mark = marks[static_cast<std::size_t>(detection.id - 100)];
    const comap::Vector2<Scalar> expected = T_robot_map * mark.p_map;
    CHECK(comap::test::near(p_robot.template head<2>(), expected, Scalar(50) * comap::test::Tolerance<Scalar>::kPose));
    CHECK(p_robot.z() == doctest::Approx(0.35).epsilon(1e-3));
    CHECK(std::abs(detection.alpha) <= options.camera.horizontal_fov / Scalar(2));
  }
}

TEST_CASE_TEMPLATE("marks behind the sweep or below the vertical field of view are not detected", Scalar, float,
                   double) {
  std::mt19937 rng(42);
  const comap::Pose2<Scalar> T_map_robot{};
  const std::vector<comap::ScenarioMark<Scalar>> marks = {
      {1, {Scalar(1.5), Scalar(0)}, Scalar(0.35)},     // straight ahead: seen
      {2, {Scalar(-1.5), Scalar(0)}, Scalar(0.35)},    // behind (bearing pi > 90 + 30.5 deg): never
      {3, {Scalar(0.3), Scalar(0)}, Scalar(0.0)},      // at the robot's feet: 59 deg below the axis
      {4, {Scalar(-0.3), Scalar(1.5)}, Scalar(0.35)},  // bearing 101 deg: inside 90 + 30.5 deg
  };
  const auto sweeps = comap::sim::simulateSweeps(T_map_robot, marks, noiseFree<Scalar>(), rng);
  for (const auto& sweep : sweeps) {
    REQUIRE(sweep.size() == 2);
    CHECK(sweep[0].id == 1);
    CHECK(sweep[1].id == 4);
  }
}

TEST_CASE_TEMPLATE("angular noise has the configured standard deviation", Scalar, float, double) {
  std::mt19937 rng(7);
  const comap::Pose2<Scalar> T_map_robot{};
  const std::vector<comap::ScenarioMark<Scalar>> marks = {{1, {Scalar(1.5), Scalar(0.2)}, Scalar(0.35)}};
  comap::sim::SweepSimulationOptions<Scalar> options;
  options.num_sweeps = 4000;
  const auto sweeps = comap::sim::simulateSweeps(T_map_robot, marks, options, rng);
  const auto truth = comap::angularSizeFromDistance(options.mark_diameter,
                                                    comap::Vector3<Scalar>(Scalar(1.5) - Scalar(0.05871), Scalar(0.2),
                                                                           Scalar(0.35) - Scalar(0.5)).norm());
  REQUIRE(truth);
  double sum = 0.0;
  double sum_squares = 0.0;
  for (const auto& sweep : sweeps) {
    REQUIRE(sweep.size() == 1);
    const double error = static_cast<double>(sweep[0].size_x - *truth);
    sum += error;
    sum_squares += error * error;
  }
  const double n = static_cast<double>(sweeps.size());
  const double mean = sum / n;
  const double sigma = std::sqrt(sum_squares / n - mean * mean);
  // The camera tilt moves the camera centre slightly, hence the loose bias bound.
  CHECK(std::abs(mean) < 2e-4);
  CHECK(sigma == doctest::Approx(static_cast<double>(options.noise.sigma_size)).epsilon(0.05));
}
}

namespace {

template <typename Scalar> comap::Segment2<Scalar> wallFrom(double x1, double y1, double x2, double y2) {
  return comap::Segment2<Scalar>{comap::Vector2<Scalar>(Scalar(x1), Scalar(y1)),
                                 comap::Vector2<Scalar>(Scalar(x2), Scalar(y2))};
}

template <typename Scalar> comap::ScenarioMark<Scalar> markAt(comap::LandmarkId id, double x, double y) {
  return {id, comap::Vector2<Scalar>(Scalar(x), Scalar(y)), Scalar(0.35)};
}

}  // namespace

TEST_SUITE("sim/nao_sensor") {
TEST_CASE_TEMPLATE("the V5 and V6 presets have the documented fields of view", Scalar, float, double) {
  const auto v5 = comap::sim::naoV5TopCamera<Scalar>();
  const auto v6 = comap::sim::naoV6TopCamera<Scalar>();
  CHECK(v5.horizontal_fov == doctest::Approx(60.97 * 3.14159265358979 / 180).epsilon(1e-6));
  CHECK(v5.vertical_fov == doctest::Approx(47.64 * 3.14159265358979 / 180).epsilon(1e-6));
  CHECK(v6.horizontal_fov == doctest::Approx(56.3 * 3.14159265358979 / 180).epsilon(1e-6));
  CHECK(v6.vertical_fov == doctest::Approx(43.7 * 3.14159265358979 / 180).epsilon(1e-6));
  CHECK(v5.pixelAngle() == doctest::Approx(static_cast<double>(comap::kQvgaPixelAngle<Scalar>)).epsilon(1e-6));
  CHECK(v6.p_head_camera == v5.p_head_camera);
}

TEST_CASE_TEMPLATE("the detectable range window follows from 14 and 160 px", Scalar, float, double) {
  const comap::sim::SweepSimulationOptions<Scalar> options;
  const auto window = comap::sim::detectableRange(options.camera, options.detectability, options.mark_diameter);
  // d = 0.155 / (2 tan(n * 60.97 deg / 320 / 2)) for n = 160 and 14 px.
  CHECK(window.min_distance == doctest::Approx(0.155 / (2 * std::tan(160 * 60.97 / 320 * 3.14159265358979 / 360))).epsilon(1e-5));
  CHECK(window.max_distance == doctest::Approx(0.155 / (2 * std::tan(14 * 60.97 / 320 * 3.14159265358979 / 360))).epsilon(1e-5));
  CHECK(window.min_distance == doctest::Approx(0.2838).epsilon(1e-3));
  CHECK(window.max_distance == doctest::Approx(3.329).epsilon(1e-3));
  // The narrower V6 pixel makes the same mark detectable farther away.
  const auto v6 = comap::sim::detectableRange(comap::sim::naoV6TopCamera<Scalar>(), options.detectability,
                                              options.mark_diameter);
  CHECK(v6.max_distance > window.max_distance);
}

TEST_CASE_TEMPLATE("sightMark says why a mark is not seen", Scalar, float, double) {
  using comap::sim::Visibility;
  const comap::sim::SweepSimulationOptions<Scalar> options;
  const comap::Pose2<Scalar> T_map_robot{};
  const std::vector<comap::Segment2<Scalar>> none;
  const auto visibilityOf = [&](const comap::ScenarioMark<Scalar>& mark,
                                const std::vector<comap::Segment2<Scalar>>& walls) {
    return comap::sim::sightMark(T_map_robot, mark, walls, options).visibility;
  };
  CHECK(visibilityOf(markAt<Scalar>(1, 1.5, 0.0), none) == Visibility::kVisible);
  CHECK(visibilityOf(markAt<Scalar>(1, -1.5, 0.0), none) == Visibility::kOutsideSweep);
  CHECK(visibilityOf({1, {Scalar(0.4), Scalar(0)}, Scalar(0)}, none) == Visibility::kOutsideVerticalView);
  CHECK(visibilityOf({1, {Scalar(0.3), Scalar(0)}, Scalar(0.5)}, none) == Visibility::kTooClose);
  CHECK(visibilityOf(markAt<Scalar>(1, 3.5, 0.0), none) == Visibility::kTooFar);
  // On a wall x = 1.5: seen head on, too tilted at 70 deg, hidden by another wall in between.
  const std::vector<comap::Segment2<Scalar>> wall = {wallFrom<Scalar>(1.5, -5, 1.5, 5)};
  CHECK(visibilityOf(markAt<Scalar>(1, 1.5, 0.2), wall) == Visibility::kVisible);
  // Turned towards a mark 62 deg off the wall's normal (3.2 m away, inside the range window).
  const comap::Pose2<Scalar> turned{Scalar(0), Scalar(0), Scalar(1.08)};
  const auto tilted = comap::sim::sightMark(turned, markAt<Scalar>(1, 1.5, 2.8), wall, options);
  CHECK(tilted.visibility == Visibility::kTooTilted);
  CHECK(tilted.tilt == doctest::Approx(std::acos(1.44 / std::sqrt(1.44 * 1.44 + 2.8 * 2.8 + 0.15 * 0.15))).epsilon(0.02));
  // The same geometry 50 deg off the normal is seen.
  CHECK(visibilityOf(markAt<Scalar>(1, 1.5, 1.44 * std::tan(50 * 3.14159265358979 / 180)), wall) == Visibility::kVisible);
  const std::vector<comap::Segment2<Scalar>> two = {wallFrom<Scalar>(1.5, -5, 1.5, 5), wallFrom<Scalar>(0.8, -1, 0.8, 1)};
  CHECK(visibilityOf(markAt<Scalar>(1, 1.5, 0.2), two) == Visibility::kOccluded);
  CHECK(std::string(comap::sim::describe(Visibility::kOccluded)) == "hidden by a wall");
}

TEST_CASE_TEMPLATE("a mark on a wall faces the viewer side and a free mark faces every way", Scalar, float, double) {
  const std::vector<comap::Segment2<Scalar>> walls = {wallFrom<Scalar>(0, 0, 0, 2)};
  const comap::Vector2<Scalar> on_line(Scalar(0), Scalar(1));
  const auto from_right = comap::sim::markFacing(on_line, walls, comap::Vector2<Scalar>(Scalar(1), Scalar(1)));
  CHECK(from_right.on_wall);
  CHECK(from_right.wall == 0);
  CHECK(from_right.normal.x() == doctest::Approx(1.0));
  const auto from_left = comap::sim::markFacing(on_line, walls, comap::Vector2<Scalar>(Scalar(-1), Scalar(1)));
  CHECK(from_left.normal.x() == doctest::Approx(-1.0));
  // 4 mm off the line on the +x side: printed on that side, whoever looks.
  const comap::Vector2<Scalar> printed_right(Scalar(0.004), Scalar(1));
  const auto behind = comap::sim::markFacing(printed_right, walls, comap::Vector2<Scalar>(Scalar(-1), Scalar(1)));
  CHECK(behind.on_wall);
  CHECK(behind.normal.x() == doctest::Approx(1.0));
  const auto free_mark = comap::sim::markFacing(comap::Vector2<Scalar>(Scalar(0.02), Scalar(1)), walls,
                                                comap::Vector2<Scalar>(Scalar(1), Scalar(1)));
  CHECK_FALSE(free_mark.on_wall);
  CHECK(free_mark.normal == comap::Vector2<Scalar>::Zero());
  // A free-standing mark is seen at any angle, a mark on a wall only within 60 deg of its normal.
  comap::sim::SweepSimulationOptions<Scalar> options;
  const comap::Pose2<Scalar> T_map_robot{Scalar(1.0), Scalar(2.9), -comap::pi<Scalar> / Scalar(2)};  // looks down -y
  CHECK(comap::sim::sightMark(T_map_robot, markAt<Scalar>(1, 0.004, 1.0), walls, options).visibility ==
        comap::sim::Visibility::kTooTilted);
  CHECK(comap::sim::canSee(T_map_robot, markAt<Scalar>(1, 0.02, 1.0), walls, options));
}

TEST_CASE_TEMPLATE("a mark printed on one side of a thin wall is not seen from the other side", Scalar, float, double) {
  // A one-segment wall x = 1.5 with a mark 5 mm off it on the robot side, and one on the far side.
  const comap::sim::SweepSimulationOptions<Scalar> options;
  const comap::Pose2<Scalar> T_map_robot{};
  const std::vector<comap::Segment2<Scalar>> wall = {wallFrom<Scalar>(1.5, -5, 1.5, 5)};
  CHECK(comap::sim::sightMark(T_map_robot, markAt<Scalar>(1, 1.495, 0.2), wall, options).visibility ==
        comap::sim::Visibility::kVisible);
  CHECK(comap::sim::sightMark(T_map_robot, markAt<Scalar>(2, 1.505, 0.2), wall, options).visibility ==
        comap::sim::Visibility::kTooTilted);
}

TEST_CASE_TEMPLATE("lineOfSightClear skips only the walls the target lies on", Scalar, float, double) {
  const std::vector<comap::Segment2<Scalar>> walls = {wallFrom<Scalar>(1, -1, 1, 1)};
  const comap::Vector2<Scalar> eye(Scalar(0), Scalar(0));
  CHECK_FALSE(comap::sim::lineOfSightClear(eye, comap::Vector2<Scalar>(Scalar(2), Scalar(0)), walls));
  CHECK_FALSE(comap::sim::lineOfSightClear(eye, comap::Vector2<Scalar>(Scalar(1), Scalar(0)), walls));
  CHECK(comap::sim::lineOfSightClear(eye, comap::Vector2<Scalar>(Scalar(1), Scalar(0)), walls, Scalar(0.01)));
  CHECK(comap::sim::lineOfSightClear(eye, comap::Vector2<Scalar>(Scalar(0.9), Scalar(0)), walls));
  CHECK(comap::sim::lineOfSightClear(eye, comap::Vector2<Scalar>(Scalar(2), Scalar(3)), walls));
}

TEST_CASE_TEMPLATE("simulateSweeps detects exactly the marks sightMark calls visible", Scalar, float, double) {
  comap::sim::SweepSimulationOptions<Scalar> options;
  const comap::Pose2<Scalar> T_map_robot{Scalar(0.3), Scalar(0.2), Scalar(0.4)};
  const std::vector<comap::Segment2<Scalar>> walls = {wallFrom<Scalar>(1.2, 0.0, 1.2, 0.8),
                                                      wallFrom<Scalar>(2.5, -3, 2.5, 3)};
  std::vector<comap::ScenarioMark<Scalar>> marks;
  marks.reserve(40);
  for (int i = 0; i < 40; ++i) {
    const int column = i % 8;
    const int row = i / 8;
    marks.push_back(markAt<Scalar>(i + 1, 0.3 + 0.11 * column * 2.2 / 1.54, -1.0 + 0.25 * row * 2.0));
  }
  marks.push_back(markAt<Scalar>(99, 2.5, 0.5));  // on the far wall, facing the robot
  const auto visible = comap::sim::visibleMarks(T_map_robot, marks, walls, options);
  REQUIRE(visible.size() > 5);
  REQUIRE(visible.size() < marks.size());
  std::mt19937 rng(3);
  const auto sweeps = comap::sim::simulateSweeps(T_map_robot, marks, walls, options, rng);
  REQUIRE(sweeps.size() == 3);
  for (const auto& sweep : sweeps) {
    REQUIRE(sweep.size() == visible.size());
    for (std::size_t i = 0; i < sweep.size(); ++i) {
      CHECK(sweep[i].id == visible[i].id);
      CHECK(std::abs(sweep[i].alpha) < options.camera.horizontal_fov / Scalar(2) + Scalar(0.01));
      CHECK(sweep[i].size_y == sweep[i].size_x);
      const Scalar yaw = std::atan2(sweep[i].T_robot_camera.linear()(1, 0), sweep[i].T_robot_camera.linear()(0, 0));
      CHECK(yaw >= options.yaw_min - Scalar(1e-5));
      CHECK(yaw <= options.yaw_max + Scalar(1e-5));
    }
  }
  // A fixed seed reproduces the run.
  std::mt19937 again(3);
  const auto repeated = comap::sim::simulateSweeps(T_map_robot, marks, walls, options, again);
  CHECK(repeated[2].back().alpha == sweeps[2].back().alpha);
  CHECK(repeated[1].front().size_x == sweeps[1].front().size_x);
  // Narrower sweep limits see fewer marks.
  options.yaw_min = Scalar(-0.2);
  options.yaw_max = Scalar(0.2);
  CHECK(comap::sim::visibleMarks(T_map_robot, marks, walls, options).size() < visible.size());
}

TEST_CASE_TEMPLATE("misreads replace the id by another mark's at the configured rate", Scalar, float, double) {
  comap::sim::SweepSimulationOptions<Scalar> options;
  options.num_sweeps = 2000;
  options.misread_probability = Scalar(0.1);
  const std::vector<comap::ScenarioMark<Scalar>> marks = {markAt<Scalar>(5, 1.5, 0.0), markAt<Scalar>(6, 1.5, 0.5),
                                                                markAt<Scalar>(7, 1.5, -0.5)};
  std::mt19937 rng(11);
  const auto sweeps = comap::sim::simulateSweeps(comap::Pose2<Scalar>{}, marks, options, rng);
  int misread = 0;
  int total = 0;
  int became[3] = {0, 0, 0};
  for (const auto& sweep : sweeps) {
    REQUIRE(sweep.size() == 3);
    for (std::size_t i = 0; i < sweep.size(); ++i) {
      ++total;
      REQUIRE(sweep[i].id >= 5);
      REQUIRE(sweep[i].id <= 7);
      if (sweep[i].id != marks[i].id) {
        ++misread;
        ++became[sweep[i].id - 5];
      }
    }
  }
  const double rate = static_cast<double>(misread) / total;
  CHECK(rate == doctest::Approx(0.1).epsilon(0.1));
  for (const int count : became) CHECK(count > misread / 5);  // every other id is drawn
  // No misread without the option: ids stay exact.
  options.misread_probability = Scalar(0);
  std::mt19937 same(11);
  for (const auto& sweep : comap::sim::simulateSweeps(comap::Pose2<Scalar>{}, marks, options, same)) {
    for (std::size_t i = 0; i < sweep.size(); ++i) CHECK(sweep[i].id == marks[i].id);
  }
}
}

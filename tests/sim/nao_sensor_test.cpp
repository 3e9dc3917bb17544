#include <comap/sim/nao_sensor.hpp>

#include <comap/angular_size.hpp>
#include <comap/naomark.hpp>

#include <doctest/doctest.h>

#include "support/checks.hpp"
#include "support/tolerance.hpp"

#include <random>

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
  std::vector<comap::sim::SimulatedMark<Scalar>> marks;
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
  const std::vector<comap::sim::SimulatedMark<Scalar>> marks = {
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
  const std::vector<comap::sim::SimulatedMark<Scalar>> marks = {{1, {Scalar(1.5), Scalar(0.2)}, Scalar(0.35)}};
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

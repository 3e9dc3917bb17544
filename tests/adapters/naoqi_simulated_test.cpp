// The simulator's detections, written as the LandmarkDetected values NAOqi 2.x would raise, go
// through the adapter and the rest of the pipeline and give the same map as the detections
// themselves: the whole pipeline runs on simulated data unchanged, the NAOqi path included.
#include <comap/adapters/naoqi_convert.hpp>
#include <comap/core/sweeps.hpp>
#include <comap/map/map_solver.hpp>
#include <comap/sim/nao_sensor.hpp>
#include <comap/sim/scenario.hpp>

#include "support/fake_naoqi_value.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <random>
#include <vector>

namespace {

using comap::test::FakeValue;

/// Position6D [x, y, z, wx, wy, wz] of a transform, with R = Rz(wz) Ry(wy) Rx(wx) (ALMath).
FakeValue position6D(const comap::Isometry3<double>& T) {
  const auto& R = T.linear();
  const auto& t = T.translation();
  return {t.x(), t.y(), t.z(), std::atan2(R(2, 1), R(2, 2)), -std::asin(R(2, 0)), std::atan2(R(1, 0), R(0, 0))};
}

/// The value ALLandMarkDetection raises for one image holding @p mark.
FakeValue landmarkDetected(const comap::MarkDetection<double>& mark) {
  const FakeValue shape{1, mark.alpha, mark.beta, mark.size_x, mark.size_y, mark.heading};
  const FakeValue mark_info{shape, FakeValue{static_cast<int>(mark.id)}};
  return {FakeValue{1507108853, 407227}, FakeValue::list({mark_info}), comap::test::realTorsoPose(),
          position6D(mark.T_robot_camera), "CameraTop"};
}

/// Every robot's sweeps recorded by the study's rules, once from the simulator's detections and
/// once through their NAOqi values.
struct Recorded {
  comap::SharedMap<double> direct;
  comap::SharedMap<double> through_naoqi;
  int values = 0;
};

Recorded recordScenario(const comap::Scenario<double>& scenario, unsigned seed) {
  const comap::sim::SweepSimulationOptions<double> options;
  std::mt19937 rng(seed);
  Recorded recorded;
  for (const auto& mark : scenario.known) {
    REQUIRE(recorded.direct.addKnownLandmark(mark.id, mark.p_map));
    REQUIRE(recorded.through_naoqi.addKnownLandmark(mark.id, mark.p_map));
  }
  for (const auto& robot : scenario.robots) {
    comap::SweepRecorder<double> direct, through_naoqi;
    for (const auto& sweep :
         comap::sim::simulateSweeps(robot.T_map_robot, comap::allMarks(scenario), scenario.walls, options, rng)) {
      direct.startSweep();
      through_naoqi.startSweep();
      for (const auto& detection : sweep) {
        const auto observation = comap::observeNaomark(detection, options.mark_diameter, options.noise);
        REQUIRE(observation);
        direct.record(*observation);
        const auto image = comap::naoqi::parseLandmarkDetected<double>(landmarkDetected(detection));
        REQUIRE(image);
        REQUIRE(image->has_camera_pose);
        REQUIRE(image->marks.size() == 1);
        ++recorded.values;
        const auto& parsed = image->marks.front();
        CHECK(parsed.id == detection.id);
        CHECK(parsed.alpha == detection.alpha);
        CHECK(parsed.size_x == detection.size_x);
        CHECK((parsed.T_robot_camera.matrix() - detection.T_robot_camera.matrix()).norm() < 1e-12);
        const auto via = comap::observeNaomark(parsed, options.mark_diameter, options.noise);
        REQUIRE(via);
        through_naoqi.record(*via);
      }
    }
    const auto fused_direct = comap::fuseSweeps(direct.sweeps());
    const auto fused_naoqi = comap::fuseSweeps(through_naoqi.sweeps());
    REQUIRE(fused_direct);
    REQUIRE(fused_naoqi);
    REQUIRE(recorded.direct.addRobot(robot.name, comap::observationsOf(*fused_direct)));
    REQUIRE(recorded.through_naoqi.addRobot(robot.name, comap::observationsOf(*fused_naoqi)));
  }
  recorded.direct.solve();
  recorded.through_naoqi.solve();
  return recorded;
}

}  // namespace

TEST_SUITE("adapters/naoqi_simulated") {
TEST_CASE("simulated sweeps written as LandmarkDetected values map the study experiments as the detections do") {
  for (const auto& scenario : {comap::sim::studyExperiment1<double>(), comap::sim::studyExperiment3<double>()}) {
    CAPTURE(scenario.name);
    const Recorded recorded = recordScenario(scenario, 2017);
    CHECK(recorded.values > 20);
    for (const auto& robot : scenario.robots) {
      CAPTURE(robot.name);
      const auto direct = recorded.direct.robotPose(robot.name);
      const auto naoqi = recorded.through_naoqi.robotPose(robot.name);
      REQUIRE(direct);
      REQUIRE(naoqi);
      CHECK(std::abs(naoqi->T_map_robot.x - direct->T_map_robot.x) < 1e-9);
      CHECK(std::abs(naoqi->T_map_robot.y - direct->T_map_robot.y) < 1e-9);
      CHECK(std::abs(naoqi->T_map_robot.heading - direct->T_map_robot.heading) < 1e-9);
      CHECK(std::hypot(direct->T_map_robot.x - robot.T_map_robot.x, direct->T_map_robot.y - robot.T_map_robot.y) < 0.1);
    }
    REQUIRE(recorded.direct.unknownLandmarks().size() == scenario.unknown.size());
    REQUIRE(recorded.through_naoqi.unknownLandmarks().size() == scenario.unknown.size());
    for (std::size_t i = 0; i < scenario.unknown.size(); ++i) {
      CHECK(recorded.through_naoqi.unknownLandmarks()[i].id == recorded.direct.unknownLandmarks()[i].id);
      CHECK((recorded.through_naoqi.unknownLandmarks()[i].p_map - recorded.direct.unknownLandmarks()[i].p_map).norm() <
            1e-9);
    }
  }
}
}  // TEST_SUITE

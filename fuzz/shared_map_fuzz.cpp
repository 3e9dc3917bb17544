// SharedMap::solve with every solver on a map decoded from the bytes: known landmarks (any
// positions, zero or not covariances, duplicate ids), robots with observations (any floats and
// covariances) and robot-to-robot sightings. What the map accepts it must solve to errors or to
// finite poses (headings in (-pi, pi]) and landmarks, each with a symmetric positive semi-definite
// covariance; what it refuses must leave it as it was.
#include "support/fuzz_input.hpp"

#include <comap/map/map_solver.hpp>

#include <string>
#include <vector>

namespace {

template <typename Scalar> void checkSolved(const comap::SharedMap<Scalar>& map) {
  COMAP_FUZZ_CHECK(map.solved());
  for (const auto& robot : map.robots()) {
    if (!robot.estimate) continue;
    const auto& pose = robot.estimate->T_map_robot;
    COMAP_FUZZ_CHECK(std::isfinite(pose.x) && std::isfinite(pose.y));
    COMAP_FUZZ_CHECK(comap::fuzz::isWrappedHeading(pose.heading));
    COMAP_FUZZ_CHECK(comap::fuzz::isCovariance(robot.estimate->cov_pose));
  }
  for (const auto& landmark : map.unknownLandmarks()) {
    if (!comap::fuzz::isCovariance(landmark.covariance)) {
      std::fprintf(stderr, "%s (%s): landmark %d at %g %g, covariance %g %g %g %g, %zu placements, conflict %d\n",
                   comap::toString(map.solverUsed()), sizeof(Scalar) == 8 ? "double" : "float", int(landmark.id),
                   double(landmark.p_map.x()), double(landmark.p_map.y()), double(landmark.covariance(0, 0)),
                   double(landmark.covariance(0, 1)), double(landmark.covariance(1, 0)), double(landmark.covariance(1, 1)),
                   landmark.placements.size(), int(landmark.conflict));
    }
    COMAP_FUZZ_CHECK(landmark.p_map.allFinite());
    COMAP_FUZZ_CHECK(comap::fuzz::isCovariance(landmark.covariance));
    COMAP_FUZZ_CHECK(landmark.robots.size() == landmark.placements.size());
    for (const std::size_t outlier : landmark.outliers) COMAP_FUZZ_CHECK(outlier < landmark.placements.size());
  }
}

template <typename Scalar> void checkMap(comap::fuzz::FuzzInput in) {
  comap::SharedMap<Scalar> map;
  const std::size_t known = in.count(6);
  for (std::size_t k = 0; k < known; ++k) {
    const comap::LandmarkId id = in.byte() % 8;
    const comap::Vector2<Scalar> p(Scalar(in.number()), Scalar(in.number()));
    const comap::Matrix2<Scalar> covariance =
        in.byte() % 2 == 0 ? comap::Matrix2<Scalar>::Zero() : comap::fuzz::covarianceFrom<Scalar>(in);
    (void)map.addKnownLandmark(id, p, covariance);
  }
  const std::size_t robots = in.count(4);
  for (std::size_t r = 0; r < robots; ++r) {
    std::vector<comap::Observation<Scalar>> observations(in.count(6));
    for (auto& observation : observations) {
      observation.id = in.byte() % 12;
      observation.p_robot = comap::Vector2<Scalar>(Scalar(in.number()), Scalar(in.number()));
      observation.covariance = comap::fuzz::covarianceFrom<Scalar>(in);
    }
    const std::string name = "r" + std::to_string(in.byte() % 5);
    const std::size_t before = map.robots().size();
    if (!map.addRobot(name, observations)) COMAP_FUZZ_CHECK(map.robots().size() == before);
  }
  const std::size_t sightings = in.count(3);
  for (std::size_t s = 0; s < sightings; ++s) {
    const std::string from = "r" + std::to_string(in.byte() % 5), to = "r" + std::to_string(in.byte() % 5);
    const comap::Vector2<Scalar> p(Scalar(in.number()), Scalar(in.number()));
    const std::size_t before = map.sightings().size();
    if (!map.addSighting(from, to, p, comap::fuzz::covarianceFrom<Scalar>(in))) COMAP_FUZZ_CHECK(map.sightings().size() == before);
  }
  for (const auto solver : {comap::PoseSolver::kAuto, comap::PoseSolver::kJoint, comap::PoseSolver::kRobust,
                            comap::PoseSolver::kClosedForm, comap::PoseSolver::kStudyPairwise}) {
    comap::SharedMapOptions<Scalar> options;
    options.solver = solver;
    map.solve(options);
    checkSolved(map);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  checkMap<double>(comap::fuzz::FuzzInput(data, size));
  checkMap<float>(comap::fuzz::FuzzInput(data, size));
  return 0;
}

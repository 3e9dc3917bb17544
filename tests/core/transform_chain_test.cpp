#include <comap/core/transform_chain.hpp>

#include "support/checks.hpp"
#include "support/error_checks.hpp"
#include "support/geometry_oracles.hpp"
#include "support/random.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace {

/// A random camera pose as NAOqi's CameraPoseInFrameRobot [x, y, z, wx, wy, wz].
template <typename Scalar> std::array<Scalar, 6> randomPosition6D(std::mt19937& rng) {
  using comap::test::uniform;
  return {uniform<Scalar>(rng, -0.3, 0.3), uniform<Scalar>(rng, -0.3, 0.3), uniform<Scalar>(rng, 0.0, 0.6),
          uniform<Scalar>(rng, -3.1, 3.1), uniform<Scalar>(rng, -1.5, 1.5), uniform<Scalar>(rng, -3.1, 3.1)};
}

template <typename Scalar> comap::Isometry3<Scalar> toTransform(const std::array<Scalar, 6>& p) {
  return comap::transformFromPosition6D(p[0], p[1], p[2], p[3], p[4], p[5]);
}

/// The 16 numbers of @p m line by line, as ALMotion::getTransform returns them.
template <typename Value, typename Scalar> std::vector<Value> rowMajor(const comap::Matrix4<Scalar>& m) {
  std::vector<Value> values;
  for (int row = 0; row < 4; ++row) {
    for (int col = 0; col < 4; ++col) values.push_back(static_cast<Value>(m(row, col)));
  }
  return values;
}

/// Rz(pi/2) with translation (1, 2, 3), row-major.
const std::vector<float> kYawQuarterTurn = {0, -1, 0, 1,  //
                                            1, 0,  0, 2,  //
                                            0, 0,  1, 3,  //
                                            0, 0,  0, 1};

}  // namespace

TEST_SUITE("transform_chain") {
TEST_CASE_TEMPLATE("from3DRotation is Rz(wz) Ry(wy) Rx(wx) with the ALMath matrices", Scalar, float, double) {
  std::mt19937 rng(42);
  const Scalar tol = comap::test::pick<Scalar>(2e-6, 1e-14);
  for (int trial = 0; trial < 500; ++trial) {
    CAPTURE(trial);
    const Scalar wx = comap::test::uniform<Scalar>(rng, -3.2, 3.2);
    const Scalar wy = comap::test::uniform<Scalar>(rng, -3.2, 3.2);
    const Scalar wz = comap::test::uniform<Scalar>(rng, -3.2, 3.2);
    const comap::Matrix3<Scalar> expected = comap::test::rotZ(wz) * comap::test::rotY(wy) * comap::test::rotX(wx);
    const comap::Matrix3<Scalar> r = comap::from3DRotation(wx, wy, wz);
    CHECK(comap::test::near(r, expected, tol));
    CHECK(comap::test::near(r.transpose() * r, comap::Matrix3<Scalar>::Identity(), tol));
    CHECK(r.determinant() == doctest::Approx(1.0).epsilon(tol));
    // One axis at a time.
    CHECK(comap::test::near(comap::from3DRotation(wx, Scalar(0), Scalar(0)), comap::test::rotX(wx), tol));
    CHECK(comap::test::near(comap::from3DRotation(Scalar(0), wy, Scalar(0)), comap::test::rotY(wy), tol));
    CHECK(comap::test::near(comap::from3DRotation(Scalar(0), Scalar(0), wz), comap::test::rotZ(wz), tol));
  }
}

TEST_CASE_TEMPLATE("from3DRotation hand-worked quarter turns", Scalar, float, double) {
  const Scalar tol = comap::test::pick<Scalar>(1e-6, 1e-15);
  const Scalar quarter = comap::pi<Scalar> / Scalar(2);
  const comap::Vector3<Scalar> x = comap::Vector3<Scalar>::UnitX();
  // Yaw +pi/2 turns x into y (left); pitch +pi/2 turns x into -z (down); roll +pi/2 turns y into z.
  CHECK(comap::test::near(comap::from3DRotation(Scalar(0), Scalar(0), quarter) * x,
                          comap::Vector3<Scalar>::UnitY(), tol));
  CHECK(comap::test::near(comap::from3DRotation(Scalar(0), quarter, Scalar(0)) * x,
                          comap::Vector3<Scalar>(Scalar(0), Scalar(0), Scalar(-1)), tol));
  CHECK(comap::test::near(comap::from3DRotation(quarter, Scalar(0), Scalar(0)) * comap::Vector3<Scalar>::UnitY(),
                          comap::Vector3<Scalar>::UnitZ(), tol));
  // Order matters: roll first, then pitch, then yaw. With (pi/2, pi/2, 0): Ry Rx y = Ry z = x.
  CHECK(comap::test::near(comap::from3DRotation(quarter, quarter, Scalar(0)) * comap::Vector3<Scalar>::UnitY(),
                          comap::Vector3<Scalar>::UnitX(), tol));
}

TEST_CASE_TEMPLATE("transformFromPosition6D is from3DRotation with the translation x y z", Scalar, float, double) {
  std::mt19937 rng(42);
  for (int trial = 0; trial < 100; ++trial) {
    CAPTURE(trial);
    const auto p = randomPosition6D<Scalar>(rng);
    const comap::Isometry3<Scalar> t = toTransform(p);
    const comap::Matrix4<Scalar> expected = comap::test::homogeneous<Scalar>(
        comap::test::rotZ(p[5]) * comap::test::rotY(p[4]) * comap::test::rotX(p[3]),
        comap::Vector3<Scalar>(p[0], p[1], p[2]));
    CHECK(comap::test::near(t.matrix(), expected, comap::test::pick<Scalar>(2e-6, 1e-14)));
    CHECK(t.translation() == comap::Vector3<Scalar>(p[0], p[1], p[2]));
  }
}

TEST_CASE_TEMPLATE("directionInCamera is the unit x column of from3DRotation(0 beta alpha)", Scalar, float,
                   double) {
  std::mt19937 rng(42);
  const Scalar tol = comap::test::pick<Scalar>(1e-6, 1e-15);
  for (int trial = 0; trial < 200; ++trial) {
    CAPTURE(trial);
    const Scalar alpha = comap::test::uniform<Scalar>(rng, -1.0, 1.0);
    const Scalar beta = comap::test::uniform<Scalar>(rng, -1.0, 1.0);
    const comap::Vector3<Scalar> u = comap::directionInCamera(alpha, beta);
    CHECK(u.norm() == doctest::Approx(1.0).epsilon(tol));
    CHECK(comap::test::near(u, comap::from3DRotation(Scalar(0), beta, alpha).col(0), tol));
    // alpha > 0 looks left (y > 0), beta > 0 looks down (z < 0).
    CHECK((u.y() > Scalar(0)) == (alpha > Scalar(0)));
    CHECK((u.z() < Scalar(0)) == (beta > Scalar(0)));
  }
}

TEST_CASE_TEMPLATE("landmarkInRobot hand-worked values", Scalar, float, double) {
  const Scalar tol = comap::test::pick<Scalar>(2e-6, 1e-14);
  const Scalar zero = Scalar(0);
  SUBCASE("camera 0.1 m ahead and 0.5 m up, mark 2 m straight ahead: (2.1, 0, 0.5)") {
    const auto t = comap::transformFromPosition6D(Scalar(0.1), zero, Scalar(0.5), zero, zero, zero);
    CHECK(comap::test::near(comap::landmarkInRobot(t, Scalar(2), zero, zero),
                            comap::Vector3<Scalar>(Scalar(2.1), zero, Scalar(0.5)), tol));
  }
  SUBCASE("camera yawed pi/2: a mark 2 m along its axis is 2 m to the robot's left") {
    const auto t = comap::transformFromPosition6D(Scalar(0.1), zero, Scalar(0.5), zero, zero,
                                                  comap::pi<Scalar> / Scalar(2));
    CHECK(comap::test::near(comap::landmarkInRobot(t, Scalar(2), zero, zero),
                            comap::Vector3<Scalar>(Scalar(0.1), Scalar(2), Scalar(0.5)), tol));
  }
  SUBCASE("alpha = pi/2 from an identity camera: (0, d, 0)") {
    const comap::Isometry3<Scalar> t = comap::Isometry3<Scalar>::Identity();
    CHECK(comap::test::near(comap::landmarkInRobot(t, Scalar(3), comap::pi<Scalar> / Scalar(2), zero),
                            comap::Vector3<Scalar>(zero, Scalar(3), zero), tol));
  }
  SUBCASE("beta = pi/6 below the axis, d = 2: (2 cos(pi/6), 0, -1) = (1.7320508075688774, 0, -1)") {
    const comap::Isometry3<Scalar> t = comap::Isometry3<Scalar>::Identity();
    CHECK(comap::test::near(comap::landmarkInRobot(t, Scalar(2), zero, comap::pi<Scalar> / Scalar(6)),
                            comap::Vector3<Scalar>(Scalar(1.7320508075688774), zero, Scalar(-1)), tol));
  }
}

TEST_CASE_TEMPLATE("landmarkInRobot equals the 4x4 chain of the study and the closed form", Scalar, float, double) {
  std::mt19937 rng(42);
  const Scalar tol = comap::test::pick<Scalar>(1e-5, 1e-13);
  for (int trial = 0; trial < 500; ++trial) {
    CAPTURE(trial);
    const auto pose = randomPosition6D<Scalar>(rng);
    const comap::Isometry3<Scalar> T_robot_camera = toTransform(pose);
    const Scalar alpha = comap::test::uniform<Scalar>(rng, -0.6, 0.6);
    const Scalar beta = comap::test::uniform<Scalar>(rng, -0.5, 0.5);
    const Scalar d = comap::test::uniform<Scalar>(rng, 0.2, 5.0);
    const comap::Vector3<Scalar> p_robot = comap::landmarkInRobot(T_robot_camera, d, alpha, beta);

    // T_robot_camera * from3DRotation(0, beta, alpha) * Trans(d, 0, 0), applied to the origin.
    const comap::Matrix4<Scalar> rotation4 = comap::test::homogeneous<Scalar>(
        comap::test::rotZ(alpha) * comap::test::rotY(beta) * comap::test::rotX(Scalar(0)),
        comap::Vector3<Scalar>::Zero());
    const comap::Matrix4<Scalar> chain = comap::test::homogeneous<Scalar>(
                                             comap::test::rotZ(pose[5]) * comap::test::rotY(pose[4]) *
                                                 comap::test::rotX(pose[3]),
                                             comap::Vector3<Scalar>(pose[0], pose[1], pose[2])) *
                                         rotation4 * comap::test::translation4(d, Scalar(0), Scalar(0));
    const Eigen::Matrix<Scalar, 4, 1> origin(Scalar(0), Scalar(0), Scalar(0), Scalar(1));
    const Eigen::Matrix<Scalar, 4, 1> p_chain = chain * origin;
    CHECK(comap::test::near(p_robot, p_chain.template head<3>(), tol));

    // Closed form: p_camera = d (cos b cos a, cos b sin a, -sin b).
    const comap::Vector3<Scalar> p_camera(d * std::cos(beta) * std::cos(alpha), d * std::cos(beta) * std::sin(alpha),
                                          -d * std::sin(beta));
    CHECK(comap::test::near(p_robot, T_robot_camera * p_camera, tol));
    // The range from the camera centre is d.
    CHECK((p_robot - T_robot_camera.translation()).norm() == doctest::Approx(d).epsilon(tol));
  }
}

TEST_CASE_TEMPLATE("transformFromRowMajor reads 16 numbers line by line", Scalar, float, double) {
  const Scalar tol = comap::test::pick<Scalar>(1e-6, 1e-14);
  SUBCASE("hand-worked: the translation lands in column 3") {
    const auto t = comap::transformFromRowMajor<Scalar>(kYawQuarterTurn);
    REQUIRE(t);
    CHECK(comap::test::near(t->translation(), comap::Vector3<Scalar>(Scalar(1), Scalar(2), Scalar(3)), tol));
    CHECK(t->matrix()(0, 3) == doctest::Approx(1.0).epsilon(tol));
    CHECK(t->matrix()(1, 3) == doctest::Approx(2.0).epsilon(tol));
    CHECK(t->matrix()(2, 3) == doctest::Approx(3.0).epsilon(tol));
    CHECK(comap::test::near(t->linear(), comap::test::rotZ(comap::pi<Scalar> / Scalar(2)), tol));
    // A point 1 m ahead of the child frame is 1 m to the left of (1, 2, 3).
    CHECK(comap::test::near(*t * comap::Vector3<Scalar>::UnitX(),
                            comap::Vector3<Scalar>(Scalar(1), Scalar(3), Scalar(3)), tol));
  }
  SUBCASE("the same numbers read column-major would put the translation in the last row: rejected") {
    std::vector<float> transposed(16);
    for (std::size_t row = 0; row < 4; ++row) {
      for (std::size_t col = 0; col < 4; ++col) {
        transposed[4 * col + row] = kYawQuarterTurn[4 * row + col];
      }
    }
    CHECK(comap::test::errorOf(comap::transformFromRowMajor<Scalar>(transposed)) == comap::Error::kInvalidTransform);
  }
  SUBCASE("random transforms round trip through std::vector<float> and std::array<double, 16>") {
    std::mt19937 rng(42);
    for (int trial = 0; trial < 100; ++trial) {
      CAPTURE(trial);
      const comap::Isometry3<Scalar> truth = toTransform(randomPosition6D<Scalar>(rng));
      const auto from_float = comap::transformFromRowMajor<Scalar>(rowMajor<float>(truth.matrix()));
      REQUIRE(from_float);
      CHECK(comap::test::near(from_float->matrix(), truth.matrix(), Scalar(2e-6)));
      const std::vector<double> doubles = rowMajor<double>(truth.matrix());
      std::array<double, 16> values{};
      std::copy(doubles.begin(), doubles.end(), values.begin());
      const auto from_array = comap::transformFromRowMajor<Scalar>(values);
      REQUIRE(from_array);
      CHECK(comap::test::near(from_array->matrix(), truth.matrix(), comap::test::pick<Scalar>(2e-6, 1e-14)));
    }
  }
}

TEST_CASE_TEMPLATE("transformFromRowMajor accepts float-level noise and re-orthonormalizes it", Scalar, float,
                   double) {
  std::mt19937 rng(42);
  const Scalar orthonormal_tol = comap::test::pick<Scalar>(1e-6, 1e-14);
  for (int trial = 0; trial < 100; ++trial) {
    CAPTURE(trial);
    const comap::Isometry3<Scalar> truth = toTransform(randomPosition6D<Scalar>(rng));
    std::vector<double> values = rowMajor<double>(truth.matrix());
    // Perturb the rotation by up to 1e-4 per entry: |R^T R - I| stays below 1e-3.
    for (std::size_t row = 0; row < 3; ++row) {
      for (std::size_t col = 0; col < 3; ++col) {
        values[4 * row + col] += comap::test::uniform<double>(rng, -1e-4, 1e-4);
      }
    }
    const auto t = comap::transformFromRowMajor<Scalar>(values);
    REQUIRE(t);
    const comap::Matrix3<Scalar> r = t->linear();
    CHECK(comap::test::near(r.transpose() * r, comap::Matrix3<Scalar>::Identity(), orthonormal_tol));
    CHECK(r.determinant() == doctest::Approx(1.0).epsilon(orthonormal_tol));
    CHECK(comap::test::near(r, truth.linear(), Scalar(1e-3)));
    CHECK(comap::test::near(t->translation(), truth.translation(), comap::test::pick<Scalar>(1e-6, 1e-14)));
  }
}

TEST_CASE_TEMPLATE("transformFromRowMajor errors", Scalar, float, double) {
  SUBCASE("kInvalidTransform: a size other than 16") {
    for (const std::size_t size : {std::size_t(0), std::size_t(12), std::size_t(15), std::size_t(17)}) {
      CAPTURE(size);
      std::vector<float> values = kYawQuarterTurn;
      values.resize(size, 0.0f);
      CHECK(comap::test::errorOf(comap::transformFromRowMajor<Scalar>(values)) == comap::Error::kInvalidTransform);
    }
  }
  SUBCASE("kNonFiniteInput: NaN or Inf anywhere") {
    for (const std::size_t index : {std::size_t(0), std::size_t(3), std::size_t(10), std::size_t(15)}) {
      CAPTURE(index);
      std::vector<float> values = kYawQuarterTurn;
      values[index] = std::numeric_limits<float>::quiet_NaN();
      CHECK(comap::test::errorOf(comap::transformFromRowMajor<Scalar>(values)) == comap::Error::kNonFiniteInput);
      values[index] = -std::numeric_limits<float>::infinity();
      CHECK(comap::test::errorOf(comap::transformFromRowMajor<Scalar>(values)) == comap::Error::kNonFiniteInput);
    }
  }
  SUBCASE("kInvalidTransform: last row other than 0 0 0 1") {
    for (const std::size_t index : {std::size_t(12), std::size_t(13), std::size_t(14), std::size_t(15)}) {
      CAPTURE(index);
      std::vector<float> values = kYawQuarterTurn;
      values[index] += 0.002f;  // twice kRigidTransformTolerance
      CHECK(comap::test::errorOf(comap::transformFromRowMajor<Scalar>(values)) == comap::Error::kInvalidTransform);
      values[index] -= 0.0015f;  // 0.0005 off: accepted
      CHECK(comap::transformFromRowMajor<Scalar>(values).has_value());
    }
    std::vector<float> scaled = kYawQuarterTurn;
    scaled[15] = 2.0f;
    CHECK(comap::test::errorOf(comap::transformFromRowMajor<Scalar>(scaled)) == comap::Error::kInvalidTransform);
  }
  SUBCASE("kInvalidTransform: rotation not orthonormal") {
    std::vector<float> stretched = kYawQuarterTurn;
    stretched[1] = -1.1f;  // scales the y column by 1.1
    CHECK(comap::test::errorOf(comap::transformFromRowMajor<Scalar>(stretched)) == comap::Error::kInvalidTransform);
    // (1 + delta)^2 - 1 = 2 delta + delta^2 against the 1e-3 tolerance: 6e-4 rejected, 4e-4 accepted.
    std::vector<float> off = kYawQuarterTurn;
    off[10] = 1.0006f;
    CHECK(comap::test::errorOf(comap::transformFromRowMajor<Scalar>(off)) == comap::Error::kInvalidTransform);
    off[10] = 1.0004f;
    CHECK(comap::transformFromRowMajor<Scalar>(off).has_value());
    std::vector<float> sheared = kYawQuarterTurn;
    sheared[2] = 0.1f;
    CHECK(comap::test::errorOf(comap::transformFromRowMajor<Scalar>(sheared)) == comap::Error::kInvalidTransform);
    std::vector<float> zero_rotation = {0, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0, 3, 0, 0, 0, 1};
    CHECK(comap::test::errorOf(comap::transformFromRowMajor<Scalar>(zero_rotation)) ==
          comap::Error::kInvalidTransform);
  }
  SUBCASE("kInvalidTransform: a reflection (orthonormal, determinant -1)") {
    std::vector<float> mirrored = kYawQuarterTurn;
    mirrored[10] = -1.0f;  // z -> -z
    CHECK(comap::test::errorOf(comap::transformFromRowMajor<Scalar>(mirrored)) == comap::Error::kInvalidTransform);
    const std::vector<double> point_reflection = {-1, 0, 0, 0, 0, -1, 0, 0, 0, 0, -1, 0, 0, 0, 0, 1};
    CHECK(comap::test::errorOf(comap::transformFromRowMajor<Scalar>(point_reflection)) ==
          comap::Error::kInvalidTransform);
  }
}
}

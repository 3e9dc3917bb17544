#include <comap/core/pose2.hpp>

#include "support/checks.hpp"
#include "support/geometry_oracles.hpp"
#include "support/random.hpp"
#include "support/tolerance.hpp"

#include <doctest/doctest.h>

#include <Eigen/LU>

#include <cmath>
#include <limits>
#include <random>

TEST_SUITE("pose2") {
TEST_CASE_TEMPLATE("Pose2 defaults to the identity", Scalar, float, double) {
  const comap::Pose2<Scalar> identity;
  CHECK(identity.x == Scalar(0));
  CHECK(identity.y == Scalar(0));
  CHECK(identity.heading == Scalar(0));
  CHECK(identity.rotation() == comap::Matrix2<Scalar>::Identity());
  const comap::Vector2<Scalar> p(Scalar(1.5), Scalar(-2));
  CHECK((identity * p) == p);
}

TEST_CASE_TEMPLATE("Pose2 hand-worked rotation and action and composition and inverse", Scalar, float, double) {
  const Scalar tol = comap::test::Tolerance<Scalar>::kTight;
  const comap::Pose2<Scalar> a{Scalar(1), Scalar(2), comap::pi<Scalar> / Scalar(2)};

  SUBCASE("rotation of +pi/2 is [0 -1; 1 0]") {
    comap::Matrix2<Scalar> expected;
    expected << Scalar(0), Scalar(-1), Scalar(1), Scalar(0);
    CHECK(comap::test::near(a.rotation(), expected, tol));
    CHECK(comap::test::near(a.translation(), comap::Vector2<Scalar>(Scalar(1), Scalar(2)), Scalar(0)));
  }
  SUBCASE("action: (1, 2, pi/2) * (1, 0) = (1, 3)") {
    CHECK(comap::test::near(a * comap::Vector2<Scalar>(Scalar(1), Scalar(0)),
                            comap::Vector2<Scalar>(Scalar(1), Scalar(3)), tol));
  }
  SUBCASE("compose: (1, 2, pi/2) * (3, 0, pi/2) = (1, 5, pi)") {
    const comap::Pose2<Scalar> b{Scalar(3), Scalar(0), comap::pi<Scalar> / Scalar(2)};
    const auto ab = a * b;
    CHECK(ab.x == doctest::Approx(1.0).epsilon(tol));
    CHECK(ab.y == doctest::Approx(5.0).epsilon(tol));
    CHECK(ab.heading == doctest::Approx(3.141592653589793).epsilon(tol));
  }
  SUBCASE("compose wraps the heading: 3 + 1 -> 4 - 2 pi = -2.2831853071795862") {
    const comap::Pose2<Scalar> turn3{Scalar(0), Scalar(0), Scalar(3)};
    const comap::Pose2<Scalar> turn1{Scalar(0), Scalar(0), Scalar(1)};
    CHECK((turn3 * turn1).heading == doctest::Approx(-2.2831853071795862).epsilon(tol));
  }
  SUBCASE("inverse: (1, 2, pi/2)^-1 = (-2, 1, -pi/2)") {
    const auto inv = a.inverse();
    CHECK(inv.x == doctest::Approx(-2.0).epsilon(tol));
    CHECK(inv.y == doctest::Approx(1.0).epsilon(tol));
    CHECK(inv.heading == doctest::Approx(-1.5707963267948966).epsilon(tol));
  }
  SUBCASE("inverse of a heading of pi keeps pi (wrapped, not -pi)") {
    const comap::Pose2<Scalar> half_turn{Scalar(1), Scalar(0), comap::pi<Scalar>};
    const auto inv = half_turn.inverse();
    CHECK(inv.heading == comap::pi<Scalar>);
    CHECK(inv.x == doctest::Approx(1.0).epsilon(tol));
    CHECK(std::abs(inv.y) <= tol);
  }
}

TEST_CASE_TEMPLATE("Pose2 composed with its inverse is the identity", Scalar, float, double) {
  std::mt19937 rng(42);
  const Scalar tol = comap::test::Tolerance<Scalar>::kPose;
  const comap::Pose2<Scalar> identity;
  for (int trial = 0; trial < 200; ++trial) {
    CAPTURE(trial);
    const auto pose = comap::test::randomPose2<Scalar>(rng);
    CHECK(comap::test::near(pose * pose.inverse(), identity, tol));
    CHECK(comap::test::near(pose.inverse() * pose, identity, tol));
    CHECK(comap::test::near(pose.inverse().inverse(), pose, tol));
    const auto inv = pose.inverse();
    CHECK(inv.heading > -comap::pi<Scalar>);
    CHECK(inv.heading <= comap::pi<Scalar>);
  }
}

TEST_CASE_TEMPLATE("Pose2 composition is associative and agrees with the action on points", Scalar, float,
                   double) {
  std::mt19937 rng(42);
  const Scalar tol = comap::test::Tolerance<Scalar>::kPose;
  for (int trial = 0; trial < 200; ++trial) {
    CAPTURE(trial);
    const auto a = comap::test::randomPose2<Scalar>(rng);
    const auto b = comap::test::randomPose2<Scalar>(rng);
    const auto c = comap::test::randomPose2<Scalar>(rng);
    const auto p = comap::test::randomPoint<Scalar>(rng);
    CHECK(comap::test::near((a * b) * c, a * (b * c), tol));
    CHECK(comap::test::near((a * b) * p, a * (b * p), tol));
    CHECK(comap::test::near(a.inverse() * (a * p), p, tol));
    const auto ab = a * b;
    CHECK(ab.heading > -comap::pi<Scalar>);
    CHECK(ab.heading <= comap::pi<Scalar>);
  }
}

TEST_CASE_TEMPLATE("Pose2 to and from Isometry2", Scalar, float, double) {
  std::mt19937 rng(42);
  const Scalar tol = comap::test::Tolerance<Scalar>::kPose;
  for (int trial = 0; trial < 200; ++trial) {
    CAPTURE(trial);
    const auto a = comap::test::randomPose2<Scalar>(rng);
    const auto b = comap::test::randomPose2<Scalar>(rng);
    // The matrix written out by hand: [c -s x; s c y; 0 0 1].
    const Scalar c = std::cos(a.heading);
    const Scalar s = std::sin(a.heading);
    Eigen::Matrix<Scalar, 3, 3> expected;
    expected << c, -s, a.x, s, c, a.y, Scalar(0), Scalar(0), Scalar(1);
    CHECK(comap::test::near(a.toIsometry().matrix(), expected, comap::test::Tolerance<Scalar>::kTight));
    // Round trip.
    const auto back = comap::Pose2<Scalar>::fromIsometry(a.toIsometry());
    CHECK(comap::test::near(back, a, tol));
    CHECK(back.heading > -comap::pi<Scalar>);
    CHECK(back.heading <= comap::pi<Scalar>);
    // Composition is the matrix product.
    CHECK(comap::test::near((a * b).toIsometry().matrix(), (a.toIsometry() * b.toIsometry()).matrix(), tol));
    CHECK(comap::test::near(a.inverse().toIsometry().matrix(), a.toIsometry().inverse().matrix(), tol));
    // Action on points agrees.
    const auto p = comap::test::randomPoint<Scalar>(rng);
    CHECK(comap::test::near(a * p, a.toIsometry() * p, tol));
  }
}

TEST_CASE_TEMPLATE("Pose2::fromIsometry reads the heading with atan2 on all four quadrants", Scalar, float,
                   double) {
  const Scalar tol = comap::test::Tolerance<Scalar>::kTight;
  for (const double heading : {0.5, 2.0, -2.0, -0.5, 3.141592653589793}) {
    CAPTURE(heading);
    comap::Isometry2<Scalar> iso = comap::Isometry2<Scalar>::Identity();
    iso.linear() = Eigen::Rotation2D<Scalar>(static_cast<Scalar>(heading)).toRotationMatrix();
    iso.translation() = comap::Vector2<Scalar>(Scalar(0.25), Scalar(-4));
    const auto pose = comap::Pose2<Scalar>::fromIsometry(iso);
    CHECK(std::abs(comap::wrapAngle(static_cast<double>(pose.heading) - heading)) <= static_cast<double>(tol));
    CHECK(pose.x == Scalar(0.25));
    CHECK(pose.y == Scalar(-4));
  }
}

TEST_CASE_TEMPLATE("Pose2::cast keeps the fields", Scalar, float, double) {
  const comap::Pose2<Scalar> pose{Scalar(1.25), Scalar(-0.5), Scalar(0.75)};  // exact in float and double
  const auto as_double = pose.template cast<double>();
  const auto as_float = pose.template cast<float>();
  CHECK(as_double.x == 1.25);
  CHECK(as_double.y == -0.5);
  CHECK(as_double.heading == 0.75);
  CHECK(as_float.x == 1.25f);
  CHECK(as_float.y == -0.5f);
  CHECK(as_float.heading == 0.75f);
}

TEST_CASE_TEMPLATE("Pose2::isFinite flags NaN and Inf in any field", Scalar, float, double) {
  const Scalar nan = std::numeric_limits<Scalar>::quiet_NaN();
  const Scalar inf = std::numeric_limits<Scalar>::infinity();
  CHECK(comap::Pose2<Scalar>{Scalar(1), Scalar(2), Scalar(3)}.isFinite());
  CHECK_FALSE(comap::Pose2<Scalar>{nan, Scalar(2), Scalar(3)}.isFinite());
  CHECK_FALSE(comap::Pose2<Scalar>{Scalar(1), inf, Scalar(3)}.isFinite());
  CHECK_FALSE(comap::Pose2<Scalar>{Scalar(1), Scalar(2), -inf}.isFinite());
  CHECK_FALSE(comap::Pose2<Scalar>{Scalar(1), Scalar(2), nan}.isFinite());
}
}

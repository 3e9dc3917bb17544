#include <comap/core/angles.hpp>

#include "support/error_checks.hpp"
#include "support/geometry_oracles.hpp"
#include "support/random.hpp"
#include "support/tolerance.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <random>
#include <utility>
#include <vector>

namespace {

/// The circular mean's defining property: sum w_i sin(a_i - mean) = 0 and sum w_i cos(a_i - mean) > 0.
/// Returns the two sums, computed in double.
template <typename Scalar>
std::pair<double, double> resultantAround(const std::vector<Scalar>& angles, const std::vector<Scalar>& weights,
                                          Scalar mean) {
  double sum_sin = 0.0;
  double sum_cos = 0.0;
  for (std::size_t i = 0; i < angles.size(); ++i) {
    const double w = weights.empty() ? 1.0 : static_cast<double>(weights[i]);
    sum_sin += w * std::sin(static_cast<double>(angles[i]) - static_cast<double>(mean));
    sum_cos += w * std::cos(static_cast<double>(angles[i]) - static_cast<double>(mean));
  }
  return {sum_sin, sum_cos};
}

}  // namespace

TEST_SUITE("angles") {
TEST_CASE_TEMPLATE("pi is the nearest Scalar to pi", Scalar, float, double) {
  CHECK(comap::pi<Scalar> == std::acos(Scalar(-1)));
  // 3.14159265358979311600 (double), 3.14159274101257324219 (float): within half an ulp of pi, and
  // half an ulp of a number in [2, 4) is epsilon.
  CHECK(std::abs(static_cast<long double>(comap::pi<Scalar>) - 3.141592653589793238462643383279502884L) <=
        static_cast<long double>(std::numeric_limits<Scalar>::epsilon()));
}

TEST_CASE_TEMPLATE("wrapAngle maps pi to pi and -pi to pi", Scalar, float, double) {
  CHECK(comap::wrapAngle(comap::pi<Scalar>) == comap::pi<Scalar>);
  CHECK(comap::wrapAngle(-comap::pi<Scalar>) == comap::pi<Scalar>);
}

TEST_CASE_TEMPLATE("wrapAngle hand-worked values", Scalar, float, double) {
  const Scalar tol = comap::test::pick<Scalar>(1e-5, 1e-12);
  CHECK(comap::wrapAngle(Scalar(0)) == Scalar(0));
  CHECK(comap::wrapAngle(Scalar(1)) == Scalar(1));
  CHECK(comap::wrapAngle(Scalar(-1)) == Scalar(-1));
  // 1 + 2 pi -> 1, -1 - 2 pi -> -1
  CHECK(comap::wrapAngle(Scalar(1) + Scalar(2) * comap::pi<Scalar>) == doctest::Approx(1.0).epsilon(tol));
  CHECK(comap::wrapAngle(Scalar(-1) - Scalar(2) * comap::pi<Scalar>) == doctest::Approx(-1.0).epsilon(tol));
  // 4 - 2 pi = -2.2831853071795862
  CHECK(comap::wrapAngle(Scalar(4)) == doctest::Approx(-2.2831853071795862).epsilon(tol));
  CHECK(comap::wrapAngle(Scalar(-4)) == doctest::Approx(2.2831853071795862).epsilon(tol));
  // 3 pi / 2 -> -pi / 2
  CHECK(comap::wrapAngle(Scalar(1.5) * comap::pi<Scalar>) == doctest::Approx(-1.5707963267948966).epsilon(tol));
  // 100 - 32 pi = -0.5309649148733797 (16 turns)
  CHECK(comap::wrapAngle(Scalar(100)) == doctest::Approx(-0.5309649148733797).epsilon(tol));
  CHECK(comap::wrapAngle(Scalar(-100)) == doctest::Approx(0.5309649148733797).epsilon(tol));
}

TEST_CASE_TEMPLATE("wrapAngle of a non-finite angle is NaN", Scalar, float, double) {
  CHECK(std::isnan(comap::wrapAngle(std::numeric_limits<Scalar>::quiet_NaN())));
  CHECK(std::isnan(comap::wrapAngle(std::numeric_limits<Scalar>::infinity())));
  CHECK(std::isnan(comap::wrapAngle(-std::numeric_limits<Scalar>::infinity())));
}

TEST_CASE_TEMPLATE("wrapAngle lands in (-pi .. pi) and differs from its input by whole turns", Scalar, float,
                   double) {
  std::mt19937 rng(42);
  // Turns counted in double; float inputs up to 1000 rad lose ~k * 1.7e-7 rad to the float 2 pi.
  const double turn_tol = sizeof(Scalar) >= 8 ? 1e-9 : 1e-4;
  for (int trial = 0; trial < 2000; ++trial) {
    CAPTURE(trial);
    const Scalar angle = comap::test::uniform<Scalar>(rng, -1000.0, 1000.0);
    CAPTURE(angle);
    const Scalar wrapped = comap::wrapAngle(angle);
    CHECK(wrapped > -comap::pi<Scalar>);
    CHECK(wrapped <= comap::pi<Scalar>);
    const double turns = (static_cast<double>(angle) - static_cast<double>(wrapped)) / (2.0 * comap::pi<double>);
    CHECK(std::abs(turns - std::round(turns)) <= turn_tol);
    CHECK(comap::wrapAngle(wrapped) == wrapped);  // idempotent
  }
}

TEST_CASE_TEMPLATE("wrapAngle leaves angles already in (-pi .. pi) unchanged", Scalar, float, double) {
  std::mt19937 rng(42);
  for (int trial = 0; trial < 1000; ++trial) {
    CAPTURE(trial);
    const Scalar angle = comap::test::uniform<Scalar>(rng, -3.14159, 3.14159);
    CHECK(comap::wrapAngle(angle) == angle);
  }
}

TEST_CASE_TEMPLATE("studyHeading on the four quadrants and the axes", Scalar, float, double) {
  const Scalar tol = comap::test::pick<Scalar>(1e-5, 1e-12);
  const auto heading_of = [](double theta) {
    return comap::studyHeading(static_cast<Scalar>(std::sin(theta)), static_cast<Scalar>(std::cos(theta)));
  };
  SUBCASE("first quadrant: s > 0, c > 0 -> acos(c)") { CHECK(heading_of(0.5) == doctest::Approx(0.5).epsilon(tol)); }
  SUBCASE("second quadrant: s > 0, c < 0 -> acos(c)") { CHECK(heading_of(2.0) == doctest::Approx(2.0).epsilon(tol)); }
  SUBCASE("third quadrant: s < 0, c < 0 -> 2 pi - acos(c)") {
    CHECK(heading_of(4.0) == doctest::Approx(4.0).epsilon(tol));
  }
  SUBCASE("fourth quadrant: s < 0, c > 0 -> 2 pi - acos(c)") {
    CHECK(heading_of(5.5) == doctest::Approx(5.5).epsilon(tol));
  }
  SUBCASE("axes") {
    CHECK(comap::studyHeading(Scalar(0), Scalar(1)) == Scalar(0));
    CHECK(comap::studyHeading(Scalar(1), Scalar(0)) == doctest::Approx(1.5707963267948966).epsilon(tol));
    CHECK(comap::studyHeading(Scalar(0), Scalar(-1)) == doctest::Approx(3.141592653589793).epsilon(tol));
    CHECK(comap::studyHeading(Scalar(-1), Scalar(0)) == doctest::Approx(4.71238898038469).epsilon(tol));
  }
}

TEST_CASE_TEMPLATE("studyHeading of a NaN sine or cosine is NaN", Scalar, float, double) {
  const Scalar nan = std::numeric_limits<Scalar>::quiet_NaN();
  CHECK(std::isnan(comap::studyHeading(nan, Scalar(0.5))));
  CHECK(std::isnan(comap::studyHeading(Scalar(0.5), nan)));
}

TEST_CASE_TEMPLATE("studyHeading clamps out-of-range sine and cosine", Scalar, float, double) {
  const Scalar tol = comap::test::pick<Scalar>(1e-6, 1e-12);
  // Unclamped, acos(1.2) and acos(-1.5) would be NaN.
  CHECK(comap::studyHeading(Scalar(0.5), Scalar(1.2)) == Scalar(0));
  CHECK(comap::studyHeading(Scalar(-0.3), Scalar(-1.5)) == doctest::Approx(3.141592653589793).epsilon(tol));
  CHECK(comap::studyHeading(Scalar(0.3), Scalar(-1.5)) == doctest::Approx(3.141592653589793).epsilon(tol));
  CHECK(comap::studyHeading(Scalar(-0.2), Scalar(1.0001)) == doctest::Approx(6.283185307179586).epsilon(tol));
  // Only the sign of s matters: s = 2 or -2 gives pi/2 or 3 pi/2 for c = 0.
  CHECK(comap::studyHeading(Scalar(2), Scalar(0)) == doctest::Approx(1.5707963267948966).epsilon(tol));
  CHECK(comap::studyHeading(Scalar(-2), Scalar(0)) == doctest::Approx(4.71238898038469).epsilon(tol));
}

TEST_CASE_TEMPLATE("studyHeading is biased by a sine-cosine pair that is not of unit length", Scalar, float,
                   double) {
  // theta = pi/3 scaled by 1/2: (0.4330127, 0.25) -> acos(0.25) = 1.318116071652818, not 1.0471975511965976.
  const Scalar tol = comap::test::pick<Scalar>(1e-5, 1e-12);
  const Scalar s = Scalar(0.5) * std::sin(comap::pi<Scalar> / Scalar(3));
  const Scalar c = Scalar(0.5) * std::cos(comap::pi<Scalar> / Scalar(3));
  CHECK(comap::studyHeading(s, c) == doctest::Approx(1.318116071652818).epsilon(tol));
  CHECK(std::atan2(s, c) == doctest::Approx(1.0471975511965976).epsilon(tol));
}

TEST_CASE_TEMPLATE("studyHeading inverts sine and cosine on 0 .. 2 pi", Scalar, float, double) {
  std::mt19937 rng(42);
  // acos has an infinite slope at c = +-1: near theta = 0 or pi the error grows to sqrt(2 eps).
  const Scalar tol = comap::test::pick<Scalar>(1e-3, 1e-7);
  for (int trial = 0; trial < 1000; ++trial) {
    CAPTURE(trial);
    const double theta = comap::test::uniform<double>(rng, 0.0, 2.0 * comap::pi<double>);
    CAPTURE(theta);
    const Scalar heading =
        comap::studyHeading(static_cast<Scalar>(std::sin(theta)), static_cast<Scalar>(std::cos(theta)));
    CHECK(heading >= Scalar(0));
    CHECK(heading <= Scalar(2) * comap::pi<Scalar>);
    CHECK(std::abs(comap::wrapAngle(static_cast<double>(heading) - theta)) <= static_cast<double>(tol));
  }
}

TEST_CASE_TEMPLATE("circularMean hand-worked values", Scalar, float, double) {
  const Scalar tol = comap::test::pick<Scalar>(1e-6, 1e-12);
  SUBCASE("two angles: their midpoint") {
    const auto mean = comap::circularMean<Scalar>({Scalar(0.1), Scalar(0.3)});
    REQUIRE(mean);
    CHECK(*mean == doctest::Approx(0.2).epsilon(tol));
  }
  SUBCASE("0 and pi/2: pi/4") {
    const auto mean = comap::circularMean<Scalar>({Scalar(0), comap::pi<Scalar> / Scalar(2)});
    REQUIRE(mean);
    CHECK(*mean == doctest::Approx(0.7853981633974483).epsilon(tol));
  }
  SUBCASE("a single angle outside (-pi, pi] comes back wrapped") {
    const auto mean = comap::circularMean<Scalar>({Scalar(4)});
    REQUIRE(mean);
    CHECK(*mean == doctest::Approx(-2.2831853071795862).epsilon(tol));
  }
  SUBCASE("weights 3 and 1 on 0 and pi/2: atan2(1, 3) = 0.3217505543966422") {
    const auto mean = comap::circularMean<Scalar>({Scalar(0), comap::pi<Scalar> / Scalar(2)}, {Scalar(3), Scalar(1)});
    REQUIRE(mean);
    CHECK(*mean == doctest::Approx(0.3217505543966422).epsilon(tol));
  }
  SUBCASE("a zero weight removes its angle") {
    const auto mean = comap::circularMean<Scalar>({Scalar(0.7), Scalar(-2.0)}, {Scalar(1), Scalar(0)});
    REQUIRE(mean);
    CHECK(*mean == doctest::Approx(0.7).epsilon(tol));
  }
}

TEST_CASE_TEMPLATE("circularMean of angles around 0 or 2 pi is ~0 where the arithmetic mean is ~pi", Scalar, float,
                   double) {
  const Scalar two_pi = Scalar(2) * comap::pi<Scalar>;
  const std::vector<Scalar> angles = {Scalar(0.1), Scalar(0.2), two_pi - Scalar(0.1), two_pi - Scalar(0.2)};
  Scalar arithmetic = Scalar(0);
  for (const Scalar a : angles) arithmetic += a / Scalar(angles.size());
  const auto mean = comap::circularMean(angles);
  REQUIRE(mean);
  CHECK(std::abs(*mean) <= comap::test::pick<Scalar>(1e-6, 1e-12));
  CHECK(std::abs(comap::wrapAngle(*mean - arithmetic)) >= Scalar(3.1));  // the naive mean points the other way
}

TEST_CASE_TEMPLATE("circularMean satisfies its defining property on random clusters", Scalar, float, double) {
  std::mt19937 rng(42);
  const double tol = sizeof(Scalar) >= 8 ? 1e-9 : 1e-5;
  for (int trial = 0; trial < 200; ++trial) {
    CAPTURE(trial);
    const double centre = comap::test::uniform<double>(rng, -3.14159, 3.14159);
    const int n = 2 + trial % 9;
    std::vector<Scalar> angles;
    std::vector<Scalar> weights;
    for (int i = 0; i < n; ++i) {
      // Offsets within +-1 rad, each angle shifted by a random whole number of turns.
      const double turns = std::floor(comap::test::uniform<double>(rng, -3.0, 3.0));
      angles.push_back(static_cast<Scalar>(centre + comap::test::uniform<double>(rng, -1.0, 1.0) +
                                           2.0 * comap::pi<double> * turns));
      weights.push_back(comap::test::uniform<Scalar>(rng, 0.1, 2.0));
    }
    for (const bool weighted : {false, true}) {
      CAPTURE(weighted);
      const std::vector<Scalar> w = weighted ? weights : std::vector<Scalar>{};
      const auto mean = comap::circularMean(angles, w);
      REQUIRE(mean);
      CHECK(*mean > -comap::pi<Scalar>);
      CHECK(*mean <= comap::pi<Scalar>);
      const auto [sum_sin, sum_cos] = resultantAround(angles, w, *mean);
      CHECK(std::abs(sum_sin) <= tol * n);
      CHECK(sum_cos > 0.0);
      CHECK(std::abs(comap::wrapAngle(static_cast<double>(*mean) - centre)) < 1.0);
    }
  }
}

TEST_CASE_TEMPLATE("circularMean with integer weights equals the mean of repeated angles", Scalar, float, double) {
  std::mt19937 rng(42);
  const Scalar tol = comap::test::pick<Scalar>(1e-5, 1e-12);
  for (int trial = 0; trial < 100; ++trial) {
    CAPTURE(trial);
    const Scalar a = comap::test::uniform<Scalar>(rng, -3.0, 3.0);
    const Scalar b = a + comap::test::uniform<Scalar>(rng, -2.0, 2.0);
    const auto weighted = comap::circularMean<Scalar>({a, b}, {Scalar(3), Scalar(1)});
    const auto repeated = comap::circularMean<Scalar>({a, a, a, b});
    REQUIRE(weighted);
    REQUIRE(repeated);
    CHECK(std::abs(comap::wrapAngle(*weighted - *repeated)) <= tol);
  }
}

TEST_CASE_TEMPLATE("circularMean is equivariant under rotation", Scalar, float, double) {
  std::mt19937 rng(42);
  const Scalar tol = comap::test::pick<Scalar>(2e-5, 1e-11);
  for (int trial = 0; trial < 100; ++trial) {
    CAPTURE(trial);
    const Scalar shift = comap::test::uniform<Scalar>(rng, -10.0, 10.0);
    std::vector<Scalar> angles;
    std::vector<Scalar> shifted;
    for (int i = 0; i < 5; ++i) {
      angles.push_back(comap::test::uniform<Scalar>(rng, -1.0, 1.0));
      shifted.push_back(angles.back() + shift);
    }
    const auto mean = comap::circularMean(angles);
    const auto mean_shifted = comap::circularMean(shifted);
    REQUIRE(mean);
    REQUIRE(mean_shifted);
    CHECK(std::abs(comap::wrapAngle(*mean_shifted - (*mean + shift))) <= tol);
  }
}

TEST_CASE_TEMPLATE("circularMean errors", Scalar, float, double) {
  const Scalar nan = std::numeric_limits<Scalar>::quiet_NaN();
  const Scalar inf = std::numeric_limits<Scalar>::infinity();
  SUBCASE("kEmptyInput") {
    const auto mean = comap::circularMean<Scalar>({});
    CHECK(comap::test::errorOf(mean) == comap::Error::kEmptyInput);
    const auto weighted = comap::circularMean<Scalar>({}, {Scalar(1)});
    CHECK(comap::test::errorOf(weighted) == comap::Error::kEmptyInput);
  }
  SUBCASE("kNonFiniteInput") {
    for (const Scalar bad : {nan, inf, -inf}) {
      CAPTURE(bad);
      const auto mean = comap::circularMean<Scalar>({Scalar(0.1), bad});
      CHECK(comap::test::errorOf(mean) == comap::Error::kNonFiniteInput);
    }
  }
  SUBCASE("kInvalidWeight") {
    const std::vector<Scalar> angles = {Scalar(0.1), Scalar(0.2)};
    for (const std::vector<Scalar>& weights : std::vector<std::vector<Scalar>>{
             {Scalar(1), Scalar(-0.5)},         // negative
             {Scalar(1), nan},                  // NaN
             {inf, Scalar(1)},                  // infinite
             {Scalar(0), Scalar(0)},            // all zero
             {Scalar(1)},                       // too few
             {Scalar(1), Scalar(1), Scalar(1)}  // too many
         }) {
      CAPTURE(weights.size());
      const auto mean = comap::circularMean(angles, weights);
      CHECK(comap::test::errorOf(mean) == comap::Error::kInvalidWeight);
    }
  }
  SUBCASE("kAmbiguousMean") {
    const Scalar p = comap::pi<Scalar>;
    const auto opposite = comap::circularMean<Scalar>({Scalar(0), p});
    CHECK(comap::test::errorOf(opposite) == comap::Error::kAmbiguousMean);
    const auto opposite_weighted = comap::circularMean<Scalar>({Scalar(0.5), Scalar(0.5) + p}, {Scalar(2), Scalar(2)});
    CHECK(comap::test::errorOf(opposite_weighted) == comap::Error::kAmbiguousMean);
    const auto three = comap::circularMean<Scalar>({Scalar(0), Scalar(2) * p / Scalar(3), Scalar(4) * p / Scalar(3)});
    CHECK(comap::test::errorOf(three) == comap::Error::kAmbiguousMean);
    // Unequal weights break the tie: {0, pi} weighted 2:1 points to 0.
    const auto tie_broken = comap::circularMean<Scalar>({Scalar(0), p}, {Scalar(2), Scalar(1)});
    REQUIRE(tie_broken);
    CHECK(std::abs(*tie_broken) <= comap::test::pick<Scalar>(1e-6, 1e-12));
  }
}

TEST_CASE_TEMPLATE("atan2ByAtan is atan2 to an ulp or two, in every octant and on the axes", Scalar, float, double) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const Scalar ulp = std::numeric_limits<Scalar>::epsilon() * comap::pi<Scalar>;
  for (int trial = 0; trial < 20000; ++trial) {
    const Scalar y = Scalar(unit(rng)), x = Scalar(unit(rng));
    if (y == Scalar(0) && x == Scalar(0)) continue;
    CHECK(std::abs(comap::atan2ByAtan(y, x) - std::atan2(y, x)) <= Scalar(2) * ulp);
  }
  CHECK(comap::atan2ByAtan(Scalar(0), Scalar(1)) == Scalar(0));
  CHECK(comap::atan2ByAtan(Scalar(1), Scalar(0)) == comap::pi<Scalar> / Scalar(2));
  CHECK(comap::atan2ByAtan(Scalar(-1), Scalar(0)) == -comap::pi<Scalar> / Scalar(2));
  CHECK(comap::atan2ByAtan(Scalar(0), Scalar(-1)) == comap::pi<Scalar>);
  CHECK(comap::atan2ByAtan(Scalar(1), Scalar(1)) == std::atan2(Scalar(1), Scalar(1)));
  CHECK(comap::atan2ByAtan(Scalar(1e-30), Scalar(-1)) == doctest::Approx(comap::pi<Scalar>));
}
}

#include <comap/core/fusion.hpp>

#include "support/checks.hpp"
#include "support/matrices.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace test = comap::test;

namespace {

template <typename Scalar>
comap::MappedLandmark<Scalar> placement(double x, double y, double xx, double xy, double yy) {
  comap::MappedLandmark<Scalar> placed;
  placed.id = 7;
  placed.p_map = comap::Vector2<Scalar>(Scalar(x), Scalar(y));
  placed.covariance << Scalar(xx), Scalar(xy), Scalar(xy), Scalar(yy);
  return placed;
}

using comap::test::extremeScales;

}  // namespace

TEST_SUITE("fusion") {

TEST_CASE_TEMPLATE("fuseMapped weighs two placements by their information", Scalar, float, double) {
  // x = (1.1 / 0.01 + 0.95 / 0.04) / (1 / 0.01 + 1 / 0.04) = 0.8 * 1.1 + 0.2 * 0.95 = 1.07,
  // y = 0.2 * 1.45 + 0.8 * 1.6 = 1.57, covariance (100 + 25)^-1 I.
  const auto fused = comap::fuseMapped<Scalar>({placement<Scalar>(1.1, 1.45, 0.01, 0, 0.04),
                                                placement<Scalar>(0.95, 1.6, 0.04, 0, 0.01)});
  CHECK(fused.id == 7);
  CHECK(test::near(fused.p_map, comap::Vector2<Scalar>(Scalar(1.07), Scalar(1.57)), Scalar(1e-5)));
  CHECK(test::near(fused.covariance, (comap::Matrix2<Scalar>::Identity() / Scalar(125)).eval(), Scalar(1e-6)));
}

TEST_CASE_TEMPLATE("fuseMapped gives the same mean at every covariance scale", Scalar, float, double) {
  // Correlated covariances, so that the 2x2 determinants matter: (s C)^-1 = C^-1 / s, so the
  // mean does not change and the covariance scales by s.
  const auto a = placement<Scalar>(1.0, 2.0, 0.02, 0.005, 0.01);
  const auto b = placement<Scalar>(1.2, 1.9, 0.01, -0.004, 0.03);
  const auto reference = comap::fuseMapped<Scalar>({a, b});
  for (const Scalar scale : extremeScales<Scalar>()) {
    CAPTURE(scale);
    auto scaled_a = a, scaled_b = b;
    scaled_a.covariance *= scale;
    scaled_b.covariance *= scale;
    const auto fused = comap::fuseMapped<Scalar>({scaled_a, scaled_b});
    CHECK(test::near(fused.p_map, reference.p_map, Scalar(1e-5)));
    REQUIRE(fused.covariance.allFinite());
    CHECK(test::near((fused.covariance / scale).eval(), reference.covariance, Scalar(1e-5)));
  }
}

TEST_CASE_TEMPLATE("fuseMapped gives an unresolvable variance no information", Scalar, float, double) {
  // b's variance along (1, -1) / sqrt(2) is 1e-14 (float) or 1e-17 (double) of the one along
  // (1, 1) / sqrt(2), below what either resolves: its entries come out rank one, exact along a
  // line where it disagrees with a by 6.4 m. That direction gets no information, and along the
  // other b's variance of 1e20 gives next to none, so a stands alone.
  const auto a = placement<Scalar>(1.0, 2.0, 0.01, 0, 0.04);
  const Scalar large = Scalar(1e20);
  const Scalar thin = large * Scalar(1e-12) * (sizeof(Scalar) == sizeof(float) ? Scalar(1e-2) : Scalar(1e-5));
  const Scalar half = (large + thin) / Scalar(2), cross = (large - thin) / Scalar(2);
  const auto b = placement<Scalar>(5.0, -3.0, double(half), double(cross), double(half));
  const auto fused = comap::fuseMapped<Scalar>({a, b});
  CHECK(test::near(fused.p_map, a.p_map, Scalar(1e-6)));
  CHECK(test::near(fused.covariance, a.covariance, Scalar(1e-7)));
}

TEST_CASE_TEMPLATE("fuseMapped leaves out non-finite placements and falls back to the most certain", Scalar, float,
                   double) {
  const Scalar inf = std::numeric_limits<Scalar>::infinity();
  const auto a = placement<Scalar>(1.0, 2.0, 0.01, 0, 0.04);
  auto broken = placement<Scalar>(3.0, 4.0, 0.01, 0, 0.01);
  broken.p_map.x() = std::numeric_limits<Scalar>::quiet_NaN();
  auto infinite = placement<Scalar>(3.0, 4.0, 0.01, 0, 0.01);
  infinite.covariance(0, 0) = inf;
  CHECK(test::near(comap::fuseMapped<Scalar>({broken, a, infinite}).p_map, a.p_map, Scalar(1e-6)));
  CHECK(comap::fuseMapped<Scalar>({broken}).id == broken.id);
  SUBCASE("one placement is itself") {
    const auto alone = comap::fuseMapped<Scalar>({a});
    CHECK(alone.p_map == a.p_map);
    CHECK(alone.covariance == a.covariance);
  }
  SUBCASE("two rank-one covariances along one line: the most certain placement stands") {
    const auto along_x = placement<Scalar>(1.0, 2.0, 1e-2, 0, 0);
    const auto also_along_x = placement<Scalar>(1.5, 2.5, 4e-2, 0, 0);
    const auto fused = comap::fuseMapped<Scalar>({also_along_x, along_x});
    CHECK(fused.p_map == along_x.p_map);
    CHECK(fused.covariance == along_x.covariance);
  }
  SUBCASE("a zero covariance is exact and stands") {
    const auto exact = placement<Scalar>(1.5, 2.5, 0, 0, 0);
    const auto fused = comap::fuseMapped<Scalar>({a, exact});
    CHECK(fused.p_map == exact.p_map);
    CHECK(fused.covariance.isZero(Scalar(0)));
  }
}

}  // TEST_SUITE

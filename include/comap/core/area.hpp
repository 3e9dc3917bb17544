/// @file
/// Area: the region the map must lie in (a simple polygon), and how far and how likely a Gaussian
/// estimate lies outside it; the most likely point inside, with its covariance.
#pragma once

#include <comap/core/angles.hpp>
#include <comap/core/geometry.hpp>
#include <comap/core/instantiation.hpp>
#include <comap/core/measurement.hpp>
#include <comap/core/observation.hpp>
#include <comap/core/result.hpp>
#include <comap/core/small_matrix.hpp>
#include <comap/core/types.hpp>


#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <utility>

namespace comap {

/// The point of the boundary nearest to a query, by the distance the function names.
template <typename Scalar> struct BoundaryPoint {
  Vector2<Scalar> point = Vector2<Scalar>::Zero();  ///< on edge `edge` [m], map frame
  std::size_t edge = 0;    ///< the edge from vertices()[edge] to vertices()[edge + 1] (cyclic)
  Scalar t = Scalar(0);    ///< point = a + t (b - a) on that edge, t in [0, 1]
  Scalar distance = Scalar(0);  ///< Euclidean [m] or Mahalanobis [1], as the function says
};

/// Where a Gaussian estimate (mean m, covariance C) stands with respect to an Area.
template <typename Scalar> struct AreaCheck {
  bool outside = false;  ///< m is outside the area (the boundary counts as inside)
  /// Euclidean distance from m to the boundary [m]: > 0 outside (how far out), < 0 inside (margin).
  Scalar signed_distance = Scalar(0);
  /// min over the boundary of sqrt((p - m)^T C^-1 (p - m)) [1], with the same sign convention.
  Scalar signed_mahalanobis = Scalar(0);
  /// The Gaussian's mass outside the area, integral over the outside of N(p; m, C), in [0, 1].
  Scalar probability_outside = Scalar(0);
};

/// The most likely point of the area for a Gaussian estimate, and its covariance there.
template <typename Scalar> struct ConstrainedEstimate {
  bool constrained = false;  ///< false: the mean was inside and is returned unchanged
  Vector2<Scalar> p_map = Vector2<Scalar>::Zero();       ///< [m]
  Matrix2<Scalar> covariance = Matrix2<Scalar>::Zero();  ///< [m^2]; rank 1 when constrained
  std::size_t edge = 0;  ///< the active edge when constrained (see BoundaryPoint::edge)
};

template <typename Scalar> class Area;

template <typename Scalar> Result<Area<Scalar>> makeArea(const Polygon2<Scalar>& polygon);

namespace detail {

/// (b - a) x (c - a), computed in double: > 0 when c is left of the line from a to b.
template <typename Scalar>
double orientation(const Vector2<Scalar>& a, const Vector2<Scalar>& b, const Vector2<Scalar>& c) {
  const Vector2<detail::Wide<Scalar>> origin(double(a.x()), double(a.y()));
  const Vector2<detail::Wide<Scalar>> ab = b.template cast<double>() - origin;
  const Vector2<detail::Wide<Scalar>> ac = c.template cast<double>() - origin;
  return ab.x() * ac.y() - ab.y() * ac.x();
}

/// Is @p p, collinear with segment [a, b], within its bounding box?
template <typename Scalar>
bool withinBox(const Vector2<Scalar>& a, const Vector2<Scalar>& b, const Vector2<Scalar>& p) {
  return std::min(a.x(), b.x()) <= p.x() && p.x() <= std::max(a.x(), b.x()) && std::min(a.y(), b.y()) <= p.y() &&
         p.y() <= std::max(a.y(), b.y());
}

/// Do closed segments [a, b] and [c, d] share a point (touching and collinear overlap included)?
template <typename Scalar>
bool segmentsIntersect(const Vector2<Scalar>& a, const Vector2<Scalar>& b, const Vector2<Scalar>& c,
                       const Vector2<Scalar>& d) {
  const double o1 = orientation(a, b, c);
  const double o2 = orientation(a, b, d);
  const double o3 = orientation(c, d, a);
  const double o4 = orientation(c, d, b);
  if (((o1 > 0 && o2 < 0) || (o1 < 0 && o2 > 0)) && ((o3 > 0 && o4 < 0) || (o3 < 0 && o4 > 0))) return true;
  return (o1 == 0 && withinBox(a, b, c)) || (o2 == 0 && withinBox(a, b, d)) || (o3 == 0 && withinBox(c, d, a)) ||
         (o4 == 0 && withinBox(c, d, b));
}

/// The point of segment [a, b] nearest to @p p: t = clamp((p - a).(b - a) / |b - a|^2, 0, 1).
template <typename Scalar>
std::pair<Scalar, Vector2<Scalar>> nearestOnSegment(const Vector2<Scalar>& a, const Vector2<Scalar>& b,
                                                    const Vector2<Scalar>& p) {
  const Vector2<Scalar> edge = b - a;
  const Scalar t = std::clamp((p - a).dot(edge) / edge.squaredNorm(), Scalar(0), Scalar(1));
  return {t, a + t * edge};
}

/// Adaptive Simpson quadrature of @p f over [a, b] to absolute tolerance @p tolerance, at most
/// @p depth levels deep; the first four levels are always subdivided.
template <typename Function>
double adaptiveSimpson(const Function& f, double a, double fa, double b, double fb, double m, double fm,
                       double whole, double tolerance, int depth) {
  const double left_mid = 0.5 * (a + m);
  const double right_mid = 0.5 * (m + b);
  const double f_left = f(left_mid);
  const double f_right = f(right_mid);
  const double left = (m - a) / 6.0 * (fa + 4.0 * f_left + fm);
  const double right = (b - m) / 6.0 * (fm + 4.0 * f_right + fb);
  const double difference = left + right - whole;
  if (depth <= 0 || (depth < 16 && std::abs(difference) <= 15.0 * tolerance)) return left + right + difference / 15.0;
  return adaptiveSimpson(f, a, fa, m, fm, left_mid, f_left, left, 0.5 * tolerance, depth - 1) +
         adaptiveSimpson(f, m, fm, b, fb, right_mid, f_right, right, 0.5 * tolerance, depth - 1);
}

/// integral from 0 to psi of exp(-h^2 / (2 cos^2 u)) du, psi in [0, pi/2]: 2 pi T(h, tan psi),
/// T Owen's function (Owen 1956). The integrand peaks at u = 0, which is always sampled.
inline double owenIntegral(double h, double psi) {
  if (psi <= 0.0) return 0.0;
  const double half_h2 = 0.5 * h * h;
  const auto f = [half_h2](double u) {
    const double c = std::cos(u);
    return std::exp(-half_h2 / (c * c));
  };
  const double fa = f(0.0);
  const double fb = f(psi);
  const double m = 0.5 * psi;
  const double fm = f(m);
  const double whole = psi / 6.0 * (fa + 4.0 * fm + fb);
  return adaptiveSimpson(f, 0.0, fa, psi, fb, m, fm, whole, 1e-12, 20);
}

/// @brief Standard normal mass of the triangle (0, a, b), signed by its orientation:
/// (1 / 2 pi) integral over its angle of (1 - exp(-r(theta)^2 / 2)) dtheta, r(theta) the distance
/// to the line ab along theta, = h / cos(psi) with h the line's distance from 0.
inline double signedTriangleMass(double ax, double ay, double bx, double by) {
  // Plain doubles: Eigen expressions in a non-template function cost every file including this one.
  const double ex = bx - ax, ey = by - ay;
  const double length = std::hypot(ex, ey);
  if (!(length > 0.0)) return 0.0;
  const double ux = ex / length, uy = ey / length;
  const double signed_h = ax * uy - ay * ux;  // a x u
  if (signed_h == 0.0) return 0.0;            // 0 on the line: a zero-area triangle
  const double h = std::abs(signed_h);
  const double psi_a = std::atan2(ax * ux + ay * uy, h);
  const double psi_b = std::atan2(bx * ux + by * uy, h);
  // integral from psi_a to psi_b, split at the peak u = 0 (the integrand is even).
  const double exp_part = (psi_a >= 0.0)   ? owenIntegral(h, psi_b) - owenIntegral(h, psi_a)
                          : (psi_b <= 0.0) ? owenIntegral(h, -psi_a) - owenIntegral(h, -psi_b)
                                           : owenIntegral(h, psi_b) + owenIntegral(h, -psi_a);
  const double mass = ((psi_b - psi_a) - exp_part) / (2.0 * pi<double>);
  return signed_h > 0.0 ? mass : -mass;
}

}  // namespace detail

/// @brief A simple polygon (convex or not) the map must lie in, e.g. a room's outer walls.
/// Build it with makeArea(), which validates the polygon. Vertices are kept counter-clockwise.
template <typename Scalar> class Area {
  static_assert(detail::kIsSupportedScalar<Scalar>, "Area needs a floating-point Scalar");

 public:
  /// The polygon's vertices, counter-clockwise (reversed from the input if it was clockwise).
  const Polygon2<Scalar>& vertices() const { return vertices_; }
  std::size_t edgeCount() const { return vertices_.size(); }
  /// Edge i, from vertices()[i] to vertices()[(i + 1) % edgeCount()].
  Segment2<Scalar> edge(std::size_t i) const {
    COMAP_ASSERT(i < vertices_.size());
    return {vertices_[i], vertices_[(i + 1) % vertices_.size()]};
  }
  /// The enclosed surface, by the shoelace formula (1/2) sum x_i y_(i+1) - x_(i+1) y_i [m^2], > 0.
  Scalar surface() const { return surface_; }

  /// @brief Is @p p in the area? The boundary counts as inside (exact orientation tests on the
  /// given coordinates); non-zero winding number otherwise. False for a non-finite point.
  bool contains(const Vector2<Scalar>& p) const {
    if (!p.allFinite()) return false;
    int winding = 0;
    for (std::size_t i = 0; i < vertices_.size(); ++i) {
      const Segment2<Scalar> e = edge(i);
      const double side = detail::orientation(e.a, e.b, p);
      if (side == 0 && detail::withinBox(e.a, e.b, p)) return true;
      if (e.a.y() <= p.y()) {
        if (e.b.y() > p.y() && side > 0) ++winding;
      } else if (e.b.y() <= p.y() && side < 0) {
        --winding;
      }
    }
    return winding != 0;
  }

  /// @brief The boundary point nearest to @p p in Euclidean distance: per edge
  /// t = clamp((p - a).(b - a) / |b - a|^2, 0, 1), the least |a + t (b - a) - p| over edges.
  /// @return kNonFiniteInput for a non-finite point
  Result<BoundaryPoint<Scalar>> nearestBoundaryPoint(const Vector2<Scalar>& p) const {
    if (!p.allFinite()) return Error::kNonFiniteInput;
    BoundaryPoint<Scalar> best;
    best.distance = std::numeric_limits<Scalar>::infinity();
    for (std::size_t i = 0; i < vertices_.size(); ++i) {
      const Segment2<Scalar> e = edge(i);
      const auto [t, point] = detail::nearestOnSegment(e.a, e.b, p);
      const Scalar distance = (point - p).norm();
      if (distance < best.distance) best = {point, i, t, distance};
    }
    return best;
  }

  /// @brief Signed Euclidean distance from @p p to the boundary [m]: > 0 outside, < 0 inside, 0 on it.
  /// @return kNonFiniteInput for a non-finite point
  Result<Scalar> signedDistance(const Vector2<Scalar>& p) const {
    const auto nearest = nearestBoundaryPoint(p);
    if (!nearest) return nearest.error();
    return contains(p) ? Scalar(0) - nearest->distance : nearest->distance;
  }

  /// @brief The boundary point nearest to the mean @p m in Mahalanobis distance
  /// sqrt((p - m)^T C^-1 (p - m)): exact, per edge the quadratic in t is minimized at
  /// t = (b - a)^T C^-1 (m - a) / ((b - a)^T C^-1 (b - a)), clamped to [0, 1] (computed after
  /// whitening by A = informationSqrt(C), where it is the Euclidean nearest point).
  /// @return kNonFiniteInput, kInvalidCovariance (not symmetric positive definite)
  Result<BoundaryPoint<Scalar>> nearestBoundaryPointMahalanobis(const Vector2<Scalar>& m,
                                                                const Matrix2<Scalar>& covariance) const {
    const auto whitened = whiten(m, covariance);
    if (!whitened) return whitened.error();
    return nearestWhitened(*whitened).first;
  }

  /// @brief Where the Gaussian N(m, C) stands: outside flag, signed Euclidean and Mahalanobis
  /// distances to the boundary, and its mass outside the area.
  /// The mass is exact up to quadrature (about 1e-12; float: its rounding): after whitening,
  /// P(inside) = sum over edges of the signed standard-normal mass of the triangle (0, a_i, a_(i+1)),
  /// each (1 / 2 pi) integral (1 - exp(-h^2 / (2 cos^2 psi))) dpsi over the edge's angle, h the
  /// edge line's distance from the mean (the Owen's T integral, adaptive Simpson, in double).
  /// @return kNonFiniteInput, kInvalidCovariance
  Result<AreaCheck<Scalar>> check(const Vector2<Scalar>& m, const Matrix2<Scalar>& covariance) const {
    const auto whitened = whiten(m, covariance);
    if (!whitened) return whitened.error();
    const auto euclidean = nearestBoundaryPoint(m);
    if (!euclidean) return euclidean.error();
    const BoundaryPoint<Scalar> mahalanobis = nearestWhitened(*whitened).first;
    AreaCheck<Scalar> result;
    result.outside = !contains(m);
    // 0 - d, not -d: a mean on the boundary gets +0, not -0.
    result.signed_distance = result.outside ? euclidean->distance : Scalar(0) - euclidean->distance;
    result.signed_mahalanobis = result.outside ? mahalanobis.distance : Scalar(0) - mahalanobis.distance;
    double mass_inside = 0.0;
    const auto& w = whitened->vertices;
    for (std::size_t i = 0; i < w.size(); ++i) {
      const auto& next = w[(i + 1) % w.size()];
      mass_inside += detail::signedTriangleMass(w[i].x(), w[i].y(), next.x(), next.y());
    }
    result.probability_outside = static_cast<Scalar>(std::clamp(1.0 - mass_inside, 0.0, 1.0));
    return result;
  }

  /// @brief The most likely point of the area for N(m, C) and its covariance there.
  /// @note The point is on the boundary up to rounding (exactly for axis-parallel edges), so
  /// contains() may say false for it on a slanted edge.
  /// Inside (or on the boundary): m and C unchanged, constrained = false. Outside: the point p* of
  /// nearestBoundaryPointMahalanobis(); the active constraint is the line through p* tangent to the
  /// Mahalanobis ellipse there, normal n = C^-1 (m - p*) (the edge's own normal when p* is inside
  /// an edge). As equality-constrained least squares on n^T p = n^T p*:
  /// C' = C - C n (n^T C n)^-1 n^T C = C - (m - p*)(m - p*)^T / d^2, d the Mahalanobis distance:
  /// zero variance along n, unchanged variance along the constraint line given the rest.
  /// @return kNonFiniteInput, kInvalidCovariance
  Result<ConstrainedEstimate<Scalar>> constrain(const Vector2<Scalar>& m, const Matrix2<Scalar>& covariance) const {
    const auto whitened = whiten(m, covariance);
    if (!whitened) return whitened.error();
    ConstrainedEstimate<Scalar> result;
    result.p_map = m;
    result.covariance = covariance;
    if (contains(m)) return result;
    const auto [nearest, q] = nearestWhitened(*whitened);
    const Vector2<detail::Wide<Scalar>> direction = q.normalized();  // whitened (p* - m) / d
    using Real = detail::Wide<Scalar>;
    Matrix2<Real> projector;  // I - d d^T
    projector << Real(1) - direction.x() * direction.x(), -direction.x() * direction.y(),
        -direction.x() * direction.y(), Real(1) - direction.y() * direction.y();
    const Matrix2<Real> constrained = congruence(Matrix2<Real>(whitened->factor), projector);
    result.constrained = true;
    result.p_map = nearest.point;
    result.covariance = constrained.template cast<Scalar>();
    result.edge = nearest.edge;
    return result;
  }

 private:
  friend Result<Area<Scalar>> makeArea<Scalar>(const Polygon2<Scalar>& polygon);

  Area(Polygon2<Scalar> vertices, Scalar surface) : vertices_(std::move(vertices)), surface_(surface) {}

  /// The polygon in whitened coordinates w = A (v - m), A = informationSqrt(C), mapped back by
  /// the factor S = covarianceSqrt(C) = A^-1, C = S S^T (in double).
  struct Whitened {
    std::vector<Vector2<detail::Wide<Scalar>>> vertices;
    Matrix2<detail::Wide<Scalar>> factor;  ///< S
  };

  Result<Whitened> whiten(const Vector2<Scalar>& m, const Matrix2<Scalar>& covariance) const {
    if (!m.allFinite() || !covariance.allFinite()) return Error::kNonFiniteInput;
    // Checked at unit scale, so that tiny covariances (float, 1e-18 m^2) do not underflow.
    const Scalar scale = covariance.trace();
    if (!(scale > Scalar(0))) return Error::kInvalidCovariance;
    if (const Status valid = checkCovariance(Matrix2<Scalar>(covariance / scale)); !valid) return valid.error();
    using Real = detail::Wide<Scalar>;
    const Matrix2<Real> root = informationSqrt<Real>(covariance.template cast<Real>());
    Whitened whitened;
    whitened.factor = covarianceSqrt<Real>(covariance.template cast<Real>());
    const Vector2<detail::Wide<Scalar>> mean(double(m.x()), double(m.y()));
    for (const auto& vertex : vertices_) {
      const Real dx = static_cast<Real>(vertex.x()) - mean.x(), dy = static_cast<Real>(vertex.y()) - mean.y();
      whitened.vertices.push_back(product(root, Vector2<Real>(dx, dy)));
    }
    return whitened;
  }

  /// The Euclidean nearest boundary point to 0 in whitened coordinates, mapped back: the
  /// Mahalanobis nearest point (t is invariant under the affine map). Also returns q = A (p* - m).
  std::pair<BoundaryPoint<Scalar>, Vector2<detail::Wide<Scalar>>> nearestWhitened(const Whitened& whitened) const {
    const auto& w = whitened.vertices;
    BoundaryPoint<Scalar> best;
    Vector2<detail::Wide<Scalar>> best_q = Vector2<detail::Wide<Scalar>>::Zero();
    double best_distance = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < w.size(); ++i) {
      const auto [t, q] = detail::nearestOnSegment(w[i], w[(i + 1) % w.size()], Vector2<detail::Wide<Scalar>>::Zero().eval());
      const double distance = q.norm();
      if (distance < best_distance) {
        best_distance = distance;
        best_q = q;
        const Segment2<Scalar> e = edge(i);
        best = {e.a + static_cast<Scalar>(t) * (e.b - e.a), i, static_cast<Scalar>(t), static_cast<Scalar>(distance)};
      }
    }
    return {best, best_q};
  }

  Polygon2<Scalar> vertices_;
  Scalar surface_ = Scalar(0);
};

/// @brief Validate @p polygon and build the Area it bounds (vertices in order, either orientation,
/// the first not repeated).
/// @return kNonFiniteInput (a NaN or Inf coordinate); kInvalidPolygon: fewer than 3 vertices, two
/// vertices equal, two edges that cross or touch other than adjacent edges at their shared vertex
/// (an edge folding back on the previous one included), or zero shoelace area
template <typename Scalar> Result<Area<Scalar>> makeArea(const Polygon2<Scalar>& polygon) {
  static_assert(detail::kIsSupportedScalar<Scalar>, "makeArea needs a floating-point Scalar");
  for (const auto& vertex : polygon) {
    if (!vertex.allFinite()) return Error::kNonFiniteInput;
  }
  const std::size_t n = polygon.size();
  if (n < 3) return Error::kInvalidPolygon;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      if (polygon[i] == polygon[j]) return Error::kInvalidPolygon;
    }
  }
  const auto vertex = [&](std::size_t i) -> const Vector2<Scalar>& { return polygon[i % n]; };
  for (std::size_t i = 0; i < n; ++i) {
    // Adjacent edges (i, i+1) and (i+1, i+2) meet at vertex i+1; they overlap beyond it only when
    // collinear and folding back.
    const Vector2<Scalar>& a = vertex(i);
    const Vector2<Scalar>& b = vertex(i + 1);
    const Vector2<Scalar>& c = vertex(i + 2);
    const Vector2<detail::Wide<Scalar>> to_previous = a.template cast<double>() - b.template cast<double>();
    const Vector2<detail::Wide<Scalar>> to_next = c.template cast<double>() - b.template cast<double>();
    if (detail::orientation(a, b, c) == 0 && to_previous.dot(to_next) > 0) {
      return Error::kInvalidPolygon;
    }
    for (std::size_t j = i + 2; j < n; ++j) {
      if (i == 0 && j == n - 1) continue;  // edges 0 and n-1 are adjacent too (checked above)
      if (detail::segmentsIntersect(a, b, vertex(j), vertex(j + 1))) return Error::kInvalidPolygon;
    }
  }
  double twice_area = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const Vector2<detail::Wide<Scalar>> p = vertex(i).template cast<double>();
    const Vector2<detail::Wide<Scalar>> q = vertex(i + 1).template cast<double>();
    twice_area += p.x() * q.y() - q.x() * p.y();
  }
  if (!(twice_area != 0.0) || !std::isfinite(twice_area)) return Error::kInvalidPolygon;
  Polygon2<Scalar> counter_clockwise = polygon;
  if (twice_area < 0.0) std::reverse(counter_clockwise.begin(), counter_clockwise.end());
  return Area<Scalar>(std::move(counter_clockwise), static_cast<Scalar>(0.5 * std::abs(twice_area)));
}

using Areaf = Area<float>;
using Aread = Area<double>;

}  // namespace comap

#ifdef COMAP_CORE_INSTANCE
namespace comap {
COMAP_CORE_INSTANCE class Area<float>;
COMAP_CORE_INSTANCE class Area<double>;
COMAP_CORE_INSTANCE Result<Area<float>> makeArea(const Polygon2<float>&);
COMAP_CORE_INSTANCE Result<Area<double>> makeArea(const Polygon2<double>&);
}  // namespace comap
#endif

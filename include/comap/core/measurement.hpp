/// @file
/// The measurement primitive every estimator calls: the residual of a landmark observation against
/// a pose and a point, its Jacobians, and its whitening through a scale-safe square root of the
/// covariance (no other code in comap inverts a 2x2 covariance).
#pragma once

#include <comap/core/angles.hpp>
#include <comap/core/pose2.hpp>
#include <comap/core/small_matrix.hpp>
#include <comap/core/types.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace comap {

/// The symmetric eigendecomposition of a 2x2 covariance Sigma = V diag(variances) V^T, with the
/// rounding error each variance carries from its computation.
template <typename Scalar> struct Eigen2 {
  Vector2<Scalar> variances = Vector2<Scalar>::Zero();  ///< ascending
  Matrix2<Scalar> axes = Matrix2<Scalar>::Identity();    ///< V: a rotation, one unit eigenvector per column
  Vector2<Scalar> rounding = Vector2<Scalar>::Zero();    ///< a bound on each variance's rounding error
};

/// @brief The eigendecomposition of the symmetric 2x2 [a b; b d] by one Jacobi rotation (Golub and
/// Van Loan, "Matrix Computations", 4th ed., Algorithm 8.5.1): zeta = (d - a) / (2 b),
/// t = sign(zeta) / (|zeta| + sqrt(1 + zeta^2)), c = 1 / sqrt(1 + t^2), s = t c, variances
/// a - t b and d + t b along (c, -s) and (s, c). Each variance has a relative rounding error of a
/// few eps of |a| + |t b| (resp. |d| + |t b|), so that a diagonal matrix keeps its entries exactly
/// at any condition, where the shifted closed form loses the smaller one. @p covariance must be
/// finite and of moderate scale (divide it by its largest entry first).
template <typename Scalar> Eigen2<Scalar> eigen2(const Matrix2<Scalar>& covariance) {
  const Scalar a = covariance(0, 0), d = covariance(1, 1);
  const Scalar b = Scalar(0.5) * covariance(0, 1) + Scalar(0.5) * covariance(1, 0);
  Scalar t = Scalar(0);  // |t| <= 1
  if (b != Scalar(0)) {
    const Scalar zeta = (d - a) / (Scalar(2) * b);
    const Scalar abs_zeta = std::abs(zeta);
    // sqrt(1 + zeta^2) (hypot without its cost); beyond 1 / sqrt(eps) it is |zeta| to rounding,
    // and zeta^2 would overflow first.
    const Scalar root = abs_zeta < Scalar(1) / std::sqrt(std::numeric_limits<Scalar>::epsilon())
                            ? std::sqrt(Scalar(1) + abs_zeta * abs_zeta)
                            : abs_zeta;
    t = (zeta >= Scalar(0) ? Scalar(1) : Scalar(-1)) / (abs_zeta + root);
  }
  const Scalar c = Scalar(1) / std::sqrt(Scalar(1) + t * t);
  const Scalar s = t * c;
  constexpr Scalar kRounding = Scalar(8) * std::numeric_limits<Scalar>::epsilon();
  Eigen2<Scalar> eigen;
  eigen.variances << a - t * b, d + t * b;
  eigen.rounding << kRounding * (std::abs(a) + std::abs(t * b)), kRounding * (std::abs(d) + std::abs(t * b));
  eigen.axes << c, s, -s, c;
  if (eigen.variances(0) > eigen.variances(1)) {  // ascending, and still a rotation
    std::swap(eigen.variances(0), eigen.variances(1));
    std::swap(eigen.rounding(0), eigen.rounding(1));
    eigen.axes << s, -c, c, s;
  }
  return eigen;
}

/// @brief A square root of the information of a 2x2 covariance: A with A^T A = Sigma^-1, from
/// eigen2() of Sigma / s, s = max |Sigma_ij|: A = diag(1 / sqrt(lambda_k)) V^T / sqrt(s), a
/// rotation and a scaling (det A > 0), so that Sigma of any scale (1e-300 to 1e300) neither
/// underflows nor overflows. A variance that does not exceed its own rounding error (eigen2: a
/// few eps of the entries it came from; negative ones included) gets no information (its row of A
/// is 0): A never claims more than Sigma holds. A diagonal Sigma keeps every variance at any
/// condition; a rotated one whose small variance drowns in the large one's rounding (condition
/// above about 1 / (8 eps): 1e6 in float, 5e14 in double) leaves a gate blind along it. A
/// non-finite or zero Sigma gives A = 0. The whitened residual A e has the squared norm
/// e^T Sigma^-1 e.
template <typename Scalar> Matrix2<Scalar> informationSqrt(const Matrix2<Scalar>& covariance) {
  if (!covariance.allFinite()) return Matrix2<Scalar>::Zero();
  const Scalar scale = covariance.cwiseAbs().maxCoeff();
  if (!(scale > Scalar(0))) return Matrix2<Scalar>::Zero();
  const Eigen2<Scalar> eigen = eigen2<Scalar>(covariance / scale);
  const Scalar root_scale = std::sqrt(scale);
  Matrix2<Scalar> root = Matrix2<Scalar>::Zero();
  for (int k = 0; k < 2; ++k) {
    const Scalar variance = eigen.variances(k);
    if (!(variance > eigen.rounding(k))) continue;
    const Scalar weight = Scalar(1) / (std::sqrt(variance) * root_scale);
    root(k, 0) = eigen.axes(0, k) * weight;
    root(k, 1) = eigen.axes(1, k) * weight;
  }
  return root;
}

/// @brief A square root of a 2x2 covariance, S with S S^T = Sigma: S = V diag(sqrt(lambda_k))
/// sqrt(s) from eigen2() of Sigma / s (s = max |Sigma_ij|; negative rounding variances count as
/// 0; det S >= 0). Where informationSqrt() resolves every direction, S = A^-1: whitening by A and mapping back
/// by S (Area's Mahalanobis geometry). A non-finite or zero Sigma gives S = 0.
template <typename Scalar> Matrix2<Scalar> covarianceSqrt(const Matrix2<Scalar>& covariance) {
  if (!covariance.allFinite()) return Matrix2<Scalar>::Zero();
  const Scalar scale = covariance.cwiseAbs().maxCoeff();
  if (!(scale > Scalar(0))) return Matrix2<Scalar>::Zero();
  const Eigen2<Scalar> eigen = eigen2<Scalar>(covariance / scale);
  Matrix2<Scalar> square;
  for (int k = 0; k < 2; ++k) {
    const Scalar deviation = std::sqrt(std::max(eigen.variances(k), Scalar(0)) * scale);
    square(0, k) = eigen.axes(0, k) * deviation;
    square(1, k) = eigen.axes(1, k) * deviation;
  }
  return square;
}

/// @brief The information Sigma^-1 = A^T A of informationSqrt() (directions rounding cannot
/// resolve get none; a non-finite or zero Sigma gives 0).
template <typename Scalar> Matrix2<Scalar> informationOf(const Matrix2<Scalar>& covariance) {
  return gram(informationSqrt(covariance));
}

/// @brief d^2 = e^T Sigma^-1 e = |A e|^2 with A = informationSqrt(Sigma / s) and e / sqrt(s)
/// (s = max |Sigma_ij|; for a correlation below 0.9995 by the LDL^T of Sigma / s, else as
/// sum_k (v_k . e)^2 / lambda_k from eigen2()), so that neither a tiny or huge Sigma nor a large e overflows. Never NaN: a
/// non-finite Sigma (no information) gives 0, whatever e is; a zero Sigma gives 0 for e = 0 and
/// +inf otherwise; an e that overflows gives +inf.
template <typename Scalar> Scalar mahalanobisSquared(const Vector2<Scalar>& difference, const Matrix2<Scalar>& covariance) {
  constexpr Scalar kInfinity = std::numeric_limits<Scalar>::infinity();
  if (!covariance.allFinite()) return Scalar(0);
  const Scalar scale = covariance.cwiseAbs().maxCoeff();
  if (!(scale > Scalar(0))) return difference.isZero(Scalar(0)) ? Scalar(0) : kInfinity;
  const Scalar inverse_root_scale = Scalar(1) / std::sqrt(scale);
  const Scalar ex = difference.x() * inverse_root_scale, ey = difference.y() * inverse_root_scale;
  const Matrix2<Scalar> scaled = covariance / scale;
  const Scalar a = scaled(0, 0), b = Scalar(0.5) * (scaled(0, 1) + scaled(1, 0)), d = scaled(1, 1);
  if (a > Scalar(0)) {
    // Correlation below 0.9995 (Schur complement above 1e-3 of d): the LDL^T form
    // e_x^2 / a + (e_y - b / a e_x)^2 / (d - b^2 / a) is exact to a few hundred eps, and cheaper.
    const Scalar schur = d - b * b / a;
    if (schur > Scalar(1e-3) * d) {
      const Scalar y = ey - b / a * ex;
      const Scalar d2 = ex * ex / a + y * y / schur;
      return std::isnan(d2) ? kInfinity : d2;
    }
  }
  // Otherwise sum_k (v_k . e)^2 / (s lambda_k) over the directions informationSqrt() resolves:
  // |A e|^2 without A's square roots.
  const Eigen2<Scalar> eigen = eigen2<Scalar>(scaled);
  Scalar d2 = Scalar(0);
  for (int k = 0; k < 2; ++k) {
    if (!(eigen.variances(k) > eigen.rounding(k))) continue;
    const Scalar projection = eigen.axes(0, k) * ex + eigen.axes(1, k) * ey;
    d2 += projection * projection / eigen.variances(k);
  }
  return std::isnan(d2) ? kInfinity : d2;
}

/// @brief The residual of the landmark observation model l = R^T (p - t) + n, n ~ N(0, Sigma),
/// of a robot at pose (t, heading) that sees the map point p at l in its frame, and its Jacobians
/// (notes/estimation.md, section 3.3). Everything else (the Fisher information, the gates, the
/// projection of a point and its covariance, the joint problem) is built from these.
template <typename Scalar> struct PointResidual {
  Vector2<Scalar> error = Vector2<Scalar>::Zero();      ///< e = R^T (p - t) - l [m], robot frame
  Vector2<Scalar> predicted = Vector2<Scalar>::Zero();  ///< q = R^T (p - t): p as the pose predicts it
  /// de / d(t_x, t_y, heading) = [-R^T | -S q], S = [0 -1; 1 0] (so -S q = (q_y, -q_x))
  Eigen::Matrix<Scalar, 2, 3> d_pose = Eigen::Matrix<Scalar, 2, 3>::Zero();
  Matrix2<Scalar> d_point = Matrix2<Scalar>::Zero();    ///< de / dp = R^T
};

/// @brief PointResidual of a robot at @p T_map_robot, whose heading has the cosine @p c and the
/// sine @p s (computed once for the many residuals of one pose), that sees the map point @p p_map
/// at @p p_robot.
template <typename Scalar>
PointResidual<Scalar> pointResidual(const Pose2<Scalar>& T_map_robot, Scalar c, Scalar s, const Vector2<Scalar>& p_map,
                                    const Vector2<Scalar>& p_robot) {
  const Scalar dx = p_map.x() - T_map_robot.x;
  const Scalar dy = p_map.y() - T_map_robot.y;
  PointResidual<Scalar> residual;
  residual.predicted = Vector2<Scalar>(c * dx + s * dy, c * dy - s * dx);
  residual.error = Vector2<Scalar>(residual.predicted.x() - p_robot.x(), residual.predicted.y() - p_robot.y());
  residual.d_point << c, s, -s, c;  // R^T
  residual.d_pose << -c, -s, residual.predicted.y(), s, -c, -residual.predicted.x();
  return residual;
}

/// @brief PointResidual of a robot at @p T_map_robot that sees the map point @p p_map at
/// @p p_robot.
template <typename Scalar>
PointResidual<Scalar> pointResidual(const Pose2<Scalar>& T_map_robot, const Vector2<Scalar>& p_map,
                                    const Vector2<Scalar>& p_robot) {
  return pointResidual(T_map_robot, std::cos(T_map_robot.heading), std::sin(T_map_robot.heading), p_map, p_robot);
}

/// @brief The covariance of PointResidual::error: Sigma = cov_robot + R^T cov_map R, the
/// observation's noise and the map point's own uncertainty seen from the robot (cov_map zero for
/// a surveyed landmark or when p is a variable of the problem).
template <typename Scalar>
Matrix2<Scalar> pointResidualCovariance(const Pose2<Scalar>& T_map_robot, const Matrix2<Scalar>& cov_robot,
                                        const Matrix2<Scalar>& cov_map) {
  if (cov_map(0, 0) == Scalar(0) && cov_map(0, 1) == Scalar(0) && cov_map(1, 0) == Scalar(0) && cov_map(1, 1) == Scalar(0)) {
    return cov_robot;
  }
  const Scalar c = std::cos(T_map_robot.heading);
  const Scalar s = std::sin(T_map_robot.heading);
  Matrix2<Scalar> rotation_t;
  rotation_t << c, s, -s, c;
  const Matrix2<Scalar> seen = congruence(rotation_t, cov_map);  // R^T cov_map R
  Matrix2<Scalar> sum;
  sum << cov_robot(0, 0) + seen(0, 0), cov_robot(0, 1) + seen(0, 1), cov_robot(1, 0) + seen(1, 0),
      cov_robot(1, 1) + seen(1, 1);
  return sum;
}

/// A PointResidual whitened by a square root A of its information: z = A e, with Jacobians A J.
/// |z|^2 is the squared Mahalanobis residual; sums of d_pose^T d_pose are Fisher information.
template <typename Scalar> struct WhitenedResidual {
  Vector2<Scalar> z = Vector2<Scalar>::Zero();
  Eigen::Matrix<Scalar, 2, 3> d_pose = Eigen::Matrix<Scalar, 2, 3>::Zero();
  Matrix2<Scalar> d_point = Matrix2<Scalar>::Zero();
};

/// @brief @p residual whitened by @p sqrt_information (informationSqrt() of its covariance).
template <typename Scalar>
WhitenedResidual<Scalar> whiten(const PointResidual<Scalar>& residual, const Matrix2<Scalar>& sqrt_information) {
  return {product(sqrt_information, residual.error), product(sqrt_information, residual.d_pose),
          product(sqrt_information, residual.d_point)};
}

/// @brief The whitened residual of an observation at @p p_robot (covariance @p cov_robot) of the
/// map point @p p_map (covariance @p cov_map) from @p T_map_robot: whiten(pointResidual(),
/// informationSqrt(pointResidualCovariance())).
template <typename Scalar>
WhitenedResidual<Scalar> whitenedPointResidual(const Pose2<Scalar>& T_map_robot, const Vector2<Scalar>& p_map,
                                               const Vector2<Scalar>& p_robot, const Matrix2<Scalar>& cov_robot,
                                               const Matrix2<Scalar>& cov_map) {
  return whiten(pointResidual(T_map_robot, p_map, p_robot),
                informationSqrt(pointResidualCovariance(T_map_robot, cov_robot, cov_map)));
}

/// The Gauss-Newton normal equations of a pose from whitened point residuals: cost sum |z_i|^2,
/// information sum J_i^T J_i and gradient sum J_i^T z_i of the pose Jacobians J_i, and the plain
/// sum |e_i|^2 (for the rms residual).
template <typename Scalar> struct PoseNormalEquations {
  Scalar cost = Scalar(0);
  Scalar squared_error = Scalar(0);
  Scalar i00 = Scalar(0), i01 = Scalar(0), i02 = Scalar(0), i11 = Scalar(0), i12 = Scalar(0), i22 = Scalar(0);
  Vector3<Scalar> gradient = Vector3<Scalar>::Zero();

  Matrix3<Scalar> information() const {
    Matrix3<Scalar> result;
    result << i00, i01, i02, i01, i11, i12, i02, i12, i22;
    return result;
  }
};

/// @brief Adds whiten(pointResidual(T, c, s, p_map, p_robot), sqrt_information) to @p equations
/// (z = A e, J = A [-R^T | (q_y, -q_x)]), coefficient by coefficient: the same numbers as
/// whitenedPointResidual's, without its intermediate matrices, for the loops that are a pose
/// solver's time.
template <typename Scalar>
void addWhitenedResidual(PoseNormalEquations<Scalar>& equations, const Pose2<Scalar>& T_map_robot, Scalar c, Scalar s,
                         const Vector2<Scalar>& p_map, const Vector2<Scalar>& p_robot,
                         const Matrix2<Scalar>& sqrt_information) {
  const Scalar dx = p_map.x() - T_map_robot.x, dy = p_map.y() - T_map_robot.y;
  const Scalar qx = c * dx + s * dy, qy = c * dy - s * dx;  // q = R^T (p - t)
  const Scalar ex = qx - p_robot.x(), ey = qy - p_robot.y();
  equations.squared_error += ex * ex + ey * ey;
  for (int r = 0; r < 2; ++r) {
    const Scalar a0 = sqrt_information(r, 0), a1 = sqrt_information(r, 1);
    const Scalar z = a0 * ex + a1 * ey;
    const Scalar j0 = -a0 * c + a1 * s, j1 = -a0 * s - a1 * c, j2 = a0 * qy - a1 * qx;
    equations.cost += z * z;
    equations.i00 += j0 * j0;
    equations.i01 += j0 * j1;
    equations.i02 += j0 * j2;
    equations.i11 += j1 * j1;
    equations.i12 += j1 * j2;
    equations.i22 += j2 * j2;
    equations.gradient(0) += j0 * z;
    equations.gradient(1) += j1 * z;
    equations.gradient(2) += j2 * z;
  }
}

/// @brief Adds the whitened heading residual of an oriented correspondence to @p equations:
/// z = wrap(heading + yaw_robot - yaw_map) / sigma, J = (0, 0, 1 / sigma), sigma^2 = yaw_variance
/// (the landmark's yaw in the robot frame is yaw_map - heading). Nothing for one not oriented.
template <typename Scalar, typename Oriented>
void addHeadingResidual(PoseNormalEquations<Scalar>& equations, Scalar heading, const Oriented& c) {
  if (!c.oriented) return;
  const Scalar inverse_variance = Scalar(1) / c.yaw_variance;
  const Scalar error = wrapAngle(heading + c.yaw_robot - c.yaw_map);
  equations.cost += error * error * inverse_variance;
  equations.i22 += inverse_variance;
  equations.gradient(2) += error * inverse_variance;
}

}  // namespace comap

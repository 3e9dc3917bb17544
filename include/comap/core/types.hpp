/// @file
/// Fixed-size Eigen aliases and the landmark id type shared by every comap header.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <type_traits>
#include <utility>

namespace comap {

template <typename Scalar> using Vector2 = Eigen::Matrix<Scalar, 2, 1>;
template <typename Scalar> using Vector3 = Eigen::Matrix<Scalar, 3, 1>;
template <typename Scalar> using Matrix2 = Eigen::Matrix<Scalar, 2, 2>;
template <typename Scalar> using Matrix3 = Eigen::Matrix<Scalar, 3, 3>;
template <typename Scalar> using Matrix4 = Eigen::Matrix<Scalar, 4, 4>;
template <typename Scalar> using Isometry2 = Eigen::Transform<Scalar, 2, Eigen::Isometry>;
template <typename Scalar> using Isometry3 = Eigen::Transform<Scalar, 3, Eigen::Isometry>;

/// Number printed on a fiducial (Naomark id, AprilTag id, barcode). NAOqi uses 0 for "no mark".
using LandmarkId = std::int64_t;

namespace detail {
template <typename Scalar>
inline constexpr bool kIsSupportedScalar = std::is_floating_point_v<Scalar>;

/// The type a Scalar computation accumulates in where float would lose too much: double, for float
/// and double. A dependent name, so that a template computing in it is compiled only when it is
/// instantiated (Eigen::Vector2d in a template body is compiled wherever the header is included).
template <typename Scalar> using Wide = decltype(std::declval<Scalar>() + std::declval<double>());
}  // namespace detail

}  // namespace comap

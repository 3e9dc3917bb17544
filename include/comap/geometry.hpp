/// @file
/// Plane geometry of the mapped area: wall segments and the area's boundary polygon.
#pragma once

#include <comap/types.hpp>

#include <vector>

namespace comap {

/// A straight wall or boundary piece from @p a to @p b in the map frame [m].
template <typename Scalar> struct Segment2 {
  Vector2<Scalar> a = Vector2<Scalar>::Zero();
  Vector2<Scalar> b = Vector2<Scalar>::Zero();
};

/// A simple polygon given by its vertices in order (either orientation), not repeating the first.
template <typename Scalar> using Polygon2 = std::vector<Vector2<Scalar>>;

}  // namespace comap

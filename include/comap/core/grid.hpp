/// @file
/// Grid2: values on a regular grid of map cells, what a planner computes and a heat map draws.
#pragma once

#include <comap/core/types.hpp>

#include <cstddef>
#include <vector>

namespace comap {

/// @brief Values on a regular grid of map cells. Cell (column, row) covers
/// [x0 + column dx, x0 + (column + 1) dx] x [y0 + row dy, y0 + (row + 1) dy], (x0, y0) = min_corner,
/// (dx, dy) = cell_size; row 0 is the lowest y. values[row * columns + column]; NaN: no value
/// (e.g. not localizable there).
template <typename Scalar> struct Grid2 {
  Vector2<Scalar> min_corner = Vector2<Scalar>::Zero();  ///< lower-left corner of cell (0, 0) [m]
  Vector2<Scalar> cell_size = Vector2<Scalar>::Ones();   ///< (dx, dy) > 0 [m]
  int columns = 0;
  int rows = 0;
  std::vector<Scalar> values;

  /// Centre of cell (column, row) in the map frame [m]: where a planner evaluates it.
  Vector2<Scalar> cellCentre(int column, int row) const {
    return {min_corner.x() + (Scalar(column) + Scalar(0.5)) * cell_size.x(),
            min_corner.y() + (Scalar(row) + Scalar(0.5)) * cell_size.y()};
  }

  /// The value of cell (column, row), which must lie inside the grid.
  Scalar& at(int column, int row) {
    return values[static_cast<std::size_t>(row) * static_cast<std::size_t>(columns) + static_cast<std::size_t>(column)];
  }
  const Scalar& at(int column, int row) const {
    return values[static_cast<std::size_t>(row) * static_cast<std::size_t>(columns) + static_cast<std::size_t>(column)];
  }
};

}  // namespace comap

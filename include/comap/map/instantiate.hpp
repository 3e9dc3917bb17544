/// @file
/// The float and double instances of the map layer's heaviest templates (core/instantiation.hpp):
/// compile this in one file of a program built with COMAP_EXTERN_TEMPLATES, a file that holds
/// nothing else.
#pragma once

#ifdef COMAP_INSTANTIATION_CONFIGURED
#error "comap/map/instantiate.hpp must come first, in a file of its own (see core/instantiation.hpp)"
#endif
#define COMAP_INSTANTIATE_MAP

#include <comap/map/joint_initialization.hpp>
#include <comap/map/joint_solver.hpp>
#include <comap/map/ekf_localizer.hpp>
#include <comap/map/map_solver.hpp>
#include <comap/map/trajectory_solver.hpp>
#include <comap/map/fixed_lag_smoother.hpp>

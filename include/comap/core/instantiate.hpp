/// @file
/// The float and double instances of the core layer's heaviest templates (core/instantiation.hpp):
/// compile this in one file of a program built with COMAP_EXTERN_TEMPLATES, a file that holds
/// nothing else.
#pragma once

#ifdef COMAP_INSTANTIATION_CONFIGURED
#error "comap/core/instantiate.hpp must come first, in a file of its own (see core/instantiation.hpp)"
#endif
#define COMAP_INSTANTIATE_CORE

#include <comap/core/area.hpp>
#include <comap/core/crlb.hpp>
#include <comap/core/fusion.hpp>
#include <comap/core/ml_pose_solver.hpp>
#include <comap/core/odometry.hpp>
#include <comap/core/odometry_chain.hpp>
#include <comap/core/odometry_noise_fit.hpp>
#include <comap/core/pose_estimate.hpp>
#include <comap/core/pose_solver.hpp>
#include <comap/core/projection.hpp>
#include <comap/core/robust_pose_solver.hpp>
#include <comap/core/study_pose_solver.hpp>

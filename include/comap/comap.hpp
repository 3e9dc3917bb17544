/// @file
/// Umbrella header: every core header of comap (not io/, sim/ or adapters/).
#pragma once

#include <comap/angles.hpp>
#include <comap/angular_size.hpp>
#include <comap/area.hpp>
#include <comap/correspondence.hpp>
#include <comap/crlb.hpp>
#include <comap/geometry.hpp>
#include <comap/known_landmarks.hpp>
#include <comap/ml_pose_solver.hpp>
#include <comap/naomark.hpp>
#include <comap/observation.hpp>
#include <comap/pose2.hpp>
#include <comap/pose_diagnostics.hpp>
#include <comap/pose_estimate.hpp>
#include <comap/pose_solver.hpp>
#include <comap/projection.hpp>
#include <comap/relative_position.hpp>
#include <comap/result.hpp>
#include <comap/robust_pose_solver.hpp>
#include <comap/shared_map.hpp>
#include <comap/study_pose_solver.hpp>
#include <comap/sweeps.hpp>
#include <comap/transform_chain.hpp>
#include <comap/types.hpp>
#include <comap/version.hpp>

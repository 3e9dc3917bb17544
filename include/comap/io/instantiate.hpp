/// @file
/// The float and double instances of the io layer's heaviest templates (core/instantiation.hpp):
/// compile this in one file of a program built with COMAP_EXTERN_TEMPLATES, a file that holds
/// nothing else.
#pragma once

#ifdef COMAP_INSTANTIATION_CONFIGURED
#error "comap/io/instantiate.hpp must come first, in a file of its own (see core/instantiation.hpp)"
#endif
#define COMAP_INSTANTIATE_IO

#include <comap/io/known_landmarks_csv.hpp>
#include <comap/io/map_csv.hpp>
#include <comap/io/observations_csv.hpp>
#include <comap/io/scenario_csv.hpp>
#include <comap/io/svg_heat_map.hpp>
#include <comap/io/svg_map.hpp>

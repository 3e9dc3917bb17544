/// @file
/// The float and double instances of the sim layer's heaviest templates (core/instantiation.hpp):
/// compile this in one file of a program built with COMAP_EXTERN_TEMPLATES, a file that holds
/// nothing else.
#pragma once

#ifdef COMAP_INSTANTIATION_CONFIGURED
#error "comap/sim/instantiate.hpp must come first, in a file of its own (see core/instantiation.hpp)"
#endif
#define COMAP_INSTANTIATE_SIM

#include <comap/sim/experiment.hpp>
#include <comap/sim/nao_sensor.hpp>
#include <comap/sim/pipeline.hpp>
#include <comap/sim/planner.hpp>

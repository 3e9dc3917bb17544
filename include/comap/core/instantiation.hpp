/// @file
/// Opt-in explicit instantiation of comap's heaviest templates for float and double, so that a
/// program compiles them once instead of in every file that calls them. Define
/// COMAP_EXTERN_TEMPLATES for every file of the program (its headers then declare those instances
/// `extern template`), and compile each layer's instances once: a file holding only
/// `#include <comap/core/instantiate.hpp>` (and map/, io/, sim/ likewise for the layers used; the
/// CMake function comap_add_instances() writes them). COMAP_EXTERN_CORE_TEMPLATES (MAP, IO, SIM)
/// does so for one layer only: a program then compiles only those layers' instances.
/// Without these macros nothing changes: comap stays header-only.
#pragma once

#define COMAP_INSTANTIATION_CONFIGURED

#if defined(COMAP_INSTANTIATE_CORE)
#define COMAP_CORE_INSTANCE template
#elif defined(COMAP_EXTERN_TEMPLATES) || defined(COMAP_EXTERN_CORE_TEMPLATES)
#define COMAP_CORE_INSTANCE extern template
#endif

#if defined(COMAP_INSTANTIATE_MAP)
#define COMAP_MAP_INSTANCE template
#elif defined(COMAP_EXTERN_TEMPLATES) || defined(COMAP_EXTERN_MAP_TEMPLATES)
#define COMAP_MAP_INSTANCE extern template
#endif

#if defined(COMAP_INSTANTIATE_IO)
#define COMAP_IO_INSTANCE template
#elif defined(COMAP_EXTERN_TEMPLATES) || defined(COMAP_EXTERN_IO_TEMPLATES)
#define COMAP_IO_INSTANCE extern template
#endif

#if defined(COMAP_INSTANTIATE_SIM)
#define COMAP_SIM_INSTANCE template
#elif defined(COMAP_EXTERN_TEMPLATES) || defined(COMAP_EXTERN_SIM_TEMPLATES)
#define COMAP_SIM_INSTANCE extern template
#endif

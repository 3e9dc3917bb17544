/// @file
/// comap's version; CMake reads these three lines, so they are the single source.
#pragma once

#define COMAP_VERSION_MAJOR 0
#define COMAP_VERSION_MINOR 1
#define COMAP_VERSION_PATCH 0

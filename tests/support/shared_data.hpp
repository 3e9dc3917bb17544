/// @file
/// The shared real data (the CMake option COMAP_SHARED_DATA_DIR): where MR.CLAM Dataset 7 is, and
/// whether it is there (tests that need it are skipped without it).
#pragma once

#include <filesystem>

namespace comap::test {

inline std::filesystem::path dataset7() {
  return std::filesystem::path(COMAP_SHARED_DATA_DIR) / "mrclam" / "Dataset7";
}

inline bool noDataset7() { return !std::filesystem::exists(dataset7() / "Barcodes.dat"); }

}  // namespace comap::test

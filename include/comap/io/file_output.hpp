/// @file
/// Writing a text file whole or not at all: into a temporary file beside it, then renamed into place.
#pragma once

#include <comap/core/result.hpp>

#include <cstdio>
#include <fstream>
#include <string>

namespace comap::io {

/// @brief Write @p contents to @p path whole or not at all: into `path.tmp`, then rename over path
/// (std::rename replaces an existing file atomically on POSIX file systems).
/// @return kIoError when the temporary file cannot be written or renamed (it is then removed)
inline Status writeFileWhole(const std::string& path, const std::string& contents) {
  const std::string temporary = path + ".tmp";
  {
    std::ofstream file(temporary, std::ios::binary | std::ios::trunc);
    if (!file) return Error::kIoError;
    file.write(contents.data(), static_cast<std::streamsize>(contents.size()));
    file.flush();
    if (!file) {
      file.close();
      std::remove(temporary.c_str());
      return Error::kIoError;
    }
  }
  if (std::rename(temporary.c_str(), path.c_str()) != 0) {
    std::remove(temporary.c_str());
    return Error::kIoError;
  }
  return {};
}

}  // namespace comap::io

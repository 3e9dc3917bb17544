/// @file
/// Writing output files all or nothing: regular files staged beside their target and renamed into
/// place, FIFOs, devices and "-" (standard output) written through.
#pragma once

#include <comap/core/result.hpp>

#include <cerrno>
#include <cstddef>
#include <cstdio>
#include <filesystem>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#if __has_include(<unistd.h>)
#include <unistd.h>
#endif

namespace comap::io {

/// One file to write: where ("-" for standard output) and what.
struct OutputFile {
  std::string path;
  std::string contents;
};

/// What writeOutputs() did.
struct OutputReport {
  std::vector<std::string> written;  ///< paths written, in the order given ("-" for standard output)
  std::string failed;                ///< the path that could not be written; empty when all were
  std::string reason;                ///< why, in words (e.g. "No such file or directory")
  bool ok() const { return failed.empty(); }
};

namespace detail {

/// How one output reaches its file.
enum class OutputRoute {
  kStandardOutput,  ///< "-": written to stdout
  kThrough,         ///< an existing FIFO, device or socket: opened for writing, no temporary
  kReplace,         ///< a regular file, existing or not: staged beside it, then renamed over it
};

/// One output on its way: its route, the file it ends up in and, once staged, its temporary.
struct OutputTarget {
  OutputRoute route = OutputRoute::kReplace;
  std::string target;     ///< kReplace: the final file, symbolic links followed; else the path as given
  std::string identity;   ///< the target made absolute and canonical where it exists, to find one file given twice
  std::string temporary;  ///< kReplace: the staged file while it exists
};

/// The C library's text for errno value @p code, e.g. "No such file or directory".
inline std::string errorText(int code) { return std::generic_category().message(code); }

/// A tag unique to this process for temporary names: ".tmp" and the process id.
inline std::string temporaryTag() {
#if __has_include(<unistd.h>)
  return ".tmp." + std::to_string(static_cast<long long>(::getpid()));
#else
  return ".tmp";
#endif
}

/// @brief Route @p path: "-" is standard output; else follow the symbolic links at its end (a
/// relative link from the link's folder, at most 40 deep, as the kernel does): a regular or
/// missing file is replaced, a directory refused, anything else (FIFO, device, socket) written through.
/// @return false with @p reason set when the path cannot be examined or names a directory
inline bool routeOutput(const std::string& path, OutputTarget& target, std::string& reason) {
  namespace fs = std::filesystem;
  if (path == "-") {
    target.route = OutputRoute::kStandardOutput;
    target.target = target.identity = path;
    return true;
  }
  if (path.empty()) {
    reason = "empty path";
    return false;
  }
  fs::path file(path);
  fs::file_status status;
  for (int links = 0;; ++links) {
    std::error_code error;
    status = fs::symlink_status(file, error);
    if (error && status.type() != fs::file_type::not_found) {
      reason = error.message();
      return false;
    }
    if (status.type() != fs::file_type::symlink) break;
    if (links == 40) {
      reason = errorText(ELOOP);
      return false;
    }
    const fs::path next = fs::read_symlink(file, error);
    if (error) {
      reason = error.message();
      return false;
    }
    file = next.is_absolute() ? next : file.parent_path() / next;
  }
  if (status.type() == fs::file_type::directory) {
    reason = errorText(EISDIR);
    return false;
  }
  const bool replace = status.type() == fs::file_type::regular || status.type() == fs::file_type::not_found;
  target.route = replace ? OutputRoute::kReplace : OutputRoute::kThrough;
  target.target = replace ? file.string() : path;
  std::error_code error;
  fs::path identity = fs::absolute(file, error);
  if (!error) identity = fs::weakly_canonical(identity, error);
  target.identity = error ? file.lexically_normal().string() : identity.string();
  return true;
}

/// @brief Write @p contents to @p file, flush it and, unless it is stdout, close it.
/// @return false with @p reason (errno's text) when a write, the flush or the close failed
inline bool writeAll(std::FILE* file, const std::string& contents, std::string& reason) {
  errno = 0;
  bool good = std::fwrite(contents.data(), 1, contents.size(), file) == contents.size();
  good = std::fflush(file) == 0 && good;
  int code = errno;
  if (file != stdout) {
    const bool closed = std::fclose(file) == 0;
    if (good && !closed) code = errno;
    good = good && closed;
  }
  if (!good) reason = errorText(code != 0 ? code : EIO);
  return good;
}

/// @brief Stage @p contents for @p target: a new file (exclusive create) named target + ".tmp." +
/// process id in the target's folder, with the existing target's permissions.
/// @return false with @p reason when it cannot be created or written (then it is removed)
inline bool stageOutput(OutputTarget& target, const std::string& contents, std::string& reason) {
  namespace fs = std::filesystem;
  for (int attempt = 0; attempt < 100; ++attempt) {
    const std::string candidate = target.target + temporaryTag() + (attempt == 0 ? "" : "." + std::to_string(attempt));
    errno = 0;
    std::FILE* file = std::fopen(candidate.c_str(), "wbx");
    if (file == nullptr) {
      if (errno == EEXIST) continue;
      reason = errorText(errno != 0 ? errno : EIO);
      return false;
    }
    target.temporary = candidate;
    std::error_code error;
    const fs::file_status existing = fs::status(target.target, error);
    if (!error && existing.type() == fs::file_type::regular) {
      fs::permissions(candidate, existing.permissions(), fs::perm_options::replace, error);
    }
    if (!writeAll(file, contents, reason)) {
      std::remove(candidate.c_str());
      target.temporary.clear();
      return false;
    }
    return true;
  }
  reason = errorText(EEXIST);
  return false;
}

/// @brief Write @p contents through to stdout or to the FIFO or device at @p target.
/// @return false with @p reason when it cannot be opened, written, flushed or closed
inline bool writeThrough(const OutputTarget& target, const std::string& contents, std::string& reason) {
  if (target.route == OutputRoute::kStandardOutput) return writeAll(stdout, contents, reason);
  errno = 0;
  std::FILE* file = std::fopen(target.target.c_str(), "wb");
  if (file == nullptr) {
    reason = errorText(errno != 0 ? errno : EIO);
    return false;
  }
  return writeAll(file, contents, reason);
}

/// Remove every staged temporary of @p targets that still exists.
inline void removeTemporaries(std::vector<OutputTarget>& targets) {
  for (OutputTarget& target : targets) {
    if (target.temporary.empty()) continue;
    std::remove(target.temporary.c_str());
    target.temporary.clear();
  }
}

/// @p outputs' paths whose entry in @p done is set, in the order given.
inline std::vector<std::string> writtenPaths(const std::vector<OutputFile>& outputs, const std::vector<bool>& done) {
  std::vector<std::string> paths;
  for (std::size_t k = 0; k < outputs.size(); ++k) {
    if (done[k]) paths.push_back(outputs[k].path);
  }
  return paths;
}

}  // namespace detail

/// @brief Write every output or, as far as the system allows, none. A path given twice (or two
/// paths naming one file) is refused first, nothing written. Then (1) every regular-file target
/// (existing or not; a symbolic link: its final target, so the link stays a link) is staged in a
/// temporary beside it: if any fails, all are removed, nothing written; (2) "-" (standard output)
/// and existing FIFOs, devices and sockets are written through in the given order: if one fails,
/// the temporaries are removed; (3) the temporaries are renamed over their targets (std::rename
/// replaces a file atomically on POSIX file systems) in the given order.
/// @return what was written (in the given order) and, on failure, which path failed and why; only
/// a failed write through (2) or rename (3) leaves earlier outputs written, and the report names them
inline OutputReport writeOutputs(const std::vector<OutputFile>& outputs) {
  OutputReport report;
  const auto fail = [&](const std::string& path, std::string reason) {
    report.failed = path;
    report.reason = std::move(reason);
    return report;
  };
  std::vector<detail::OutputTarget> targets(outputs.size());
  for (std::size_t k = 0; k < outputs.size(); ++k) {
    for (std::size_t j = 0; j < k; ++j) {
      if (outputs[j].path == outputs[k].path) return fail(outputs[k].path, "given twice");
    }
  }
  for (std::size_t k = 0; k < outputs.size(); ++k) {
    std::string reason;
    if (!detail::routeOutput(outputs[k].path, targets[k], reason)) return fail(outputs[k].path, reason);
    for (std::size_t j = 0; j < k; ++j) {
      if (targets[j].identity == targets[k].identity) return fail(outputs[k].path, "the same file as " + outputs[j].path);
    }
  }
  for (std::size_t k = 0; k < outputs.size(); ++k) {
    std::string reason;
    if (targets[k].route == detail::OutputRoute::kReplace && !detail::stageOutput(targets[k], outputs[k].contents, reason)) {
      detail::removeTemporaries(targets);
      return fail(outputs[k].path, reason);
    }
  }
  std::vector<bool> done(outputs.size(), false);
  for (std::size_t k = 0; k < outputs.size(); ++k) {
    std::string reason;
    if (targets[k].route == detail::OutputRoute::kReplace) continue;
    if (!detail::writeThrough(targets[k], outputs[k].contents, reason)) {
      detail::removeTemporaries(targets);
      report.written = detail::writtenPaths(outputs, done);
      return fail(outputs[k].path, reason);
    }
    done[k] = true;
  }
  for (std::size_t k = 0; k < outputs.size(); ++k) {
    if (targets[k].route != detail::OutputRoute::kReplace) continue;
    errno = 0;
    if (std::rename(targets[k].temporary.c_str(), targets[k].target.c_str()) != 0) {
      const std::string reason = detail::errorText(errno != 0 ? errno : EIO);
      detail::removeTemporaries(targets);
      report.written = detail::writtenPaths(outputs, done);
      return fail(outputs[k].path, reason);
    }
    targets[k].temporary.clear();
    done[k] = true;
  }
  report.written = detail::writtenPaths(outputs, done);
  return report;
}

/// @brief @p report in words: "wrote a.csv, b.svg", "cannot write x/y.svg (No such file or
/// directory); nothing written" or "...; wrote only a.csv" ("-" shown as "standard output").
inline std::string describe(const OutputReport& report) {
  const auto shown = [](const std::string& path) { return path == "-" ? std::string("standard output") : path; };
  std::string names;
  for (std::size_t k = 0; k < report.written.size(); ++k) names += (k == 0 ? "" : ", ") + shown(report.written[k]);
  if (report.ok()) return report.written.empty() ? std::string("wrote nothing") : "wrote " + names;
  return "cannot write " + shown(report.failed) + " (" + report.reason + "); " +
         (report.written.empty() ? std::string("nothing written") : "wrote only " + names);
}

/// @brief Write @p contents to @p path whole or not at all: writeOutputs() of one file (a regular
/// file or a symbolic link's target replaced by a rename, a FIFO, a device or "-" written through).
/// @return kIoError when it could not be written (describe(writeOutputs(...)) says why)
inline Status writeFileWhole(const std::string& path, const std::string& contents) {
  if (!writeOutputs({OutputFile{path, contents}}).ok()) return Error::kIoError;
  return {};
}

}  // namespace comap::io

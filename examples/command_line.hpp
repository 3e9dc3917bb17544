// The command line of comap's tools on CLI11: every tool prints its own help text for -h and
// --help (exit 0) and reports a bad command line as "tool: message" and "Try 'tool --help'."
// (exit 2), the same way, whatever CLI11 or the tool itself found wrong.
#pragma once

#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <utility>

namespace tools {

/// The exit status of a bad command line or bad input, in every tool.
inline constexpr int kExitBadInput = 2;

/// @p text as a finite number, the whole of it (no trailing characters), or nothing.
inline std::optional<double> finiteNumber(const std::string& text) {
  if (text.empty()) return std::nullopt;
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size() || !std::isfinite(value)) return std::nullopt;
  return value;
}

class CommandLine {
 public:
  /// @param name the tool's name, the prefix of its messages; @param help its whole --help text
  CommandLine(std::string name, std::string help) : name_(std::move(name)), help_(std::move(help)) {
    app_.name(name_);
    app_.set_help_flag("-h,--help", "print this help and exit");
    app_.formatter_fn([this](const CLI::App*, const std::string&, CLI::AppFormatMode) { return help_; });
    app_.allow_extras();  // reported as unknown options below, in the tools' own words
  }

  CLI::App& app() { return app_; }
  const std::string& name() const { return name_; }

  /// @return the exit status to return at once (0 after --help, kExitBadInput after a bad
  /// command line, reported), or nothing when the tool goes on
  std::optional<int> parse(int argc, char** argv) {
    try {
      app_.parse(argc, argv);
    } catch (const CLI::CallForHelp&) {
      std::fputs(help_.c_str(), stdout);
      return 0;
    } catch (const CLI::ParseError& error) {
      return fail(describe(error));
    }
    for (const std::string& extra : app_.remaining()) {
      return fail(extra.rfind('-', 0) == 0 ? "unknown option '" + extra + "'" : "unexpected argument '" + extra + "'");
    }
    return std::nullopt;
  }

  /// "name: message" and "Try 'name --help'." on stderr. @return kExitBadInput
  int fail(const std::string& message) const {
    std::fprintf(stderr, "%s: %s\nTry '%s --help'.\n", name_.c_str(), message.c_str(), name_.c_str());
    return kExitBadInput;
  }

  /// "name: message" on stderr (a note, a warning, or why a step failed).
  void say(const std::string& message) const { std::fprintf(stderr, "%s: %s\n", name_.c_str(), message.c_str()); }

 private:
  /// CLI11's errors in the words the tools always used.
  static std::string describe(const CLI::ParseError& error) {
    std::string what = error.what();
    if (dynamic_cast<const CLI::ArgumentMismatch*>(&error) != nullptr) {
      const std::size_t colon = what.find(':');
      return "option '" + what.substr(0, colon) + "' needs a value";
    }
    return what;
  }

  std::string name_;
  std::string help_;
  CLI::App app_;
};

}  // namespace tools

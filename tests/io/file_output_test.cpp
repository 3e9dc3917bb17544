#include <comap/io/file_output.hpp>

#include "support/error_checks.hpp"
#include "support/temporary_folder.hpp"

#include <doctest/doctest.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#if __has_include(<unistd.h>) && __has_include(<sys/stat.h>) && __has_include(<sys/socket.h>) && __has_include(<sys/un.h>)
#include <fcntl.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>
#define COMAP_TEST_POSIX_FILES 1
#endif

namespace fs = std::filesystem;
namespace test = comap::test;
using comap::io::OutputFile;
using comap::io::OutputReport;

namespace {

void writeText(const fs::path& path, const std::string& text) {
  std::FILE* file = std::fopen(path.string().c_str(), "wb");
  REQUIRE(file != nullptr);
  REQUIRE(std::fwrite(text.data(), 1, text.size(), file) == text.size());
  REQUIRE(std::fclose(file) == 0);
}

/// Every file under @p folder whose name holds ".tmp" (a temporary left behind).
std::vector<std::string> leftovers(const fs::path& folder) {
  std::vector<std::string> found;
  for (const auto& entry : fs::recursive_directory_iterator(folder)) {
    if (entry.path().filename().string().find(".tmp") != std::string::npos) found.push_back(entry.path().string());
  }
  return found;
}

/// A text larger than a pipe's buffer (64 KiB on Linux), so a FIFO's writer must wait for its reader.
std::string largeText() {
  std::string text;
  for (int line = 0; text.size() < 200000; ++line) text += "line " + std::to_string(line) + ",1.000,2.000\n";
  return text;
}

#ifdef COMAP_TEST_POSIX_FILES
/// Standard output redirected into a file while it lives; text() restores it and returns what was written.
class CapturedStdout {
 public:
  explicit CapturedStdout(fs::path file) : file_(std::move(file)) {
    std::fflush(stdout);
    saved_ = ::dup(STDOUT_FILENO);
    REQUIRE(saved_ >= 0);
    const int target = ::open(file_.string().c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    REQUIRE(target >= 0);
    REQUIRE(::dup2(target, STDOUT_FILENO) == STDOUT_FILENO);
    ::close(target);
  }
  ~CapturedStdout() { restore(); }
  CapturedStdout(const CapturedStdout&) = delete;
  CapturedStdout& operator=(const CapturedStdout&) = delete;

  std::string text() {
    restore();
    return test::readFile(file_);
  }

 private:
  void restore() {
    if (saved_ < 0) return;
    std::fflush(stdout);
    ::dup2(saved_, STDOUT_FILENO);
    ::close(saved_);
    saved_ = -1;
  }

  fs::path file_;
  int saved_ = -1;
};

/// A reader of the FIFO at @p path on its own thread: it opens the FIFO (waiting for a writer) and
/// reads to the end. join() waits for it; should the writer never come, it opens the FIFO through
/// @p alias (a hard link, still the FIFO if the path was replaced) without blocking, to release it.
class FifoReader {
 public:
  FifoReader(const fs::path& path, fs::path alias) : alias_(std::move(alias)) {
    thread_ = std::thread([this, path] {
      const int fd = ::open(path.string().c_str(), O_RDONLY);
      if (fd >= 0) {
        char buffer[4096];
        for (ssize_t n; (n = ::read(fd, buffer, sizeof buffer)) > 0;) text_.append(buffer, static_cast<std::size_t>(n));
        ::close(fd);
      }
      done_ = true;
    });
  }
  ~FifoReader() { join(); }
  FifoReader(const FifoReader&) = delete;
  FifoReader& operator=(const FifoReader&) = delete;

  /// @return what the reader got
  const std::string& join() {
    for (int attempt = 0; !done_ && attempt < 500; ++attempt) {
      const int release = ::open(alias_.string().c_str(), O_WRONLY | O_NONBLOCK);
      if (release >= 0) ::close(release);
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    if (thread_.joinable()) thread_.join();
    return text_;
  }

 private:
  fs::path alias_;
  std::string text_;
  std::atomic<bool> done_{false};
  std::thread thread_;
};

/// A bound UNIX socket at @p path (writing to it fails: sockets are not opened as files).
void makeSocket(const fs::path& path) {
  const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  REQUIRE(fd >= 0);
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  const std::string name = path.string();
  REQUIRE(name.size() < sizeof(address.sun_path));
  name.copy(address.sun_path, name.size());
  REQUIRE(::bind(fd, reinterpret_cast<const sockaddr*>(&address), sizeof(address)) == 0);
  ::close(fd);  // the socket file stays
}
#endif

}  // namespace

TEST_SUITE("io/file_output") {
TEST_CASE("a regular file is created, then replaced whole, with no temporary left") {
  test::TemporaryFolder folder;
  const fs::path path = folder.path() / "map.csv";
  const OutputReport created = comap::io::writeOutputs({OutputFile{path.string(), "first\n"}});
  CHECK(created.ok());
  CHECK(created.written == std::vector<std::string>{path.string()});
  CHECK(test::readFile(path) == "first\n");
  const OutputReport replaced = comap::io::writeOutputs({OutputFile{path.string(), "second, longer\n"}});
  CHECK(replaced.ok());
  CHECK(test::readFile(path) == "second, longer\n");
  CHECK(fs::is_regular_file(fs::symlink_status(path)));
  CHECK(leftovers(folder.path()).empty());
}

TEST_CASE("replacing a file keeps its permissions") {
  test::TemporaryFolder folder;
  const fs::path path = folder.path() / "private.csv";
  writeText(path, "old\n");
  fs::permissions(path, fs::perms::owner_read | fs::perms::owner_write, fs::perm_options::replace);
  REQUIRE(comap::io::writeFileWhole(path.string(), "new\n"));
  CHECK(test::readFile(path) == "new\n");
  CHECK(fs::status(path).permissions() == (fs::perms::owner_read | fs::perms::owner_write));
}

TEST_CASE("through a symbolic link the link stays and its final target is replaced beside it") {
  test::TemporaryFolder folder;
  fs::create_directory(folder.path() / "data");
  fs::create_directory(folder.path() / "links");
  const fs::path target = folder.path() / "data" / "map.csv";
  writeText(target, "old\n");
  // links/latest.csv -> links/hop.csv -> ../data/map.csv: a chain with a relative step.
  fs::create_symlink("../data/map.csv", folder.path() / "links" / "hop.csv");
  fs::create_symlink("hop.csv", folder.path() / "links" / "latest.csv");
  const std::string link = (folder.path() / "links" / "latest.csv").string();
  const OutputReport report = comap::io::writeOutputs({OutputFile{link, "new\n"}});
  CHECK(report.ok());
  CHECK(report.written == std::vector<std::string>{link});
  CHECK(fs::is_symlink(fs::symlink_status(link)));
  CHECK(fs::read_symlink(link) == fs::path("hop.csv"));
  CHECK(fs::is_symlink(fs::symlink_status(folder.path() / "links" / "hop.csv")));
  CHECK(fs::is_regular_file(fs::symlink_status(target)));
  CHECK(test::readFile(target) == "new\n");
  CHECK(leftovers(folder.path()).empty());

  SUBCASE("a link to a file not there yet creates the file") {
    fs::create_symlink("fresh.csv", folder.path() / "data" / "to_fresh.csv");
    REQUIRE(comap::io::writeFileWhole((folder.path() / "data" / "to_fresh.csv").string(), "fresh\n"));
    CHECK(fs::is_symlink(fs::symlink_status(folder.path() / "data" / "to_fresh.csv")));
    CHECK(test::readFile(folder.path() / "data" / "fresh.csv") == "fresh\n");
  }
  SUBCASE("a loop of links is refused") {
    fs::create_symlink("loop_b", folder.path() / "loop_a");
    fs::create_symlink("loop_a", folder.path() / "loop_b");
    const OutputReport loop = comap::io::writeOutputs({OutputFile{(folder.path() / "loop_a").string(), "x"}});
    CHECK(loop.failed == (folder.path() / "loop_a").string());
    CHECK(loop.reason == "Too many levels of symbolic links");
    CHECK(loop.written.empty());
  }
}

TEST_CASE("an output in a missing folder writes nothing, and the first output stays as it was") {
  test::TemporaryFolder folder;
  const fs::path first = folder.path() / "out.csv";
  writeText(first, "before\n");
  const std::string missing = (folder.path() / "missing-dir" / "x.svg").string();
  const OutputReport report =
      comap::io::writeOutputs({OutputFile{first.string(), "after\n"}, OutputFile{missing, "<svg/>"}});
  CHECK_FALSE(report.ok());
  CHECK(report.failed == missing);
  CHECK(report.reason == "No such file or directory");
  CHECK(report.written.empty());
  CHECK(comap::io::describe(report) == "cannot write " + missing + " (No such file or directory); nothing written");
  CHECK(test::readFile(first) == "before\n");
  CHECK(leftovers(folder.path()).empty());
  CHECK(test::errorOf(comap::io::writeFileWhole(missing, "<svg/>")) == comap::Error::kIoError);
}

TEST_CASE("one file given twice in one call is refused before anything is written") {
  test::TemporaryFolder folder;
  const std::string path = (folder.path() / "a.csv").string();
  SUBCASE("the same path") {
    const OutputReport report = comap::io::writeOutputs({OutputFile{path, "1"}, OutputFile{path, "2"}});
    CHECK(report.failed == path);
    CHECK(report.reason == "given twice");
    CHECK(report.written.empty());
  }
  SUBCASE("two paths of one file") {
    const std::string other = (folder.path() / "." / "a.csv").string();
    const OutputReport report = comap::io::writeOutputs({OutputFile{path, "1"}, OutputFile{other, "2"}});
    CHECK(report.failed == other);
    CHECK(report.reason == "the same file as " + path);
  }
  CHECK_FALSE(fs::exists(path));
  CHECK(leftovers(folder.path()).empty());
}

TEST_CASE("a folder as an output is refused") {
  test::TemporaryFolder folder;
  const OutputReport report = comap::io::writeOutputs({OutputFile{folder.path().string(), "x"}});
  CHECK(report.failed == folder.path().string());
  CHECK(report.reason == "Is a directory");
  CHECK(fs::is_directory(folder.path()));
}

TEST_CASE("describe() names what was written and what failed") {
  OutputReport report;
  CHECK(comap::io::describe(report) == "wrote nothing");
  report.written = {"a.csv", "-", "b.svg"};
  CHECK(report.ok());
  CHECK(comap::io::describe(report) == "wrote a.csv, standard output, b.svg");
  report.written = {"a.csv"};
  report.failed = "x/y.svg";
  report.reason = "No such file or directory";
  CHECK_FALSE(report.ok());
  CHECK(comap::io::describe(report) == "cannot write x/y.svg (No such file or directory); wrote only a.csv");
}

#ifdef COMAP_TEST_POSIX_FILES
TEST_CASE("a FIFO is written through: its reader gets exactly the contents") {
  test::TemporaryFolder folder;
  const fs::path fifo = folder.path() / "map.fifo";
  REQUIRE(::mkfifo(fifo.string().c_str(), 0600) == 0);
  fs::create_hard_link(fifo, folder.path() / "alias.fifo");
  const std::string contents = largeText();
  const fs::path regular = folder.path() / "map.csv";
  FifoReader reader(fifo, folder.path() / "alias.fifo");
  const OutputReport report = comap::io::writeOutputs({OutputFile{fifo.string(), contents}, OutputFile{regular.string(), "csv\n"}});
  const std::string got = reader.join();
  CHECK(report.ok());
  CHECK(report.written == std::vector<std::string>{fifo.string(), regular.string()});
  CHECK(got.size() == contents.size());
  CHECK(got == contents);
  CHECK(fs::is_fifo(fs::symlink_status(fifo)));
  CHECK(test::readFile(regular) == "csv\n");
  CHECK(leftovers(folder.path()).empty());
}

TEST_CASE("\"-\" is written to standard output") {
  test::TemporaryFolder folder;
  const fs::path regular = folder.path() / "map.svg";
  OutputReport report;
  std::string captured;
  {
    CapturedStdout capture(folder.path() / "stdout.txt");
    report = comap::io::writeOutputs({OutputFile{"-", "Type,ID,X,Y,Orientation\n"}, OutputFile{regular.string(), "<svg/>"}});
    captured = capture.text();
  }
  CHECK(report.ok());
  CHECK(report.written == std::vector<std::string>{"-", regular.string()});
  CHECK(comap::io::describe(report) == "wrote standard output, " + regular.string());
  CHECK(captured == "Type,ID,X,Y,Orientation\n");
  CHECK(test::readFile(regular) == "<svg/>");
  CHECK_FALSE(fs::exists("-"));
}

TEST_CASE("a failed write through removes the staged files and reports what was already written") {
  test::TemporaryFolder folder;
  const fs::path regular = folder.path() / "map.csv";
  writeText(regular, "before\n");
  const fs::path socket = folder.path() / "s.sock";
  makeSocket(socket);
  OutputReport report;
  std::string captured;
  {
    CapturedStdout capture(folder.path() / "stdout.txt");
    report = comap::io::writeOutputs(
        {OutputFile{regular.string(), "after\n"}, OutputFile{"-", "shown\n"}, OutputFile{socket.string(), "lost\n"}});
    captured = capture.text();
  }
  CHECK(report.failed == socket.string());
  CHECK_FALSE(report.reason.empty());  // Linux: "No such device or address"; macOS: "Operation not supported on socket"
  CHECK(report.written == std::vector<std::string>{"-"});
  CHECK(comap::io::describe(report) == "cannot write " + socket.string() + " (" + report.reason + "); wrote only standard output");
  CHECK(captured == "shown\n");
  CHECK(test::readFile(regular) == "before\n");
  CHECK(leftovers(folder.path()).empty());
}
#endif
}

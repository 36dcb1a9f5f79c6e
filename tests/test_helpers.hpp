// What the test sources share: the label of each test suite (which ctest reads), a fresh
// temporary directory, small file readers, and a way to run the piezoflag executable.
//
// Labels. Every TEST_SUITE names its ctest label as a decorator:
//
//   TEST_SUITE("design" * piezoflag::testing::validation) { ... }
//
// `piezoflag_tests --list-labelled-suites` (tests/test_main.cpp) prints one "suite label"
// line per suite and fails on a suite without a label, on two different labels for one
// suite, and on a test case outside any suite; tests/add_suites.cmake turns the lines into
// one ctest entry per suite, `piezoflag_tests --test-suite=SUITE`, with that label. A suite
// may open several TEST_SUITE blocks; each should carry the (same) label.
//
//   unit        seconds, no simulation to speak of   (in CI: `ctest -LE slow`)
//   validation  runs simulations, seconds to minutes (in CI)
//   slow        long runs                            (left out of CI: `ctest -L slow`)
#pragma once

#include <doctest/doctest.h>
#include <nlohmann/json.hpp>

#include <atomic>
#include <cerrno>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <iterator>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

extern char** environ;

namespace piezoflag::testing {

/// One TEST_SUITE block's label, as its decorators recorded it.
struct SuiteLabelRecord {
  std::string suite;
  std::string label;
};

/// Every (suite, label) pair recorded so far, in registration order (one per block).
inline std::vector<SuiteLabelRecord>& suite_label_records() {
  static std::vector<SuiteLabelRecord> records;
  return records;
}

/// A doctest decorator for TEST_SUITE: records the suite's label. doctest applies a
/// suite's decorators the first time one of its test cases registers (before main).
struct SuiteLabel {
  const char* name;
  void fill(doctest::detail::TestSuite& suite) const {
    suite_label_records().push_back({suite.m_test_suite ? suite.m_test_suite : "", name});
  }
};

inline constexpr SuiteLabel unit{"unit"};
inline constexpr SuiteLabel validation{"validation"};
inline constexpr SuiteLabel slow{"slow"};

/// A fresh, empty directory under the system temp directory, named after `tag`, this
/// process and a per-process count (so that concurrent test runs and several TempDirs in
/// one test never share one), removed with everything in it at scope end.
struct TempDir {
  std::filesystem::path path;

  explicit TempDir(std::string_view tag = "tmp") {
    static std::atomic<int> counter{0};
    path = std::filesystem::temp_directory_path() /
           ("piezoflag_test_" + std::string(tag) + "_" + std::to_string(::getpid()) + "_" +
            std::to_string(counter++));
    std::filesystem::remove_all(path); // left over by a crashed process of the same pid
    std::filesystem::create_directories(path);
  }
  ~TempDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path, ignored);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
};

/// The whole file, byte for byte ("" when it cannot be read).
inline std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// The file's lines, without their line ends (none when it cannot be read).
inline std::vector<std::string> read_lines(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);)
    lines.push_back(line);
  return lines;
}

/// The file parsed as JSON; the file must open.
inline nlohmann::json read_json(const std::filesystem::path& file) {
  std::ifstream in(file);
  REQUIRE(in.good());
  return nlohmann::json::parse(in);
}

/// Every substring must occur in the message (reported one by one on failure).
inline void check_contains(const std::string& message, std::initializer_list<const char*> parts) {
  for (const char* part : parts) {
    INFO("message: " << message);
    CHECK_MESSAGE(message.find(part) != std::string::npos, "missing: " << std::string(part));
  }
}

/// Runs `argv` (argv[0] a path, no shell) with stdout and stderr into `log`; the exit
/// status, 128 + the signal for a killed process, or -1 when it could not be started.
inline int run_command(const std::vector<std::string>& argv, const std::filesystem::path& log) {
  std::vector<char*> args;
  for (const std::string& a : argv)
    args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  pid_t pid = 0;
  const int err = posix_spawn(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (err != 0) return -1;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return -1;
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return -1;
}

} // namespace piezoflag::testing

// The one atomic file writer (src/output/atomic_file.*) and the writers built on it: the
// new text replaces the old whole, no temporary is left behind, and a failure names the
// file and the OS reason.
#include <doctest/doctest.h>

#include "test_helpers.hpp"

#include "output/atomic_file.hpp"
#include "output/line_probe_csv.hpp"
#include "output/summary_json.hpp"

#include <nlohmann/json.hpp>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <stdexcept>
#include <string>

namespace fs = std::filesystem;
using namespace piezoflag;
using namespace piezoflag::testing;

namespace {

/// The names in `dir`: a temporary left behind, whatever its name, shows up here.
std::set<std::string> names_in(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(dir))
    names.insert(e.path().filename().string());
  return names;
}

/// The message of the std::runtime_error that f throws ("" if none).
template <class F> std::string error_of(F f) {
  try {
    f();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return {};
}

} // namespace

TEST_SUITE("output" * piezoflag::testing::unit) {
  TEST_CASE("write_text_atomically replaces the file whole and leaves no temporary") {
    TempDir dir("atomic");
    const auto file = dir.path / "sweep.csv";
    output::write_text_atomically(file, "a,b\n1,2\n");
    CHECK(read_text(file) == "a,b\n1,2\n");
    // A shorter text: nothing of the longer one may stay (the temporary is truncated).
    output::write_text_atomically(file, "x\n");
    CHECK(read_text(file) == "x\n");
    output::write_text_atomically(file, "");
    CHECK(read_text(file).empty());
    // Bytes go out as they are: no newline translation, embedded NULs kept.
    const std::string binary("1\r\n\0z", 5);
    output::write_text_atomically(file, binary);
    CHECK(read_text(file) == binary);
    CHECK(names_in(dir.path) == std::set<std::string>{"sweep.csv"});
  }

  TEST_CASE("the temporary sits beside the file and carries the process id") {
    const fs::path tmp = output::atomic_temp_path("/r/summary.json");
    CHECK(tmp.parent_path() == fs::path("/r"));
    CHECK(tmp.filename().string().rfind("summary.json.tmp-", 0) == 0);
    CHECK(tmp.filename().string().size() > std::string("summary.json.tmp-").size());
  }

  TEST_CASE("a failed atomic write names the file and the OS reason") {
    TempDir dir("atomic");
    SUBCASE("no such directory: the temporary cannot be created") {
      const auto file = dir.path / "missing" / "summary.json";
      const std::string msg = error_of([&] { output::write_text_atomically(file, "{}\n"); });
      CHECK(msg.find(file.string()) != std::string::npos);
      CHECK(msg.find("No such file or directory") != std::string::npos);
      CHECK(msg.find("cannot create") != std::string::npos);
    }
    SUBCASE("the target is a directory: the rename fails, the temporary is removed") {
      const auto file = dir.path / "analysis.json";
      fs::create_directories(file / "inside");
      const std::string msg = error_of([&] { output::write_text_atomically(file, "{}\n"); });
      CHECK(msg.find(file.string()) != std::string::npos);
      CHECK(msg.find("cannot rename") != std::string::npos);
      CHECK(msg.find("directory") != std::string::npos); // EISDIR or ENOTEMPTY, by kernel
      CHECK(names_in(dir.path) == std::set<std::string>{"analysis.json"});
      CHECK(fs::is_directory(file / "inside"));
    }
    SUBCASE("write_json_atomically and write_line_probe report the same way") {
      const auto json_file = dir.path / "missing" / "summary.json";
      const std::string msg = error_of([&] {
        output::write_json_atomically(json_file, {{"status", "partial"}});
      });
      CHECK(msg.find(json_file.string()) != std::string::npos);
      CHECK(msg.find("No such file or directory") != std::string::npos);
      LineSample s;
      s.name = "wake";
      s.x = s.y = s.u = s.v = s.p = {0.0};
      const std::string probe =
          error_of([&] { output::write_line_probe(dir.path / "missing", s); });
      CHECK(probe.find((dir.path / "missing" / "line_wake.csv").string()) != std::string::npos);
      CHECK(probe.find("No such file or directory") != std::string::npos);
    }
  }

  TEST_CASE("write_json_atomically and write_line_probe leave no temporary of any name") {
    TempDir dir("atomic");
    output::write_json_atomically(dir.path / "summary.json", {{"status", "complete"}});
    output::write_json_atomically(dir.path / "summary.json", {{"status", "partial"}});
    LineSample s;
    s.name = "wake";
    s.x = {0.0, 1.0};
    s.y = s.u = s.v = s.p = {0.5, 0.25};
    output::write_line_probe(dir.path, s);
    output::write_line_probe(dir.path, s);
    CHECK(names_in(dir.path) == std::set<std::string>{"line_wake.csv", "summary.json"});
    CHECK(read_text(dir.path / "summary.json") == "{\n  \"status\": \"partial\"\n}\n");
  }
}

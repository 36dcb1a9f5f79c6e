// Every file in examples/ through the real program: each case file runs a few steps
// (`piezoflag run EX --set run.t_end=0.05`) and must complete; each sweep file (a [sweep]
// table, or a name sweep_*.toml) must pass `piezoflag sweep FILE --dry-run`, and each
// optimization file (an [optimize] table, or optimize_*.toml) `piezoflag optimize FILE
// --dry-run`. The files are
// found by listing the folder, so a new example is covered without touching this test.
#include <doctest/doctest.h>

#include "test_helpers.hpp"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <toml++/toml.h>

namespace {

namespace fs = std::filesystem;
using piezoflag::testing::read_json;
using piezoflag::testing::read_lines;
using piezoflag::testing::read_text;
using piezoflag::testing::run_command;
using piezoflag::testing::TempDir;

const fs::path kExamples = PIEZOFLAG_EXAMPLES_DIR;
const std::string kExecutable = PIEZOFLAG_EXECUTABLE;

/// The end time of every example run: a few steps of each (the fluid examples take steps
/// of 0.004 to 0.025; the largest grids, 500 x 400, about a second a step here).
constexpr double kTEnd = 0.05;

struct ExampleFiles {
  std::vector<fs::path> cases, sweeps, optimizations;
};

bool is_optimize_file(const fs::path& file) {
  if (file.filename().string().rfind("optimize_", 0) == 0) return true;
  try {
    return toml::parse_file(file.string()).contains("optimize");
  } catch (const toml::parse_error&) {
    return false;
  }
}

bool is_sweep_file(const fs::path& file) {
  if (file.filename().string().rfind("sweep_", 0) == 0) return true;
  try {
    return toml::parse_file(file.string()).contains("sweep");
  } catch (const toml::parse_error&) {
    return false; // not TOML: run as a case, whose error the test then shows
  }
}

/// examples/*.toml, sorted, each a case or a sweep file.
ExampleFiles example_files() {
  ExampleFiles f;
  for (const fs::directory_entry& e : fs::directory_iterator(kExamples)) {
    if (!e.is_regular_file() || e.path().extension() != ".toml") continue;
    if (is_optimize_file(e.path()))
      f.optimizations.push_back(e.path());
    else
      (is_sweep_file(e.path()) ? f.sweeps : f.cases).push_back(e.path());
  }
  std::sort(f.optimizations.begin(), f.optimizations.end());
  std::sort(f.cases.begin(), f.cases.end());
  std::sort(f.sweeps.begin(), f.sweeps.end());
  return f;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

} // namespace

TEST_SUITE("examples" * piezoflag::testing::validation) {

  TEST_CASE("examples/ holds case files and sweep files") {
    const ExampleFiles f = example_files();
    INFO("examples: " << kExamples.string());
    CHECK(f.cases.size() >= 1);
    CHECK(f.sweeps.size() >= 1);
  }

  TEST_CASE("every example case runs a few steps through `piezoflag run` and completes") {
    const ExampleFiles f = example_files();
    REQUIRE(!f.cases.empty());
    const TempDir tmp("examples");
    const std::string t_end = fmt::format("run.t_end={}", kTEnd);
    for (const fs::path& example : f.cases) {
      const std::string name = example.stem().string();
      const fs::path out = tmp.path / name, log = tmp.path / (name + ".log");
      const auto t0 = std::chrono::steady_clock::now();
      const int rc = run_command(
          {kExecutable, "run", example.string(), "--out", out.string(), "--set", t_end, "-q"}, log);
      const double seconds = seconds_since(t0);
      MESSAGE(name << ": exit " << rc << " in " << seconds << " s");
      INFO(name << ": piezoflag run " << example.string() << " --set " << t_end
                << " exited " << rc << "; its output:\n"
                << read_text(log));
      CHECK(rc == 0);
      if (!fs::exists(out / "summary.json")) {
        FAIL_CHECK("no summary.json in " << out.string());
        continue;
      }
      const nlohmann::json summary = read_json(out / "summary.json");
      CHECK(summary.value("status", std::string()) == "complete");
      // The header, the row at t = 0 and at least one more, the last at t_end.
      const std::vector<std::string> rows = read_lines(out / "timeseries.csv");
      CHECK(rows.size() >= 3);
      if (rows.size() < 2) continue;
      CHECK(rows.front().rfind("t,", 0) == 0);
      CHECK(std::stod(rows.back()) >= kTEnd - 1e-9);
    }
  }

  TEST_CASE("every sweep file passes `piezoflag sweep --dry-run` and writes nothing") {
    const ExampleFiles f = example_files();
    REQUIRE(!f.sweeps.empty());
    const TempDir tmp("example_sweeps");
    for (const fs::path& sweep : f.sweeps) {
      const std::string name = sweep.stem().string();
      const fs::path out = tmp.path / name, log = tmp.path / (name + ".log");
      const int rc =
          run_command({kExecutable, "sweep", sweep.string(), "--dry-run", "--out", out.string()}, log);
      const std::vector<std::string> lines = read_lines(log);
      MESSAGE(name << ": exit " << rc << ", " << lines.size() << " lines");
      INFO(name << ": piezoflag sweep " << sweep.string() << " --dry-run exited " << rc
                << "; its output:\n"
                << read_text(log));
      CHECK(rc == 0);
      CHECK_FALSE(fs::exists(out));
    }
  }

  TEST_CASE("every optimization file passes `piezoflag optimize --dry-run` and writes nothing") {
    const ExampleFiles f = example_files();
    REQUIRE(!f.optimizations.empty());
    const TempDir tmp("example_optimizations");
    for (const fs::path& file : f.optimizations) {
      const std::string name = file.stem().string();
      const fs::path out = tmp.path / name, log = tmp.path / (name + ".log");
      const int rc =
          run_command({kExecutable, "optimize", file.string(), "--dry-run", "--out", out.string()}, log);
      INFO(name << ": piezoflag optimize " << file.string() << " --dry-run exited " << rc
                << "; its output:\n"
                << read_text(log));
      CHECK(rc == 0);
      CHECK(read_lines(log).size() >= 2); // the line saying so, and the start's points
      CHECK_FALSE(fs::exists(out));
    }
  }
}

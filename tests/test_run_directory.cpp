// Who owns a run directory (src/output/run_lock.hpp, src/drivers/run_case.hpp): the lock a
// run holds for its life and the pid it names, refusing to overwrite a run, clearing what
// an earlier run left, a torn last row of timeseries.csv, and a run that never finished
// reading as interrupted.
#include <doctest/doctest.h>
#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

#include "commands/analyze_command.hpp"
#include "drivers/run_case.hpp"
#include "output/run_lock.hpp"
#include "output/run_reader.hpp"
#include "output/timeseries_csv.hpp"
#include "piezoflag/errors.hpp"
#include "validation/cases.hpp"

#include "test_helpers.hpp"

using namespace piezoflag;
namespace fs = std::filesystem;
using piezoflag::testing::read_json;
using piezoflag::testing::read_text;
using piezoflag::testing::TempDir;

namespace {

void write_file(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

std::string input_error_of(auto&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

/// A structure run of a fraction of a second.
Params tiny_case() {
  Params p = validation::heave_case(3.3, 0.0, 20);
  p.run.t_end = 0.2;
  return p;
}

const std::string kPid = "pid " + std::to_string(::getpid());

} // namespace

TEST_SUITE("run_directory" * piezoflag::testing::unit) {
  TEST_CASE("the lock: a second holder is refused with the first one's pid; released at scope end") {
    TempDir dir("lock");
    CHECK_FALSE(output::RunDirectoryLock::holder(dir.path));
    {
      const output::RunDirectoryLock lock(dir.path, "run");
      CHECK(output::RunDirectoryLock::holder(dir.path) == ::getpid());
      const std::string msg =
          input_error_of([&] { output::RunDirectoryLock second(dir.path, "analyze"); });
      piezoflag::testing::check_contains(msg, {"analyze", dir.path.string().c_str(), kPid.c_str()});
    }
    CHECK_FALSE(output::RunDirectoryLock::holder(dir.path));
    CHECK_NOTHROW(output::RunDirectoryLock(dir.path, "run"));
  }

  TEST_CASE("run_case on a directory another run holds: refused, nothing of the holder's touched") {
    TempDir dir("held");
    write_file(dir.path / "config.toml", "holder's config\n");
    write_file(dir.path / "timeseries.csv", "t\n0\n");
    const output::RunDirectoryLock holder(dir.path, "run");
    const std::string msg = input_error_of([&] { run_case(tiny_case(), dir.path, false); });
    piezoflag::testing::check_contains(msg, {"in use by", kPid.c_str(), dir.path.string().c_str()});
    CHECK(read_text(dir.path / "config.toml") == "holder's config\n");
    CHECK(read_text(dir.path / "timeseries.csv") == "t\n0\n");
    // analyze and restart are refused alike
    piezoflag::testing::check_contains(input_error_of([&] { analyze_run(dir.path); }),
                                       {"in use by", kPid.c_str()});
    piezoflag::testing::check_contains(input_error_of([&] { restart_case(dir.path, false); }),
                                       {"in use by", kPid.c_str()});
  }

  TEST_CASE("a finished run is not overwritten unless asked; a new run clears every derived file") {
    TempDir dir("overwrite");
    const fs::path run = dir.path / "run";
    REQUIRE(run_case(tiny_case(), run, false, -1, false) == 0);
    REQUIRE(read_json(run / "summary.json")["status"] == "complete");
    const std::string config = read_text(run / "config.toml");
    const std::string msg = input_error_of([&] { run_case(tiny_case(), run, false, -1, false); });
    piezoflag::testing::check_contains(msg, {run.string().c_str(), "already holds a run",
                                             "--out", "--overwrite"});
    CHECK(read_text(run / "config.toml") == config);
    CHECK(read_json(run / "summary.json")["status"] == "complete");

    for (const char* f : {"analysis.json", "analysis_local.csv", "analysis_dmd.csv",
                          "line_mid.csv", "checkpoint.h5", "summary.json.tmp-123"})
      write_file(run / f, "stale\n");
    write_file(run / "my_notes.txt", "mine\n");
    REQUIRE(run_case(tiny_case(), run, false, -1, true) == 0);
    for (const char* f : {"analysis.json", "analysis_local.csv", "analysis_dmd.csv",
                          "line_mid.csv", "checkpoint.h5", "summary.json.tmp-123"}) {
      INFO(f);
      CHECK_FALSE(fs::exists(run / f));
    }
    CHECK(read_text(run / "my_notes.txt") == "mine\n");
    CHECK(read_json(run / "summary.json")["status"] == "complete");
  }

  TEST_CASE("a torn last row is dropped and reported; a bad row before it still fails") {
    TempDir dir("torn");
    const fs::path f = dir.path / "timeseries.csv";
    write_file(f, "t,a\n0,1\n0.5,2\n1,3");
    auto t = output::TimeSeriesTable::read(f);
    CHECK(t.rows() == 2);
    piezoflag::testing::check_contains(t.torn_row(), {"torn last row", "no line end"});

    write_file(f, "t,a\n0,1\n0.5,2\n1\n");
    t = output::TimeSeriesTable::read(f);
    CHECK(t.rows() == 2);
    CHECK_FALSE(t.torn_row().empty());

    write_file(f, std::string("t,a\n0,1\n0.5,2\n") + std::string(6, '\0'));
    t = output::TimeSeriesTable::read(f);
    CHECK(t.rows() == 2);
    CHECK_FALSE(t.torn_row().empty());

    write_file(f, "t,a\n0,1\n0.5,2\n1,3\n");
    t = output::TimeSeriesTable::read(f);
    CHECK(t.rows() == 3);
    CHECK(t.torn_row().empty());

    write_file(f, "t,a\n0,1\n0.5\n1,3\n");
    CHECK_THROWS_AS(output::TimeSeriesTable::read(f), std::runtime_error);
  }

  TEST_CASE("resume of a time series drops a torn last row") {
    TempDir dir("resume");
    const fs::path f = dir.path / "timeseries.csv";
    write_file(f, "t,a\n0,1\n0.5,2\n0.7,");
    {
      auto csv = output::TimeSeriesCsv::resume(f, {"t", "a"}, 1.0);
      const double row[] = {0.75, 4};
      csv.append(row);
    }
    CHECK(read_text(f) == "t,a\n0,1\n0.5,2\n0.75,4\n");
  }

  TEST_CASE("a summary left 'in progress' by a process that is gone reads as interrupted") {
    TempDir dir("interrupted");
    const fs::path s = dir.path / "summary.json";
    write_file(s, R"j({"status": "partial", "reason": "run in progress (pid 999999)"})j");
    {
      const output::RunDirectoryLock lock(dir.path, "run"); // a live run: left alone
      CHECK_FALSE(output::resolve_interrupted(dir.path));
      CHECK(read_json(s)["reason"] == "run in progress (pid 999999)");
    }
    CHECK(output::resolve_interrupted(dir.path));
    CHECK(read_json(s)["status"] == "partial");
    piezoflag::testing::check_contains(read_json(s)["reason"].get<std::string>(),
                                       {"interrupted", "pid 999999"});

    write_file(s, R"j({"status": "partial", "reason": "run in progress (pid 1)", "t": 2})j");
    output::mark_interrupted(dir.path, "internal error: boom");
    CHECK(read_json(s)["reason"] == "interrupted: internal error: boom");
    CHECK(read_json(s)["t"] == 2);
    // a finished summary is never touched
    write_file(s, R"j({"status": "complete"})j");
    output::mark_interrupted(dir.path, "x");
    CHECK_FALSE(output::resolve_interrupted(dir.path));
    CHECK(read_json(s)["status"] == "complete");
  }

  TEST_CASE("while a run writes, its summary names its pid") {
    TempDir dir("inprogress");
    // The summary at the start of a run, as begin_run_directory writes it.
    CHECK(output::in_progress_reason(::getpid()) == "run in progress (" + kPid + ")");
  }

  TEST_CASE("bad input found by run_case leaves no directory behind") {
    TempDir dir("badinput");
    const fs::path run = dir.path / "new";
    CHECK_THROWS_AS(run_case(tiny_case(), run, false, 1.0), InputError); // --stop-at: not coupled
    CHECK_FALSE(fs::exists(run));
  }
}

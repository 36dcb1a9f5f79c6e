// A restart checks everything before it changes anything: a checkpoint whose contents do
// not fit the case (a missing array, one value short, a rank-2 or integer dataset, a size
// declared beyond the file, a NaN, a schedule that is NaN or far negative, a time that is
// not its flow's, a count beyond any run) or records that do not fit the checkpoint (a
// missing fields.h5, renamed, duplicated or edited columns, a gap, a NaN) is refused with
// InputError (exit 2), and the run directory is left byte for byte as it was: of a
// stopped run and of a complete one whose t_end is raised. An untouched copy restarts, so
// the comparison is not vacuous.
#include <hdf5.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "config.hpp"
#include "drivers/fsi_driver.hpp"
#include "drivers/run_case.hpp"
#include "output/checkpoint_h5.hpp"
#include "piezoflag/errors.hpp"
#include "test_helpers.hpp"
#include "test_scenes.hpp"

using namespace piezoflag;
using piezoflag::testing::read_text;
using piezoflag::testing::TempDir;
namespace fs = std::filesystem;

namespace {

/// Every file of `dir` by name with its bytes, but the lock's (it holds the pid of the
/// last process that took the lock, a refused restart included) and the space reserve.
std::map<std::string, std::string> snapshot(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name == ".lock" || name == ".reserve") continue;
    files[name] = read_text(e.path());
  }
  return files;
}

/// Rewrites the checkpoint of `dir` through the project's own writer after `edit`.
void edit_checkpoint(const fs::path& dir, const std::function<void(Checkpoint&)>& edit) {
  BoundCheckpoint b = read_bound_checkpoint(dir / "checkpoint.h5");
  edit(b.checkpoint);
  write_checkpoint(dir / "checkpoint.h5", b.checkpoint, b.binding);
}

/// Replaces dataset `name` of an HDF5 file by one of shape `dims` and type `type`, with
/// the Fletcher32 checksum, holding `data` (nothing written when data is null: its chunks
/// stay unallocated, as in a forged header).
void replace_dataset(const fs::path& file, const std::string& name, std::vector<hsize_t> dims,
                     hid_t type, const void* data) {
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  REQUIRE(f >= 0);
  if (H5Lexists(f, name.c_str(), H5P_DEFAULT) > 0) REQUIRE(H5Ldelete(f, name.c_str(), H5P_DEFAULT) >= 0);
  const hid_t space = H5Screate_simple(int(dims.size()), dims.data(), nullptr);
  const hid_t props = H5Pcreate(H5P_DATASET_CREATE);
  std::vector<hsize_t> chunk(dims.size(), 1);
  chunk.back() = std::min<hsize_t>(dims.back(), 4096);
  H5Pset_chunk(props, int(chunk.size()), chunk.data());
  H5Pset_fletcher32(props);
  const hid_t d = H5Dcreate2(f, name.c_str(), type, space, H5P_DEFAULT, props, H5P_DEFAULT);
  REQUIRE(d >= 0);
  if (data) REQUIRE(H5Dwrite(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) >= 0);
  H5Dclose(d), H5Pclose(props), H5Sclose(space), H5Fclose(f);
}

/// The values of checkpoint array `name` of `dir` (its key, with '/').
std::vector<double> array_of(const fs::path& dir, const std::string& name) {
  return read_bound_checkpoint(dir / "checkpoint.h5").checkpoint.at(name);
}

/// Replaces the first occurrence of `from` in the file by `to`.
void replace_in_file(const fs::path& file, const std::string& from, const std::string& to) {
  std::string text = read_text(file);
  const auto at = text.find(from);
  REQUIRE(at != std::string::npos);
  text.replace(at, from.size(), to);
  std::ofstream(file, std::ios::binary) << text;
}

/// Drops lines [first, last) of the file (1-based line numbers).
void drop_lines(const fs::path& file, int first, int last) {
  std::vector<std::string> lines = piezoflag::testing::read_lines(file);
  REQUIRE(int(lines.size()) > last);
  lines.erase(lines.begin() + (first - 1), lines.begin() + (last - 1));
  std::ofstream out(file, std::ios::binary);
  for (const std::string& l : lines)
    out << l << '\n';
}

struct Fault {
  const char* what;
  std::function<void(const fs::path&)> apply;
  const char* message; ///< a piece of the refusal's text
};

std::vector<Fault> faults() {
  const double nan = std::nan("");
  return {
      {"an array missing", [](const fs::path& d) {
         edit_checkpoint(d, [](Checkpoint& c) { c.arrays.erase("flag0/F_now"); });
       }, "F_now"},
      {"an array one value short", [](const fs::path& d) {
         edit_checkpoint(d, [](Checkpoint& c) { c.arrays["flow/u"].pop_back(); });
       }, "'u'"},
      {"a rank-2 dataset", [](const fs::path& d) {
         std::vector<double> u = array_of(d, "flow/u");
         u.resize(u.size() / 2 * 2);
         replace_dataset(d / "checkpoint.h5", "flow.u", {u.size() / 2, 2}, H5T_NATIVE_DOUBLE,
                         u.data());
       }, "rank 2"},
      {"an integer dataset", [](const fs::path& d) {
         const std::vector<int> s = {3, 2, 2};
         replace_dataset(d / "checkpoint.h5", "schedule", {3}, H5T_NATIVE_INT, s.data());
       }, "floating point"},
      {"a size declared beyond the file (1e11 doubles)", [](const fs::path& d) {
         replace_dataset(d / "checkpoint.h5", "flow.u", {hsize_t(1e11)}, H5T_NATIVE_DOUBLE,
                         nullptr);
       }, "declares 100000000000 values"},
      {"a NaN in the flow", [nan](const fs::path& d) {
         std::vector<double> u = array_of(d, "flow/u");
         u[3] = nan;
         replace_dataset(d / "checkpoint.h5", "flow.u", {u.size()}, H5T_NATIVE_DOUBLE, u.data());
       }, "nan at index 3"},
      {"a NaN schedule", [nan](const fs::path& d) {
         std::vector<double> k = array_of(d, "schedule");
         k[0] = nan;
         replace_dataset(d / "checkpoint.h5", "schedule", {3}, H5T_NATIVE_DOUBLE, k.data());
       }, "schedule"},
      {"a schedule at -1e15", [](const fs::path& d) {
         edit_checkpoint(d, [](Checkpoint& c) { c.arrays["schedule"][0] = -1e15; });
       }, "sample schedule index"},
      {"a time that is not its flow's", [](const fs::path& d) {
         edit_checkpoint(d, [](Checkpoint& c) { c.t *= 0.75; });
       }, "is not its flow's"},
      {"a count beyond any run", [](const fs::path& d) {
         edit_checkpoint(d, [](Checkpoint& c) { c.arrays["flag0/stats"][0] = 1e300; });
       }, "whole number"},
      {"fields.h5 missing", [](const fs::path& d) { fs::remove(d / "fields.h5"); },
       "fields.h5"},
      {"a fields.h5 dataset of another rank", [](const fs::path& d) {
         const std::vector<double> x(17, 0.0);
         replace_dataset(d / "fields.h5", "curvature", {17}, H5T_NATIVE_DOUBLE, x.data());
       }, "/curvature has rank 1"},
      {"a renamed column", [](const fs::path& d) {
         replace_in_file(d / "timeseries.csv", ",tip_y,", ",tip_Y,");
       }, "columns are not this case's"},
      {"a column named twice", [](const fs::path& d) {
         replace_in_file(d / "timeseries.csv", ",tip_y,", ",tip_x,");
       }, "names column 'tip_x' twice"},
      {"a gap in the rows", [](const fs::path& d) { drop_lines(d / "timeseries.csv", 5, 9); },
       "a gap in the record"},
      {"a NaN before the checkpoint", [](const fs::path& d) {
         std::vector<std::string> lines = piezoflag::testing::read_lines(d / "timeseries.csv");
         const auto comma = lines[3].find(',');
         lines[3] = lines[3].substr(0, comma) + ",nan" + lines[3].substr(lines[3].find(',', comma + 1));
         std::ofstream out(d / "timeseries.csv", std::ios::binary);
         for (const std::string& l : lines)
           out << l << '\n';
       }, "timeseries.csv:4: column 'fluid_dt' is nan"},
  };
}

/// A copy of `from` at `to` (a run directory: plain files).
void copy_dir(const fs::path& from, const fs::path& to) {
  fs::create_directories(to);
  for (const fs::directory_entry& e : fs::directory_iterator(from))
    fs::copy_file(e.path(), to / e.path().filename());
}

/// Applies every fault to a copy of `source` and restarts it (t_end raised to
/// `t_end_override` when > 0): each is refused naming it, and the copy is unchanged.
void check_every_fault_refused(const fs::path& root, const fs::path& source,
                               double t_end_override) {
  int k = 0;
  for (const Fault& f : faults()) {
    const std::string what = f.what;
    CAPTURE(what);
    const fs::path dir = root / ("fault" + std::to_string(k++));
    copy_dir(source, dir);
    f.apply(dir);
    const auto before = snapshot(dir);
    std::string message;
    try {
      restart_case(dir, false, t_end_override);
      FAIL_CHECK("the restart was not refused");
    } catch (const InputError& e) {
      message = e.what();
    }
    CHECK_MESSAGE(message.find(f.message) != std::string::npos, message);
    CHECK(snapshot(dir) == before);
  }
  // The control: the same copy untouched restarts and changes the directory.
  const fs::path good = root / "untouched";
  copy_dir(source, good);
  const auto before = snapshot(good);
  CHECK(restart_case(good, false, t_end_override) == 0);
  CHECK(snapshot(good) != before);
}

} // namespace

TEST_SUITE("restart_safety" * piezoflag::testing::unit) {
  TEST_CASE("a refused restart of a stopped run leaves its directory byte for byte") {
    const TempDir tmp("restart_safety");
    const fs::path src = tmp.path / "stopped";
    REQUIRE(run_fsi_case(parse_case(piezoflag::testing::kTinyFlagCase, "tiny.toml"), src, false,
                         0.2) == 3);
    check_every_fault_refused(tmp.path, src, -1);
  }

  TEST_CASE("a refused restart of a complete run (t_end raised) changes nothing, analyses included") {
    const TempDir tmp("restart_safety");
    const fs::path src = tmp.path / "complete";
    REQUIRE(run_fsi_case(parse_case(piezoflag::testing::kTinyFlagCase, "tiny.toml"), src,
                         false) == 0);
    std::ofstream(src / "analysis.json") << "{\"omega\": 1}\n"; // what `analyze` leaves
    check_every_fault_refused(tmp.path, src, 0.5);
  }

  TEST_CASE("a restarted run records the feedback's edge as the uninterrupted one does") {
    const TempDir tmp("restart_safety");
    const Params p = parse_case(piezoflag::testing::kTinyFlagCase, "tiny.toml");
    REQUIRE(run_fsi_case(p, tmp.path / "whole", false) == 0);
    REQUIRE(run_fsi_case(p, tmp.path / "stopped", false, 0.2) == 3);
    REQUIRE(restart_case(tmp.path / "stopped", false) == 0);
    const auto whole = piezoflag::testing::read_json(tmp.path / "whole" / "summary.json");
    const auto again = piezoflag::testing::read_json(tmp.path / "stopped" / "summary.json");
    CHECK(whole["feedback_edge"]["steps_above"].get<long>() > 0); // the tiny flag crosses it
    CHECK(again["feedback_edge"] == whole["feedback_edge"]);
    CHECK(again.value("warnings", nlohmann::json::array()) ==
          whole.value("warnings", nlohmann::json::array()));
  }

  TEST_CASE("a branch from a refused checkpoint leaves no directory behind") {
    const TempDir tmp("restart_safety");
    const fs::path src = tmp.path / "stopped";
    REQUIRE(run_fsi_case(parse_case(piezoflag::testing::kTinyFlagCase, "tiny.toml"), src, false,
                         0.2) == 3);
    edit_checkpoint(src, [](Checkpoint& c) { c.arrays["flow/u"].pop_back(); });
    const auto before = snapshot(src);
    CHECK_THROWS_AS(branch_case(src, tmp.path / "branch", {"circuit.beta=3"}, false),
                    InputError);
    CHECK_FALSE(fs::exists(tmp.path / "branch"));
    CHECK(snapshot(src) == before);
  }
}

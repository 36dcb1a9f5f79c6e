// Output writers: timeseries.csv, summary.json, fields.h5 (DESIGN.md §6).
#include <doctest/doctest.h>

#include "output/fields_h5.hpp"
#include "output/summary_json.hpp"
#include "output/timeseries_csv.hpp"

#include <H5Cpp.h>
#include <nlohmann/json.hpp>

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace piezoflag;

namespace {

/// A fresh directory under the system temp dir, removed with everything in it.
struct TempDir {
  fs::path path;
  TempDir() {
    static std::atomic<int> counter{0};
    const auto stamp = std::chrono::steady_clock::now().time_since_epoch().count();
    path = fs::temp_directory_path() /
           ("piezoflag_test_output_" + std::to_string(stamp) + "_" + std::to_string(counter++));
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ignored;
    fs::remove_all(path, ignored);
  }
};

std::vector<std::string> split(const std::string& line, char sep) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string item;
  while (std::getline(ss, item, sep))
    out.push_back(item);
  return out;
}

std::vector<std::string> read_lines(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);)
    lines.push_back(line);
  return lines;
}

bool close_rel(double a, double b, double rel = 1e-12) {
  if (a == b) return true;
  return std::abs(a - b) <= rel * std::max(std::abs(a), std::abs(b));
}

std::vector<double> read_dataset(const H5::H5File& f, const std::string& name,
                                 std::vector<hsize_t>& dims) {
  H5::DataSet ds = f.openDataSet(name);
  H5::DataSpace space = ds.getSpace();
  dims.assign(static_cast<std::size_t>(space.getSimpleExtentNdims()), 0);
  space.getSimpleExtentDims(dims.data());
  std::size_t n = 1;
  for (auto d : dims)
    n *= d;
  std::vector<double> values(n);
  if (n > 0) ds.read(values.data(), H5::PredType::NATIVE_DOUBLE);
  return values;
}

std::string read_string_attribute(const H5::H5Object& obj, const std::string& name) {
  H5::Attribute a = obj.openAttribute(name);
  std::string value;
  a.read(a.getStrType(), value);
  return value;
}

/// A snapshot with N segments whose every value is distinct and depends on k.
FieldSnapshot make_snapshot(std::size_t n_seg, int k) {
  FieldSnapshot s;
  s.t = 0.25 * k + 1.0 / 3.0;
  for (std::size_t j = 0; j <= n_seg; ++j) {
    const double u = static_cast<double>(j) + 100.0 * k;
    s.x.push_back(u / 7.0);
    s.y.push_back(std::sin(u));
    s.v.push_back(-u * 1e-3);
    s.curvature.push_back(std::cos(u) * 1e5);
  }
  for (std::size_t j = 0; j < n_seg; ++j)
    s.tension.push_back(std::exp(-0.1 * j) + k);
  return s;
}

std::vector<double> uniform(std::size_t n, double offset, double h) {
  std::vector<double> v(n);
  for (std::size_t i = 0; i < n; ++i)
    v[i] = offset + h * static_cast<double>(i);
  return v;
}

} // namespace

TEST_SUITE("output") {

  TEST_CASE("TimeSeriesCsv writes the header and rows that read back exactly") {
    TempDir dir;
    const auto file = dir.path / "timeseries.csv";
    std::vector<std::vector<double>> rows;
    {
      output::TimeSeriesCsv csv(file, sample_columns());
      for (int k = 0; k < 5; ++k) {
        Sample s;
        s.t = 0.1 * k;
        s.tip_x = 1.0 / 3.0 + k;
        s.tip_y = -std::sqrt(2.0) * 1e-7 * k;
        s.mid_y = std::sin(1.0 + k);
        s.mid_v = 1.2345678901234567e12;
        s.power = 6.02214076e-23;
        s.e_mech = std::exp(static_cast<double>(k));
        s.e_elec = -0.0;
        s.w_in = 123456789.123456789;
        s.w_r = 1e-300;
        s.constraint_err = 3.3e-15;
        rows.push_back(sample_values(s));
        csv.append(rows.back());
      }
    } // destructor flushes

    const auto lines = read_lines(file);
    REQUIRE(lines.size() == rows.size() + 1);
    CHECK(lines[0] ==
          "t,tip_x,tip_y,mid_y,mid_v,power,e_mech,e_elec,w_in,w_r,constraint_err,w_damp");
    for (std::size_t r = 0; r < rows.size(); ++r) {
      const auto fields = split(lines[r + 1], ',');
      REQUIRE(fields.size() == rows[r].size());
      for (std::size_t c = 0; c < fields.size(); ++c) {
        INFO("row " << r << " column " << c << ": " << fields[c]);
        CHECK(close_rel(std::stod(fields[c]), rows[r][c], 1e-12));
        CHECK(std::stod(fields[c]) == rows[r][c]); // shortest round-trip text is exact
      }
    }
  }

  TEST_CASE("TimeSeriesCsv flush() puts rows on disk while the writer is open") {
    TempDir dir;
    const auto file = dir.path / "ts.csv";
    output::TimeSeriesCsv csv(file, {"t", "a"});
    const double row[] = {1.5, std::numeric_limits<double>::quiet_NaN()};
    csv.append(row);
    csv.flush();
    const auto lines = read_lines(file);
    REQUIRE(lines.size() == 2);
    CHECK(lines[0] == "t,a");
    CHECK(lines[1] == "1.5,nan");
  }

  TEST_CASE("TimeSeriesCsv rejects a wrong row length and bad paths and names") {
    TempDir dir;
    output::TimeSeriesCsv csv(dir.path / "ts.csv", {"t", "a", "b"});
    const std::vector<double> short_row{1.0, 2.0};
    const std::vector<double> long_row{1.0, 2.0, 3.0, 4.0};
    CHECK_THROWS_AS(csv.append(short_row), std::invalid_argument);
    CHECK_THROWS_AS(csv.append(long_row), std::invalid_argument);

    const auto missing = dir.path / "no_such_dir" / "ts.csv";
    CHECK_THROWS_WITH_AS(output::TimeSeriesCsv(missing, {"t"}),
                         doctest::Contains(missing.string().c_str()), std::runtime_error);
    CHECK_THROWS_AS(output::TimeSeriesCsv(dir.path / "x.csv", {}), std::invalid_argument);
    CHECK_THROWS_AS(output::TimeSeriesCsv(dir.path / "x.csv", {"t", "a,b"}), std::invalid_argument);
  }

  TEST_CASE("write_json_atomically leaves no .tmp and parses back") {
    TempDir dir;
    const auto file = dir.path / "summary.json";
    nlohmann::json j;
    j["status"] = "complete";
    j["cp"] = 1.0 / 3.0;
    j["steps"] = 1234;
    j["omega"] = std::numeric_limits<double>::quiet_NaN();
    j["nested"] = {{"a", 1}, {"b", {1, 2, 3}}};
    output::write_json_atomically(file, j);
    j["status"] = "partial"; // a second write replaces the first
    output::write_json_atomically(file, j);

    CHECK_FALSE(fs::exists(dir.path / "summary.json.tmp"));
    std::ifstream in(file);
    const auto back = nlohmann::json::parse(in);
    CHECK(back["status"] == "partial");
    CHECK(back["cp"].get<double>() == doctest::Approx(1.0 / 3.0).epsilon(1e-15));
    CHECK(back["steps"] == 1234);
    CHECK(back["omega"].is_null()); // NaN is written as null
    CHECK(back["nested"]["b"][2] == 3);

    const auto lines = read_lines(file);
    REQUIRE(lines.size() > 1);
    CHECK(lines[1].rfind("  \"", 0) == 0); // 2-space indent

    CHECK_THROWS_AS(output::write_json_atomically(dir.path / "no_dir" / "s.json", j),
                    std::runtime_error);
    CHECK_FALSE(fs::exists(dir.path / "no_dir"));
  }

  TEST_CASE("FieldsH5 writes snapshots that read back with the HDF5 API") {
    TempDir dir;
    const auto file = dir.path / "fields.h5";
    const std::size_t n_seg = 6;
    const auto s = uniform(n_seg + 1, 0.0, 1.0 / n_seg);
    const auto s_mid = uniform(n_seg, 0.5 / n_seg, 1.0 / n_seg);
    std::vector<FieldSnapshot> snaps;
    for (int k = 0; k < 3; ++k)
      snaps.push_back(make_snapshot(n_seg, k));

    output::FieldsH5 h5(file, s, s_mid);
    h5.set_attribute("K_star", 12.5);
    h5.set_attribute("ends", "clamped-free");
    for (const auto& snap : snaps)
      h5.append(snap);
    CHECK(h5.snapshots() == 3);

    // The writer has flushed: a second handle reads what is there, as after a crash.
    auto check_file = [&](const std::string& want_status) {
      H5::H5File f(file.string(), H5F_ACC_RDONLY);
      CHECK(read_string_attribute(f, "status") == want_status);
      CHECK(read_string_attribute(f, "ends") == "clamped-free");
      double k_star = 0;
      f.openAttribute("K_star").read(H5::PredType::NATIVE_DOUBLE, &k_star);
      CHECK(k_star == 12.5);

      for (const auto& name : output::FieldsH5::dataset_names()) {
        INFO(name);
        REQUIRE(f.nameExists(name));
        H5::DataSet ds = f.openDataSet(name);
        CHECK_FALSE(read_string_attribute(ds, "units").empty());
        CHECK_FALSE(read_string_attribute(ds, "description").empty());
      }

      std::vector<hsize_t> dims;
      CHECK(read_dataset(f, "s", dims) == s);
      CHECK(dims == std::vector<hsize_t>{n_seg + 1});
      CHECK(read_dataset(f, "s_mid", dims) == s_mid);
      CHECK(dims == std::vector<hsize_t>{n_seg});

      const auto time = read_dataset(f, "time", dims);
      CHECK(dims == std::vector<hsize_t>{3});
      for (std::size_t k = 0; k < 3; ++k)
        CHECK(time[k] == snaps[k].t);

      auto check_series = [&](const std::string& name, std::size_t width,
                              std::vector<double> FieldSnapshot::*member) {
        INFO(name);
        const auto values = read_dataset(f, name, dims);
        REQUIRE(dims == std::vector<hsize_t>{3, width});
        for (std::size_t k = 0; k < 3; ++k) {
          const std::vector<double> row(values.begin() + k * width,
                                        values.begin() + (k + 1) * width);
          CHECK(row == snaps[k].*member);
        }
      };
      check_series("x", n_seg + 1, &FieldSnapshot::x);
      check_series("y", n_seg + 1, &FieldSnapshot::y);
      check_series("v", n_seg + 1, &FieldSnapshot::v);
      check_series("curvature", n_seg + 1, &FieldSnapshot::curvature);
      check_series("tension", n_seg, &FieldSnapshot::tension);
    };

    check_file("partial");
    h5.mark_complete();
    check_file("complete");
  }

  TEST_CASE("FieldsH5 rejects size mismatches and reports bad paths") {
    TempDir dir;
    const std::size_t n_seg = 4;
    const auto s = uniform(n_seg + 1, 0.0, 0.25);
    const auto s_mid = uniform(n_seg, 0.125, 0.25);
    CHECK_THROWS_AS(output::FieldsH5(dir.path / "a.h5", s, s), std::invalid_argument);

    output::FieldsH5 h5(dir.path / "fields.h5", s, s_mid);
    auto snap = make_snapshot(n_seg, 0);
    snap.tension.push_back(0.0);
    CHECK_THROWS_AS(h5.append(snap), std::invalid_argument);
    snap = make_snapshot(n_seg, 0);
    snap.x.pop_back();
    CHECK_THROWS_AS(h5.append(snap), std::invalid_argument);
    snap = make_snapshot(n_seg, 0);
    snap.curvature.clear();
    CHECK_THROWS_AS(h5.append(snap), std::invalid_argument);
    CHECK(h5.snapshots() == 0);
    h5.append(make_snapshot(n_seg, 1)); // still usable after a rejected snapshot
    CHECK(h5.snapshots() == 1);

    const auto missing = dir.path / "no_such_dir" / "fields.h5";
    CHECK_THROWS_WITH_AS(output::FieldsH5(missing, s, s_mid),
                         doctest::Contains(missing.string().c_str()), std::runtime_error);
  }

} // TEST_SUITE("output")

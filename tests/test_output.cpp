// Output writers: timeseries.csv, summary.json, fields.h5 (docs/user-guide.md).
#include <doctest/doctest.h>

#include "test_helpers.hpp"

#include "output/fields_h5.hpp"
#include "output/line_probe_csv.hpp"
#include "output/summary_json.hpp"
#include "output/timeseries_csv.hpp"

#include <H5Cpp.h>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

namespace fs = std::filesystem;
using namespace piezoflag;
using piezoflag::testing::read_lines;
using piezoflag::testing::read_text;
using piezoflag::testing::TempDir;

namespace {

std::vector<std::string> split(const std::string& line, char sep) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string item;
  while (std::getline(ss, item, sep))
    out.push_back(item);
  return out;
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

std::size_t count_of(const std::string& text, std::string_view what) {
  std::size_t n = 0;
  for (auto pos = text.find(what); pos != std::string::npos; pos = text.find(what, pos + 1))
    ++n;
  return n;
}

/// True if every start tag has its end tag, properly nested: a small well-formedness check
/// (no attributes with '>' in them here), so the test needs no XML library.
bool tags_balanced(const std::string& xml) {
  std::vector<std::string> open;
  for (auto lt = xml.find('<'); lt != std::string::npos; lt = xml.find('<', lt + 1)) {
    const auto gt = xml.find('>', lt);
    if (gt == std::string::npos) return false;
    const std::string tag = xml.substr(lt + 1, gt - lt - 1);
    if (tag.empty()) return false;
    if (tag[0] == '?' || tag[0] == '!') continue; // declaration, DOCTYPE
    if (tag.back() == '/') continue;              // <Time .../>
    const auto name_end = tag.find_first_of(" \t\n/");
    if (tag[0] == '/') {
      if (open.empty() || open.back() != tag.substr(1)) return false;
      open.pop_back();
    } else {
      open.push_back(tag.substr(0, name_end));
    }
  }
  return open.empty();
}

/// A snapshot on an nx x ny grid whose every value is distinct and depends on
/// (field, i, j, k), so a transposed or shifted read-back cannot pass.
GridSnapshot make_grid_snapshot(const std::vector<double>& xc, const std::vector<double>& yc,
                                int k) {
  GridSnapshot g;
  g.t = 0.1 * k + 1.0 / 7.0;
  g.xc = xc;
  g.yc = yc;
  for (std::size_t j = 0; j < yc.size(); ++j) {
    for (std::size_t i = 0; i < xc.size(); ++i) {
      const double a = static_cast<double>(i) + 10.0 * static_cast<double>(j) + 1000.0 * k;
      g.u.push_back(a);
      g.v.push_back(-a / 3.0);
      g.p.push_back(std::sin(a));
      g.vorticity.push_back(1e-9 * a * a);
    }
  }
  return g;
}

/// Full-file check with Python's XML parser (Debian's python3, which the set-up installs):
/// the .xmf is well-formed XML with one Uniform grid per snapshot inside a Temporal
/// collection. False, with a message, when there is no python3 to check with: a check
/// that did not run does not pass.
bool python_parses_xmf(const fs::path& xmf, std::size_t want_grids) {
  const fs::path python = "/usr/bin/python3";
  if (!fs::exists(python)) {
    MESSAGE("no /usr/bin/python3: the XML parser check of " << xmf.string() << " cannot run");
    return false;
  }
  const std::string script = "import sys, xml.etree.ElementTree as E\n"
                             "r = E.parse(sys.argv[1]).getroot()\n"
                             "c = r.find('Domain/Grid')\n"
                             "assert c.get('CollectionType') == 'Temporal', c.attrib\n"
                             "steps = c.findall('Grid')\n"
                             "assert len(steps) == int(sys.argv[2]), len(steps)\n"
                             "for s in steps:\n"
                             "  assert s.get('CollectionType') == 'Spatial', s.attrib\n"
                             "  x = s.find(\"Grid[@Name='fluid']\")\n"
                             "  assert x.find('Topology').get('TopologyType') == '2DRectMesh'\n"
                             "  assert x.find('Geometry').get('GeometryType') == 'VXVY'\n"
                             "  names = [a.get('Name') for a in x.findall('Attribute')]\n"
                             "  assert names == ['u', 'v', 'p', 'vorticity', 'velocity'], names\n";
  const auto py = xmf.parent_path() / "check.py";
  std::ofstream(py) << script;
  const std::string cmd =
      python.string() + " " + py.string() + " " + xmf.string() + " " + std::to_string(want_grids);
  return std::system(cmd.c_str()) == 0;
}

} // namespace

TEST_SUITE("output" * piezoflag::testing::unit) {

  TEST_CASE("TimeSeriesCsv writes the header and rows that read back exactly") {
    TempDir dir("output");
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
    TempDir dir("output");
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
    TempDir dir("output");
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
    TempDir dir("output");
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
    TempDir dir("output");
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
    TempDir dir("output");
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

  TEST_CASE("FieldsH5 without a beam holds grid snapshots that read back, with an .xmf") {
    TempDir dir("output");
    const auto file = dir.path / "fields.h5";
    // nx != ny and a stretched x axis, so a transposed layout cannot pass.
    const std::vector<double> xc{-1.5, -0.5, 0.25, 0.75, 2.0};
    const std::vector<double> yc{-0.5, 0.0, 0.5};
    const std::size_t nx = xc.size(), ny = yc.size();
    std::vector<GridSnapshot> snaps;
    for (int k = 0; k < 3; ++k)
      snaps.push_back(make_grid_snapshot(xc, yc, k));

    auto h5 = output::FieldsH5::without_beam(file);
    CHECK(h5.xmf_path() == dir.path / "fields.xmf");
    h5.add_grid(xc, yc);
    CHECK_FALSE(fs::exists(h5.xmf_path())); // no snapshot yet: nothing for ParaView
    for (std::size_t k = 0; k < snaps.size(); ++k) {
      h5.append_grid(snaps[k]);
      INFO("after snapshot " << k);
      REQUIRE(fs::exists(h5.xmf_path()));
      CHECK_FALSE(fs::exists(dir.path / "fields.xmf.tmp"));
      const std::string xmf = read_text(h5.xmf_path());
      CHECK(tags_balanced(xmf));
      CHECK(count_of(xmf, "GridType=\"Uniform\"") == k + 1);
      for (std::size_t m = 0; m <= k; ++m)
        CHECK(xmf.find(fmt::format("<Time Value=\"{}\"/>", snaps[m].t)) != std::string::npos);
      // every snapshot m selects its own slab m of the datasets as they are now (k + 1 long):
      // Xdmf3 "path|start:stride:count:dims"
      for (std::size_t m = 0; m <= k; ++m) {
        for (const char* name : {"u", "v", "p", "vorticity"})
          CHECK(xmf.find(fmt::format("fields.h5:/fluid/{}|{} 0 0:1 1 1:1 {} {}:{} {} {}<", name, m,
                                     ny, nx, k + 1, ny, nx)) != std::string::npos);
        CHECK(xmf.find(fmt::format("fields.h5:/fluid/velocity|{} 0 0 0:1 1 1 1:1 {} {} 3:{} {} {} "
                                   "3<",
                                   m, ny, nx, k + 1, ny, nx)) != std::string::npos);
      }
      CHECK(xmf.find(fmt::format("Dimensions=\"{}\" NumberType=\"Float\" Precision=\"8\" "
                                 "Format=\"HDF\">fields.h5:/fluid/xc<",
                                 nx)) != std::string::npos);
      CHECK(xmf.find(fmt::format("Dimensions=\"{}\" NumberType=\"Float\" Precision=\"8\" "
                                 "Format=\"HDF\">fields.h5:/fluid/yc<",
                                 ny)) != std::string::npos);
      CHECK(xmf.find(fmt::format("TopologyType=\"2DRectMesh\" Dimensions=\"{} {}\"", ny, nx)) !=
            std::string::npos);
      CHECK(python_parses_xmf(h5.xmf_path(), k + 1));
    }
    CHECK(h5.grid_snapshots() == 3);
    CHECK(h5.snapshots() == 0);

    auto check_file = [&](const std::string& want_status) {
      H5::H5File f(file.string(), H5F_ACC_RDONLY);
      CHECK(read_string_attribute(f, "status") == want_status);
      CHECK_FALSE(f.nameExists("x")); // no beam datasets
      CHECK_FALSE(f.nameExists("time"));
      for (const auto& name : output::FieldsH5::grid_dataset_names()) {
        INFO(name);
        REQUIRE(f.nameExists(name));
        H5::DataSet ds = f.openDataSet(name);
        CHECK_FALSE(read_string_attribute(ds, "units").empty());
        CHECK_FALSE(read_string_attribute(ds, "description").empty());
      }
      std::vector<hsize_t> dims;
      CHECK(read_dataset(f, "/fluid/xc", dims) == xc);
      CHECK(dims == std::vector<hsize_t>{nx});
      CHECK(read_dataset(f, "/fluid/yc", dims) == yc);
      CHECK(dims == std::vector<hsize_t>{ny});
      const auto time = read_dataset(f, "/fluid/time", dims);
      REQUIRE(dims == std::vector<hsize_t>{3});
      for (std::size_t k = 0; k < 3; ++k)
        CHECK(time[k] == snaps[k].t);

      auto check_field = [&](const std::string& name, std::vector<double> GridSnapshot::*member) {
        INFO(name);
        const auto values = read_dataset(f, name, dims);
        REQUIRE(dims == std::vector<hsize_t>{3, ny, nx});
        for (std::size_t k = 0; k < 3; ++k)
          for (std::size_t j = 0; j < ny; ++j)
            for (std::size_t i = 0; i < nx; ++i)
              CHECK(values[(k * ny + j) * nx + i] == (snaps[k].*member)[i + nx * j]);
        hsize_t chunk[3] = {0, 0, 0};
        REQUIRE(f.openDataSet(name).getCreatePlist().getChunk(3, chunk) == 3);
        CHECK(chunk[0] == 1); // one chunk per snapshot
        CHECK(chunk[1] == ny);
        CHECK(chunk[2] == nx);
      };
      check_field("/fluid/u", &GridSnapshot::u);
      check_field("/fluid/v", &GridSnapshot::v);
      check_field("/fluid/p", &GridSnapshot::p);
      check_field("/fluid/vorticity", &GridSnapshot::vorticity);

      // The virtual /fluid/velocity reads as (u, v, 0) and grows with u and v.
      const auto velocity = read_dataset(f, "/fluid/velocity", dims);
      REQUIRE(dims == std::vector<hsize_t>{3, ny, nx, 3});
      for (std::size_t k = 0; k < 3; ++k)
        for (std::size_t j = 0; j < ny; ++j)
          for (std::size_t i = 0; i < nx; ++i) {
            const std::size_t at = ((k * ny + j) * nx + i) * 3;
            CHECK(velocity[at] == snaps[k].u[i + nx * j]);
            CHECK(velocity[at + 1] == snaps[k].v[i + nx * j]);
            CHECK(velocity[at + 2] == 0.0);
          }
    };
    check_file("partial");
    h5.mark_complete();
    check_file("complete");
  }

  TEST_CASE("FieldsH5 grid: bad snapshots and calls throw and write nothing") {
    TempDir dir("output");
    const std::vector<double> xc{0.0, 1.0, 2.0};
    const std::vector<double> yc{0.0, 0.5};
    auto h5 = output::FieldsH5::without_beam(dir.path / "fields.h5");
    CHECK_THROWS_AS(h5.append(make_snapshot(4, 0)), std::logic_error); // no beam datasets
    CHECK_THROWS_AS(h5.append_grid(make_grid_snapshot(xc, yc, 0)), std::logic_error);

    const std::vector<double> one{0.0}, decreasing{0.0, 2.0, 1.0};
    const std::vector<double> with_nan{0.0, std::numeric_limits<double>::quiet_NaN()};
    CHECK_THROWS_AS(h5.add_grid(one, yc), std::invalid_argument);
    CHECK_THROWS_AS(h5.add_grid(xc, decreasing), std::invalid_argument);
    CHECK_THROWS_AS(h5.add_grid(with_nan, yc), std::invalid_argument);
    h5.add_grid(xc, yc); // the rejected calls created nothing
    CHECK_THROWS_AS(h5.add_grid(xc, yc), std::logic_error);

    auto expect_rejected = [&](GridSnapshot bad, std::size_t want_rows) {
      const bool had_xmf = fs::exists(h5.xmf_path());
      const std::string xmf_before = had_xmf ? read_text(h5.xmf_path()) : "";
      CHECK_THROWS_AS(h5.append_grid(bad), std::invalid_argument);
      CHECK(h5.grid_snapshots() == want_rows);
      CHECK(fs::exists(h5.xmf_path()) == had_xmf);
      if (had_xmf) CHECK(read_text(h5.xmf_path()) == xmf_before);
      H5::H5File f((dir.path / "fields.h5").string(), H5F_ACC_RDONLY);
      for (const auto& name : output::FieldsH5::grid_dataset_names()) {
        if (name == "/fluid/xc" || name == "/fluid/yc") continue;
        H5::DataSpace space = f.openDataSet(name).getSpace();
        std::vector<hsize_t> dims(static_cast<std::size_t>(space.getSimpleExtentNdims()));
        space.getSimpleExtentDims(dims.data());
        INFO(name);
        CHECK(dims[0] == want_rows);
      }
    };
    auto snap = make_grid_snapshot(xc, yc, 0);
    snap.u.pop_back();
    expect_rejected(snap, 0); // the first snapshot bad: no .xmf either
    h5.append_grid(make_grid_snapshot(xc, yc, 1));
    snap = make_grid_snapshot(xc, yc, 2);
    snap.vorticity.clear(); // the last field written: checked before the first is
    expect_rejected(snap, 1);
    snap = make_grid_snapshot(xc, yc, 2);
    snap.p.push_back(0.0);
    expect_rejected(snap, 1);
    snap = make_grid_snapshot(xc, yc, 2);
    snap.xc.push_back(3.0);
    expect_rejected(snap, 1);
    snap = make_grid_snapshot(xc, yc, 2);
    snap.yc[1] = 0.75; // right sizes, another grid
    expect_rejected(snap, 1);
    h5.append_grid(make_grid_snapshot(xc, yc, 2)); // still usable
    CHECK(h5.grid_snapshots() == 2);
    CHECK(count_of(read_text(h5.xmf_path()), "GridType=\"Uniform\"") == 2);
  }

  TEST_CASE("FieldsH5 beam file also takes a grid; a new file removes a stale .xmf") {
    TempDir dir("output");
    const auto file = dir.path / "fields.h5";
    std::ofstream(dir.path / "fields.xmf") << "<Xdmf>old run</Xdmf>\n";
    const std::size_t n_seg = 4;
    const auto s = uniform(n_seg + 1, 0.0, 0.25);
    const auto s_mid = uniform(n_seg, 0.125, 0.25);
    output::FieldsH5 h5(file, s, s_mid);
    CHECK_FALSE(fs::exists(dir.path / "fields.xmf")); // it described the truncated file
    const std::vector<double> xc{0.0, 1.0}, yc{0.0, 1.0, 2.0};
    h5.add_grid(xc, yc);
    h5.append(make_snapshot(n_seg, 0));
    h5.append_grid(make_grid_snapshot(xc, yc, 0));
    h5.append(make_snapshot(n_seg, 1));
    CHECK(h5.snapshots() == 2);
    CHECK(h5.grid_snapshots() == 1);
    H5::H5File f(file.string(), H5F_ACC_RDONLY);
    std::vector<hsize_t> dims;
    read_dataset(f, "x", dims);
    CHECK(dims == std::vector<hsize_t>{2, n_seg + 1});
    read_dataset(f, "/fluid/u", dims);
    CHECK(dims == std::vector<hsize_t>{1, 3, 2});
    CHECK(fs::exists(dir.path / "fields.xmf"));
  }

  TEST_CASE("write_line_probe writes x,y,u,v,p that read back exactly, atomically") {
    TempDir dir("output");
    LineSample s;
    s.name = "wake_x2";
    for (int i = 0; i < 7; ++i) {
      s.x.push_back(2.0);
      s.y.push_back(-1.0 + i / 3.0);
      s.u.push_back(1.0 - std::exp(-i * 0.7) / 3.0);
      s.v.push_back(i == 3 ? -0.0 : 1e-300 * i);
      s.p.push_back(i == 6 ? std::numeric_limits<double>::quiet_NaN() : 6.02214076e23 / (i + 1));
    }
    const auto file = dir.path / "line_wake_x2.csv";
    CHECK(output::line_probe_path(dir.path, s.name) == file);
    output::write_line_probe(dir.path, LineSample{s.name, {9.0}, {9.0}, {9.0}, {9.0}, {9.0}});
    output::write_line_probe(dir.path, s); // replaces the first file
    CHECK_FALSE(fs::exists(dir.path / "line_wake_x2.csv.tmp"));

    const auto lines = read_lines(file);
    REQUIRE(lines.size() == s.x.size() + 1);
    CHECK(lines[0] == "x,y,u,v,p");
    for (std::size_t r = 0; r < s.x.size(); ++r) {
      const auto fields = split(lines[r + 1], ',');
      REQUIRE(fields.size() == 5);
      const double want[5] = {s.x[r], s.y[r], s.u[r], s.v[r], s.p[r]};
      for (std::size_t c = 0; c < 5; ++c) {
        INFO("row " << r << " column " << c << ": " << fields[c]);
        const double got = std::stod(fields[c]);
        if (std::isnan(want[c]))
          CHECK(std::isnan(got));
        else
          CHECK(got == want[c]);
      }
    }
    CHECK(std::signbit(std::stod(split(lines[4], ',')[3]))); // -0.0 keeps its sign
  }

  TEST_CASE("write_line_probe rejects bad names, ragged samples and unwritable directories") {
    TempDir dir("output");
    const LineSample good{"probe", {0.0, 1.0}, {0.0, 0.0}, {1.0, 1.0}, {0.0, 0.0}, {0.5, 0.4}};
    for (const char* name : {"", "../up", "a/b", ".hidden", "a b", "x,y"}) {
      INFO("name '" << name << "'");
      LineSample s = good;
      s.name = name;
      CHECK_THROWS_AS(output::write_line_probe(dir.path, s), std::invalid_argument);
    }
    LineSample ragged = good;
    ragged.p.pop_back();
    CHECK_THROWS_AS(output::write_line_probe(dir.path, ragged), std::invalid_argument);
    CHECK(fs::is_empty(dir.path)); // nothing written for any of them

    const auto missing = dir.path / "no_such_dir";
    const auto want = output::line_probe_path(missing, "probe").string();
    CHECK_THROWS_WITH_AS(output::write_line_probe(missing, good), doctest::Contains(want.c_str()),
                         std::runtime_error);
    CHECK_FALSE(fs::exists(missing));

    const LineSample empty{"empty", {}, {}, {}, {}, {}};
    output::write_line_probe(dir.path, empty); // a probe with no points: header only
    CHECK(read_lines(dir.path / "line_empty.csv") == std::vector<std::string>{"x,y,u,v,p"});
  }

} // TEST_SUITE("output")

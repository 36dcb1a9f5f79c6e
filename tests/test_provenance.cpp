// Provenance (src/util/provenance.hpp): what summary.json, analysis.json and the root
// attributes of fields.h5 and checkpoint.h5 say about the build that wrote them.
#include <doctest/doctest.h>

#include "test_helpers.hpp"

#include "output/checkpoint_h5.hpp"
#include "output/fields_h5.hpp"
#include "util/provenance.hpp"

#include <H5Cpp.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace piezoflag;

namespace {
std::string root_string(const fs::path& file, const std::string& name) {
  H5::H5File f(file.string(), H5F_ACC_RDONLY);
  H5::Attribute a = f.openAttribute(name);
  std::string s;
  a.read(a.getStrType(), s);
  return s;
}
} // namespace

TEST_SUITE("provenance" * piezoflag::testing::unit) {
  TEST_CASE("provenance names the version, the commit, the build, host, date and case") {
    set_provenance_case("");
    nlohmann::json p = provenance();
    for (const char* k : {"version", "git_describe", "git_hash", "build_type", "cxx_flags",
                          "compiler", "host", "date"}) {
      INFO(k);
      REQUIRE(p.contains(k));
      CHECK_FALSE(p[k].get<std::string>().empty());
    }
    CHECK(p["version"] == std::string(version()));
    CHECK(p["openmp_threads"].get<int>() >= 1);
    CHECK_FALSE(p.contains("case"));
    CHECK(version_line().find(std::string(build_git_describe())) != std::string::npos);

    set_provenance_case("[run]\nt_end = 1.0\n");
    p = provenance();
    CHECK(p["case"] == "[run]\nt_end = 1.0\n");
    CHECK(p["case_hash"] == text_hash("[run]\nt_end = 1.0\n"));
    CHECK(text_hash("a") != text_hash("b"));
    CHECK(text_hash("").size() == 16);
    set_provenance_case("");
  }

  TEST_CASE("fields.h5 and checkpoint.h5 carry the provenance as root attributes") {
    piezoflag::testing::TempDir dir("provenance");
    set_provenance_case("[flag]\nstiffness = 2.0\n");
    {
      const std::vector<double> s{0.0, 0.5, 1.0}, s_mid{0.25, 0.75};
      output::FieldsH5 h5(dir.path / "fields.h5", s, s_mid);
    }
    Checkpoint c;
    c.t = 1.5;
    c.arrays["x"] = {1.0, 2.0};
    write_checkpoint(dir.path / "checkpoint.h5", c);
    for (const char* name : {"fields.h5", "checkpoint.h5"}) {
      INFO(name);
      const fs::path f = dir.path / name;
      CHECK(root_string(f, "provenance_git_hash") == std::string(build_git_hash()));
      CHECK(root_string(f, "provenance_version") == std::string(version()));
      CHECK(root_string(f, "provenance_case") == "[flag]\nstiffness = 2.0\n");
      const auto j = nlohmann::json::parse(root_string(f, "provenance"));
      CHECK(j["case_hash"] == text_hash("[flag]\nstiffness = 2.0\n"));
      CHECK(j["build_type"] == root_string(f, "provenance_build_type"));
    }
    // The checkpoint still reads back as before.
    const Checkpoint r = read_checkpoint(dir.path / "checkpoint.h5");
    CHECK(r.t == 1.5);
    CHECK(r.arrays.size() == 1);
    set_provenance_case("");
  }
}

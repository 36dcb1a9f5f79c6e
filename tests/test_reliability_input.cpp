// Bad input found by an adversarial user, each class fixed at its root: a duplicated key
// named as written, a case file read with a size cap, a key of one model refused with
// another, --set into an array of tables, and log ranges near the largest double.
#include <cmath>
#include <string>

#include <filesystem>
#include <fstream>
#include <cstdint>
#include "config.hpp"
#include "piezoflag/errors.hpp"
#include "sweep/sweep_file.hpp"
#include "test_helpers.hpp"

using namespace piezoflag;
using piezoflag::testing::check_contains;

namespace {

template <class F> std::string input_error_of(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  FAIL_CHECK("no InputError");
  return {};
}

const char* kTwoBodies = R"(
[fluid]
model = "navier_stokes"
[[body]]
kind = "cylinder"
center = [1.0, 0.5]
diameter = 0.2
[[body]]
kind = "cylinder"
center = [1.0, -0.5]
diameter = 0.2
)";

} // namespace

TEST_SUITE("reliability_input" * piezoflag::testing::unit) {
  TEST_CASE("a key given twice is named as the file writes it") {
    // toml++ renders a quoted key as '"t_t_end" ' (garbled); the message quotes the line
    const std::string m = input_error_of(
        [] { parse_case("[run]\n\"t_end\" = 1.0\n\"t_end\" = 2.0\n", "dup.toml"); });
    check_contains(m, {"the key \"t_end\" is given twice", "dup.toml:3"});
    check_contains(input_error_of([] { parse_case("[run]\nt_end = 1.0\nt_end = 2.0\n", "d"); }),
                   {"the key t_end is given twice"});
  }

  TEST_CASE("a case file is read with a size cap: /dev/zero is refused, not read into memory") {
    check_contains(input_error_of([] { load_case("/dev/zero"); }),
                   {"/dev/zero", "not a regular file"});
    // A regular file above the cap (sparse: no disk is used) is refused by its size.
    const piezoflag::testing::TempDir tmp("case_cap");
    const std::filesystem::path big = tmp.path / "big.toml";
    { std::ofstream(big) << "[run]\n"; }
    std::filesystem::resize_file(big, (std::uintmax_t(16) << 20) + 4096);
    check_contains(input_error_of([&] { load_case(big.string()); }),
                   {"big.toml", "larger than 16 MiB"});
  }

  TEST_CASE("flag.position without a fluid is refused as a key of another model is") {
    check_contains(input_error_of([] { parse_case("[flag]\nposition = [1, 0]\n", "p.toml"); }),
                   {"flag.position", "navier_stokes", "p.toml:2"});
    // and the resolved case of a structure run does not write it, so it reads back
    const Params p = parse_case("[flag]\nstiffness = 2.0\n", "s.toml");
    CHECK(resolved_toml(p).find("position") == std::string::npos);
    CHECK(parse_case(resolved_toml(p), "config.toml").flag.stiffness == 2.0);
  }

  TEST_CASE("--set reaches an entry of an array of tables by its 0-based index") {
    const Params p = parse_case(kTwoBodies, "b.toml", {"body.1.diameter=0.3"});
    REQUIRE(p.bodies.size() == 2);
    CHECK(p.bodies[0].diameter == 0.2);
    CHECK(p.bodies[1].diameter == 0.3);
    CHECK(p.bodies[1].center == std::array{1.0, -0.5}); // the rest of the entry is kept
    check_contains(input_error_of([] { parse_case(kTwoBodies, "b", {"body.2.diameter=1"}); }),
                   {"body.2", "2 entries"});
    check_contains(input_error_of([] { parse_case(kTwoBodies, "b", {"body.x.diameter=1"}); }),
                   {"0-based index", "body.0.KEY=VALUE"});
    // the entry's own checks still apply, naming the entry
    check_contains(input_error_of([] { parse_case(kTwoBodies, "b", {"body.0.diameter=-1"}); }),
                   {"body[0].diameter"});
  }

  TEST_CASE("log and linear ranges near the largest double do not overflow") {
    // 0.1 to 1e308: the midpoint is sqrt(0.1 * 1e308) = 1e153.5; to / from overflowed
    const auto v = sweep::range_values(0.1, 1e308, 3, sweep::Spacing::Log);
    REQUIRE(v.size() == 3u);
    CHECK(std::isfinite(v[1]));
    CHECK(v[1] == doctest::Approx(std::pow(10.0, 153.5)).epsilon(1e-12));
    const auto w = sweep::range_values(-1e308, 1e308, 3, sweep::Spacing::Linear);
    CHECK(w[1] == 0.0); // to - from overflowed
  }
}

// Case files: defaults, every key, every kind of bad input, --set overrides, round trips.

#include <doctest/doctest.h>

#include "test_helpers.hpp"

#include <array>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "config.hpp"
#include "config/case_schema.hpp"
#include "piezoflag/enum_names.hpp"
#include "piezoflag/errors.hpp"
#include "piezoflag/params.hpp"

using namespace piezoflag;

namespace {

/// The message of the InputError that parsing throws; fails the test when none is thrown.
std::string error_of(std::string_view toml, const std::vector<std::string>& overrides = {}) {
  try {
    parse_case(toml, "case.toml", overrides);
  } catch (const InputError& e) {
    return e.what();
  }
  FAIL_CHECK("expected an InputError for: " << toml);
  return {};
}

/// Every substring must occur in the message (reported one by one on failure).
void check_contains(const std::string& message, std::initializer_list<const char*> parts) {
  for (const char* part : parts) {
    INFO("message: " << message);
    CHECK_MESSAGE(message.find(part) != std::string::npos, "missing: " << std::string(part));
  }
}

void check_same_axis(const GridAxisParams& a, const GridAxisParams& b) {
  CHECK(a.range == b.range);
  CHECK(a.cells == b.cells);
  CHECK(a.uniform == b.uniform);
  CHECK(a.spacing == b.spacing);
}

void check_same_ns(const NavierStokesParams& a, const NavierStokesParams& b) {
  CHECK(a.re == b.re);
  CHECK(a.inflow_speed == b.inflow_speed);
  CHECK(a.cfl == b.cfl);
  CHECK(a.dt == b.dt);
  CHECK(a.max_stretch == b.max_stretch);
  CHECK(a.steady_tol == b.steady_tol);
  CHECK(a.body_force == b.body_force);
  check_same_axis(a.x, b.x);
  check_same_axis(a.y, b.y);
  CHECK(a.boundary.left == b.boundary.left);
  CHECK(a.boundary.right == b.boundary.right);
  CHECK(a.boundary.bottom == b.boundary.bottom);
  CHECK(a.boundary.top == b.boundary.top);
  CHECK(a.boundary.left_speed == b.boundary.left_speed);
  CHECK(a.boundary.right_speed == b.boundary.right_speed);
  CHECK(a.boundary.bottom_speed == b.boundary.bottom_speed);
  CHECK(a.boundary.top_speed == b.boundary.top_speed);
  CHECK(a.initial == b.initial);
  CHECK(a.linear_solver == b.linear_solver);
  REQUIRE(a.lines.size() == b.lines.size());
  for (std::size_t k = 0; k < a.lines.size(); ++k) {
    CAPTURE(k);
    CHECK(a.lines[k].name == b.lines[k].name);
    CHECK(a.lines[k].from == b.lines[k].from);
    CHECK(a.lines[k].to == b.lines[k].to);
    CHECK(a.lines[k].n == b.lines[k].n);
  }
}

/// Field-by-field equality, exact: the round trip must give the same bits.
void check_same(const Params& a, const Params& b) {
  CHECK(a.run.t_end == b.run.t_end);
  CHECK(a.run.sample_dt == b.run.sample_dt);
  CHECK(a.run.field_dt == b.run.field_dt);
  CHECK(a.run.grid_field_every == b.run.grid_field_every);
  CHECK(a.run.out == b.run.out);
  CHECK(a.flag.n_segments == b.flag.n_segments);
  CHECK(a.flag.mass_ratio == b.flag.mass_ratio);
  CHECK(a.flag.stiffness == b.flag.stiffness);
  CHECK(a.flag.froude == b.flag.froude);
  CHECK(a.flag.gravity_direction[0] == b.flag.gravity_direction[0]);
  CHECK(a.flag.gravity_direction[1] == b.flag.gravity_direction[1]);
  CHECK(a.flag.ends == b.flag.ends);
  CHECK(a.flag.orientation == b.flag.orientation);
  CHECK(a.flag.initial.shape == b.flag.initial.shape);
  CHECK(a.flag.initial.amplitude == b.flag.initial.amplitude);
  CHECK(a.flag.initial.curvature == b.flag.initial.curvature);
  CHECK(a.flag.heave.amplitude == b.flag.heave.amplitude);
  CHECK(a.flag.heave.omega == b.flag.heave.omega);
  CHECK(a.circuit.alpha == b.circuit.alpha);
  CHECK(a.circuit.beta == b.circuit.beta);
  CHECK(a.circuit.omega0 == b.circuit.omega0);
  CHECK(a.has_flag == b.has_flag);
  CHECK(a.fluid.model == b.fluid.model);
  check_same_ns(a.fluid.ns, b.fluid.ns);
  CHECK(a.solver.method == b.solver.method);
  CHECK(a.solver.rtol == b.solver.rtol);
  CHECK(a.solver.atol == b.solver.atol);
  CHECK(a.solver.dt == b.solver.dt);
  CHECK(a.solver.max_order == b.solver.max_order);
  CHECK(a.solver.max_step == b.solver.max_step);
  CHECK(a.solver.max_steps == b.solver.max_steps);
  CHECK(a.solver.newton_tol == b.solver.newton_tol);
  CHECK(a.solver.newton_max_iter == b.solver.newton_max_iter);
}

/// Every key set away from its default.
constexpr const char* kFullCase = R"(
[run]
t_end = 25.5
sample_dt = 0.02
field_dt = 0.5
out = "runs/full case"

[flag]
n_segments = 64
mass_ratio = 0.3
stiffness = 0.15
froude = 2
gravity_direction = [0, -3]
ends = "pinned-pinned"
orientation = "regular"

[flag.initial]
shape = "arc"
amplitude = -0.25
curvature = 1.5

[flag.heave]
amplitude = 0.1
omega = 3.0

[circuit]
alpha = 0.4
beta = 2.5
omega0 = 1.25

[fluid]
model = "none"

[solver]
method = "fixed_step"
rtol = 1e-8
atol = 1e-12
dt = 2.5e-4
max_order = 3
max_step = 0.05
max_steps = 5000
newton_tol = 1e-9
newton_max_iter = 7
)";

constexpr double kTwoPi = 6.283185307179586;

/// Every navier_stokes key set away from its default, a flag in the flow.
constexpr const char* kNavierStokesCase = R"(
[flag]
stiffness = 0.2

[fluid]
model = "navier_stokes"
re = 150.5
inflow_speed = 2
cfl = 1
dt = 1e-3
max_stretch = 1.25
steady_tol = 1e-6
body_force = [0.5, -1]
initial = "rest"
linear_solver = "cholmod"

[fluid.x]
range = [-4, 12.5]
cells = 300
uniform = [-1, 3]
spacing = 0.02

[fluid.y]
range = [-6.0, 6.0]
cells = 8
spacing = 0

[fluid.boundary]
left = "no_slip"
right = "outflow"
bottom = "no_slip"
top = "free_slip"
left_speed = -0.5
bottom_speed = 0.25

[[fluid.lines]]
name = "wake_1"
from = [2, -1.5]
to = [2.0, 1.5]
n = 11

[[fluid.lines]]
name = "centre-line"
from = [-4, 0]
to = [12.5, 6]
n = 2
)";

/// A navier_stokes case: `fluid_keys` go into [fluid], then `tables` (sub-tables).
std::string ns_case(std::string_view fluid_keys, std::string_view tables = "") {
  return "[fluid]\nmodel = \"navier_stokes\"\n" + std::string(fluid_keys) + "\n" +
         std::string(tables);
}

} // namespace

TEST_SUITE("config" * piezoflag::testing::unit) {

  TEST_CASE("an empty case gives the defaults of params.hpp") {
    check_same(parse_case("", "empty.toml"), Params{});
  }

  TEST_CASE("the defaults round-trip through resolved_toml") {
    const std::string text = resolved_toml(Params{});
    check_same(parse_case(text, "config.toml"), Params{});
    CHECK(resolved_toml(parse_case(text, "config.toml")) == text);
  }

  TEST_CASE("a full case parses to the values written") {
    const Params p = parse_case(kFullCase, "full.toml");
    CHECK(p.run.t_end == 25.5);
    CHECK(p.run.sample_dt == 0.02);
    CHECK(p.run.field_dt == 0.5);
    CHECK(p.run.out == "runs/full case");
    CHECK(p.flag.n_segments == 64);
    CHECK(p.flag.mass_ratio == 0.3);
    CHECK(p.flag.stiffness == 0.15);
    CHECK(p.flag.froude == 2.0); // an integer where a float is expected is taken
    CHECK(p.flag.gravity_direction[0] == 0.0);
    CHECK(p.flag.gravity_direction[1] == -1.0); // normalised
    CHECK(p.flag.ends == Ends::PinnedPinned);
    CHECK(p.flag.orientation == Orientation::Regular);
    CHECK(p.flag.initial.shape == ShapeKind::Arc);
    CHECK(p.flag.initial.amplitude == -0.25);
    CHECK(p.flag.initial.curvature == 1.5);
    CHECK(p.flag.heave.amplitude == 0.1);
    CHECK(p.flag.heave.omega == 3.0);
    CHECK(p.circuit.alpha == 0.4);
    CHECK(p.circuit.beta == 2.5);
    CHECK(p.circuit.omega0 == 1.25);
    CHECK(p.fluid.model == FluidModelKind::None);
    CHECK(p.solver.method == Method::FixedStep);
    CHECK(p.solver.rtol == 1e-8);
    CHECK(p.solver.atol == 1e-12);
    CHECK(p.solver.dt == 2.5e-4);
    CHECK(p.solver.max_order == 3);
    CHECK(p.solver.max_step == 0.05);
    CHECK(p.solver.max_steps == 5000);
    CHECK(p.solver.newton_tol == 1e-9);
    CHECK(p.solver.newton_max_iter == 7);
  }

  TEST_CASE("a non-default case round-trips through resolved_toml") {
    Params p = parse_case(kFullCase, "full.toml");
    p.flag.gravity_direction = {0.6, 0.8}; // unit to rounding: must come back bit for bit
    p.flag.initial.curvature = 6.283185307179586;
    p.solver.rtol = 0.1 + 0.2; // a value whose shortest text has 17 digits
    p.run.out = "quote \" and backslash \\ in a path\n\twith 'ü' and \x01";
    const std::string text = resolved_toml(p);
    check_same(parse_case(text, "config.toml"), p);
    CHECK(text.find("[flag.initial]") != std::string::npos);
    CHECK(text.find("ends = \"pinned-pinned\"") != std::string::npos);
    CHECK(text.find("froude = 2.0") != std::string::npos); // floats stay floats
  }

  TEST_CASE("enum names") {
    CHECK(std::string(to_string(Ends::PinnedFree)) == "pinned-free");
    CHECK(std::string(to_string(Orientation::Inverted)) == "inverted");
    CHECK(std::string(to_string(ShapeKind::Sine)) == "sine");
    CHECK(std::string(to_string(Method::FixedStep)) == "fixed_step");
  }

  TEST_CASE("gravity_direction is normalised and must be a nonzero pair") {
    const Params p = parse_case("[flag]\ngravity_direction = [3, 4.0]\n", "case.toml");
    CHECK(p.flag.gravity_direction[0] == doctest::Approx(0.6).epsilon(1e-15));
    CHECK(p.flag.gravity_direction[1] == doctest::Approx(0.8).epsilon(1e-15));
    check_contains(error_of("[flag]\ngravity_direction = [0, 0]\n"),
                   {"flag.gravity_direction = [0, 0]", "out of range", "nonzero", "case.toml:2:"});
    check_contains(error_of("[flag]\ngravity_direction = [1, 0, 0]\n"),
                   {"flag.gravity_direction", "[1, 0, 0]", "array of 2 numbers"});
    check_contains(error_of("[flag]\ngravity_direction = [1, \"x\"]\n"),
                   {"flag.gravity_direction", "array of 2 numbers"});
  }

  TEST_CASE("rule 1: unknown keys and sections are errors naming path, place and allowed keys") {
    check_contains(error_of("[flag]\nstifness = 0.4\n"),
                   {"unknown key 'flag.stifness'", "case.toml:2:1", "allowed keys in [flag]",
                    "stiffness", "n_segments", "gravity_direction", "initial", "heave"});
    check_contains(error_of("[flag.initial]\nshap = \"arc\"\n"),
                   {"'flag.initial.shap'", "case.toml:2:1", "shape", "amplitude", "curvature"});
    check_contains(
        error_of("[run]\nt_end = 1\n\n[solvr]\nrtol = 1e-6\n"),
        {"unknown section [solvr]", "case.toml:4:", "run", "flag", "circuit", "fluid", "solver"});
    check_contains(error_of("t_end = 1\n"),
                   {"unknown key 't_end'", "case.toml:1:1", "allowed sections"});
    // A typo is reported before a cross-key check that it would otherwise trigger.
    check_contains(error_of("[flag.heave]\namplitude = 0.1\nomgea = 2\n"),
                   {"unknown key 'flag.heave.omgea'", "omega"});
  }

  TEST_CASE("rule 2: wrong types name key, value and expected type") {
    check_contains(error_of("[flag]\nstiffness = \"0.4\"\n"),
                   {"flag.stiffness = \"0.4\"", "wrong type", "number", "case.toml:2:13"});
    check_contains(error_of("[flag]\nn_segments = 10.0\n"),
                   {"flag.n_segments = 10.0", "wrong type", "an integer"});
    check_contains(error_of("[solver]\nmax_steps = 1.5e3\n"), {"solver.max_steps", "an integer"});
    check_contains(error_of("[circuit]\nbeta = true\n"), {"circuit.beta = true", "number"});
    check_contains(error_of("[flag]\nends = 1\n"),
                   {"flag.ends = 1", "a string", "\"clamped-free\""});
    check_contains(error_of("[run]\nout = 3\n"), {"run.out = 3", "a string"});
    check_contains(error_of("flag = 3\n"), {"flag = 3", "a table"});
    check_contains(error_of("[flag]\ninitial = 1\n"), {"flag.initial = 1", "a table"});
    // An integer where a float is expected is accepted.
    CHECK(parse_case("[flag]\nstiffness = 2\n", "case.toml").flag.stiffness == 2.0);
  }

  TEST_CASE("rule 3: out-of-range values name key, value and allowed range") {
    CHECK_THROWS_WITH_AS(parse_case("# case\n[flag]\nn_segments = 2\n", "case.toml"),
                         "flag.n_segments = 2 is out of range: allowed 4 <= n_segments <= 100000 "
                         "(case.toml:3:14)",
                         InputError);
    struct Bad {
      const char* toml;
      const char* key;
      const char* allowed;
    };
    const Bad cases[] = {
        {"[run]\nt_end = 0\n", "run.t_end = 0", "0 < t_end < 1000000000000"},
        {"[run]\nsample_dt = -0.1\n", "run.sample_dt = -0.1", "0 < sample_dt < 1000000000000"},
        {"[run]\nfield_dt = -1\n", "run.field_dt = -1", "0 <= field_dt <= 1000000000000"},
        {"[run]\nout = \"\"\n", "run.out = \"\"", "non-empty"},
        {"[flag]\nn_segments = 100001\n", "flag.n_segments = 100001", "4 <= n_segments <= 100000"},
        {"[flag]\nmass_ratio = 0\n", "flag.mass_ratio = 0", "1e-06 <= mass_ratio <= 1000000"},
        {"[flag]\nstiffness = -1\n", "flag.stiffness = -1", "1e-06 <= stiffness <= 1000000"},
        {"[flag]\nfroude = -0.5\n", "flag.froude = -0.5", "0 <= froude <= 1000000"},
        {"[flag.initial]\namplitude = 0.6\n", "flag.initial.amplitude = 0.6",
         "-0.5 <= amplitude <= 0.5"},
        {"[flag.initial]\ncurvature = -6.3\n", "flag.initial.curvature = -6.3",
         "-6.283185307179586 <= curvature <= 6.283185307179586"},
        {"[flag.heave]\namplitude = -0.51\nomega = 1\n", "flag.heave.amplitude = -0.51",
         "-0.5 <= amplitude <= 0.5"},
        {"[flag.heave]\nomega = -1\n", "flag.heave.omega = -1", "0 <= omega <= 10000"},
        {"[flag.heave]\namplitude = 0.1\n", "flag.heave.omega = 0",
         "omega > 0 when flag.heave.amplitude != 0"},
        {"[circuit]\nalpha = 10.5\n", "circuit.alpha = 10.5", "0 <= alpha <= 10"},
        {"[circuit]\nalpha = -0.1\n", "circuit.alpha = -0.1", "0 <= alpha <= 10"},
        {"[circuit]\nbeta = 0\n", "circuit.beta = 0", "1e-06 <= beta <= 1000000"},
        {"[circuit]\nomega0 = -2\n", "circuit.omega0 = -2", "0 <= omega0 <= 10000"},
        {"[solver]\nrtol = 1\n", "solver.rtol = 1", "1e-14 <= rtol < 1"},
        {"[solver]\nrtol = 0\n", "solver.rtol = 0", "1e-14 <= rtol < 1"},
        {"[solver]\natol = 0\n", "solver.atol = 0", "1e-20 <= atol <= 1"},
        {"[solver]\ndt = -1e-3\n", "solver.dt = -0.001", "0 < dt < 1000000"},
        {"[flag]\nmass_ratio = 0.0\n", "flag.mass_ratio = 0.0", "1e-06 <= mass_ratio <= 1000000"},
        {"[solver]\nmax_order = 6\n", "solver.max_order = 6", "1 <= max_order <= 5"},
        {"[solver]\nmax_order = 0\n", "solver.max_order = 0", "1 <= max_order <= 5"},
        {"[solver]\nmax_step = -1\n", "solver.max_step = -1", "0 <= max_step <= 1000000000000"},
        {"[solver]\nmax_steps = 0\n", "solver.max_steps = 0", "max_steps >= 1"},
        {"[solver]\nnewton_tol = 0\n", "solver.newton_tol = 0", "1e-15 <= newton_tol <= 1"},
        {"[solver]\nnewton_max_iter = 0\n", "solver.newton_max_iter = 0",
         "1 <= newton_max_iter <= 2147483647"},
        {"[solver]\nnewton_max_iter = 3000000000\n", "solver.newton_max_iter = 3000000000",
         "newton_max_iter <= 2147483647"},
    };
    for (const Bad& bad : cases) {
      CAPTURE(bad.toml);
      check_contains(error_of(bad.toml), {bad.key, "out of range", bad.allowed, "case.toml:"});
    }
  }

  TEST_CASE("rule 3: the ends of closed ranges are accepted") {
    const Params p = parse_case(R"(
[flag]
n_segments = 4
[flag.initial]
amplitude = -0.5
curvature = 6.283185307179586
[flag.heave]
amplitude = 0.5
omega = 0.5
[circuit]
alpha = 10
omega0 = 0
[solver]
max_order = 1
max_step = 0
)",
                                "case.toml");
    CHECK(p.flag.n_segments == 4);
    CHECK(p.flag.initial.amplitude == -0.5);
    CHECK(p.flag.initial.curvature == 6.283185307179586);
    CHECK(p.flag.heave.amplitude == 0.5);
    CHECK(p.circuit.alpha == 10.0);
    CHECK(p.solver.max_order == 1);
    CHECK(parse_case("[flag]\nn_segments = 100000\n", "c").flag.n_segments == 100000);
  }

  TEST_CASE("rule 4: unknown enum strings list the allowed ones") {
    check_contains(error_of("[flag]\nends = \"clamped\"\n"),
                   {"flag.ends = \"clamped\"",
                    "\"clamped-free\", \"pinned-free\", \"pinned-pinned\"", "case.toml:2:8"});
    check_contains(error_of("[flag]\norientation = \"upside-down\"\n"),
                   {"flag.orientation", "\"inverted\", \"regular\""});
    check_contains(error_of("[flag.initial]\nshape = \"circle\"\n"),
                   {"flag.initial.shape = \"circle\"", "\"straight\", \"sine\", \"arc\""});
    check_contains(error_of("[solver]\nmethod = \"rk4\"\n"),
                   {"solver.method = \"rk4\"", "\"ida\", \"fixed_step\""});
    check_contains(error_of("[fluid]\nmodel = \"potential\"\n"),
                   {"fluid.model = \"potential\"", "\"none\""});
    CHECK(parse_case("[flag]\nends = \"pinned-free\"\n", "c").flag.ends == Ends::PinnedFree);
  }

  TEST_CASE("rule 5: TOML syntax errors carry the toml++ description and the place") {
    check_contains(error_of("[flag]\nstiffness = \n"), {"TOML syntax error", "case.toml:2:"});
    check_contains(error_of("[flag\n"), {"TOML syntax error", "case.toml:1:"});
    check_contains(error_of("[run]\nt_end = 1\nt_end = 2\n"), {"TOML syntax error", "t_end"});
  }

  TEST_CASE("rule 6: a missing file, and a file on disk") {
    CHECK_THROWS_WITH_AS(load_case("/nonexistent/dir/x.toml"),
                         doctest::Contains("cannot open case file '/nonexistent/dir/x.toml': "),
                         InputError);
    const auto path = std::filesystem::temp_directory_path() /
                      ("piezoflag_test_config_" + std::to_string(::getpid()) + ".toml");
    {
      std::ofstream out(path);
      out << "[flag]\nstiffness = 0.25\nn_segments = 3\n";
    }
    check_contains(
        [&] {
          try {
            load_case(path.string());
          } catch (const InputError& e) {
            return std::string(e.what());
          }
          return std::string();
        }(),
        {"flag.n_segments = 3", (path.string() + ":3:14").c_str()});
    CHECK(load_case(path.string(), {"flag.n_segments=8"}).flag.stiffness == 0.25);
    std::filesystem::remove(path);
  }

  TEST_CASE("rule 7: --set overrides apply in order, after the file") {
    const char* file = "[flag]\nstiffness = 1.5\n[flag.initial]\namplitude = 0.2\n";
    const Params p = parse_case(file, "case.toml",
                                {"flag.stiffness=0.4", "solver.method=fixed_step",
                                 "flag.initial.shape=arc", "circuit.alpha = 0.5", "run.out=\"a b\"",
                                 "flag.gravity_direction=[0, 1]", "run.t_end=3", "run.t_end=4"});
    CHECK(p.flag.stiffness == 0.4);
    CHECK(p.solver.method == Method::FixedStep); // a bare word is taken as a string
    CHECK(p.flag.initial.shape == ShapeKind::Arc);
    CHECK(p.flag.initial.amplitude == 0.2); // the rest of [flag.initial] is kept
    CHECK(p.circuit.alpha == 0.5);          // a section the file lacks
    CHECK(p.run.out == "a b");
    CHECK(p.flag.gravity_direction[1] == 1.0);
    CHECK(p.run.t_end == 4.0); // the last one wins
    CHECK(parse_case("", "c", {"solver.method=\"ida\""}).solver.method == Method::Ida);
  }

  TEST_CASE("rule 7: --set overrides go through the same validation") {
    check_contains(error_of("", {"flag.stifness=0.4"}),
                   {"unknown key 'flag.stifness'", "--set flag.stifness=0.4", "stiffness"});
    check_contains(error_of("", {"solvr.rtol=1e-3"}), {"unknown section [solvr]", "--set"});
    check_contains(error_of("[flag]\nn_segments = 10\n", {"flag.n_segments=2"}),
                   {"flag.n_segments = 2", "4 <= n_segments <= 100000", "--set flag.n_segments=2"});
    check_contains(error_of("", {"solver.rtol=abc"}),
                   {"solver.rtol = \"abc\"", "wrong type", "number", "--set"});
    check_contains(error_of("", {"solver.method=rk4"}), {"solver.method = \"rk4\"", "\"ida\""});
    check_contains(error_of("", {"flag.n_segments=8.5"}), {"flag.n_segments", "an integer"});
    check_contains(error_of("", {"flag.heave.amplitude=0.1"}),
                   {"flag.heave.omega = 0", "omega > 0", "--set"});
  }

  TEST_CASE("rule 7: malformed --set") {
    check_contains(error_of("", {"flag.stiffness"}), {"malformed --set 'flag.stiffness'", "="});
    check_contains(error_of("", {"=1"}), {"malformed --set '=1'"});
    check_contains(error_of("", {"flag..stiffness=1"}), {"malformed --set"});
    check_contains(error_of("", {"run.t_end=1\nrun.out=\"x\""}), {"malformed --set"});
    check_contains(error_of("", {"run.out=\xff"}), {"malformed --set"});
  }

  TEST_CASE("rule 8: non-finite floats are errors") {
    for (const char* value : {"nan", "inf", "-inf", "+inf"}) {
      CAPTURE(value);
      check_contains(error_of(std::string("[flag]\nstiffness = ") + value + "\n"),
                     {"flag.stiffness", "not a finite number", "1e-06 <= stiffness <= 1000000", "case.toml:2:13"});
      check_contains(error_of("", {std::string("run.t_end=") + value}),
                     {"run.t_end", "not a finite number", "--set"});
    }
    check_contains(error_of("[flag]\ngravity_direction = [inf, 0]\n"),
                   {"flag.gravity_direction", "nonzero"});
  }

  TEST_CASE("navier_stokes: an empty [fluid] of that model gives the defaults of params.hpp") {
    const Params p = parse_case("[fluid]\nmodel = \"navier_stokes\"\n", "case.toml");
    CHECK(p.fluid.model == FluidModelKind::NavierStokes);
    check_same_ns(p.fluid.ns, NavierStokesParams{});
    // The paper's flag grid.
    CHECK(p.fluid.ns.x.cells == 500);
    CHECK(p.fluid.ns.y.cells == 400);
    CHECK(p.fluid.ns.x.spacing == 0.011);
    CHECK(p.fluid.ns.boundary.left == BoundaryKind::Inflow);
    CHECK(p.fluid.ns.boundary.right == BoundaryKind::Outflow);
    CHECK(p.fluid.ns.boundary.top == BoundaryKind::FreeSlip);
    CHECK(p.fluid.ns.lines.empty());
    // model = "none" leaves the navier_stokes keys at their defaults too.
    check_same_ns(parse_case("", "case.toml").fluid.ns, NavierStokesParams{});
  }

  TEST_CASE("navier_stokes: a full case parses to the values written") {
    const Params p = parse_case(kNavierStokesCase, "ns.toml");
    const NavierStokesParams& ns = p.fluid.ns;
    CHECK(p.has_flag);
    CHECK(p.flag.stiffness == 0.2);
    CHECK(ns.re == 150.5);
    CHECK(ns.inflow_speed == 2.0);
    CHECK(ns.cfl == 1.0);
    CHECK(ns.dt == 1e-3);
    CHECK(ns.max_stretch == 1.25);
    CHECK(ns.steady_tol == 1e-6);
    CHECK(ns.body_force == std::array{0.5, -1.0});
    CHECK(ns.initial == FluidInit::Rest);
    CHECK(ns.linear_solver == FluidSolverKind::Cholmod);
    CHECK(ns.x.range == std::array{-4.0, 12.5});
    CHECK(ns.x.cells == 300);
    CHECK(ns.x.uniform == std::array{-1.0, 3.0});
    CHECK(ns.x.spacing == 0.02);
    CHECK(ns.y.range == std::array{-6.0, 6.0});
    CHECK(ns.y.cells == 8);
    CHECK(ns.y.uniform == NavierStokesParams{}.y.uniform); // not written: the default
    CHECK(ns.y.spacing == 0.0);
    CHECK(ns.boundary.left == BoundaryKind::NoSlip);
    CHECK(ns.boundary.right == BoundaryKind::Outflow);
    CHECK(ns.boundary.bottom == BoundaryKind::NoSlip);
    CHECK(ns.boundary.top == BoundaryKind::FreeSlip);
    CHECK(ns.boundary.left_speed == -0.5);
    CHECK(ns.boundary.right_speed == 0.0);
    CHECK(ns.boundary.bottom_speed == 0.25);
    CHECK(ns.boundary.top_speed == 0.0);
    REQUIRE(ns.lines.size() == 2);
    CHECK(ns.lines[0].name == "wake_1");
    CHECK(ns.lines[0].from == std::array{2.0, -1.5});
    CHECK(ns.lines[0].to == std::array{2.0, 1.5});
    CHECK(ns.lines[0].n == 11);
    CHECK(ns.lines[1].name == "centre-line");
    CHECK(ns.lines[1].from == std::array{-4.0, 0.0}); // the domain's corners are inside
    CHECK(ns.lines[1].to == std::array{12.5, 6.0});
    CHECK(ns.lines[1].n == 2);
  }

  TEST_CASE("navier_stokes: a case with sub-tables and lines round-trips through resolved_toml") {
    Params p = parse_case(kNavierStokesCase, "ns.toml");
    p.fluid.ns.re = 0.1 + 0.2; // 17 significant digits
    p.fluid.ns.x.range[0] = -2 * kTwoPi;
    p.fluid.ns.x.uniform[1] = 2 + 1.0 / 3.0;
    p.fluid.ns.lines[0].name = "a-b_C9";
    const std::string text = resolved_toml(p);
    INFO(text);
    const Params back = parse_case(text, "config.toml");
    check_same(back, p);
    CHECK(resolved_toml(back) == text);
    for (const char* part : {"[fluid.x]", "[fluid.y]", "[fluid.boundary]", "[[fluid.lines]]",
                             "linear_solver = \"cholmod\"", "initial = \"rest\"",
                             "left = \"no_slip\"", "body_force = [0.5, -1.0]", "cells = 300",
                             "name = \"centre-line\"", "[flag]", "[circuit]"})
      CHECK_MESSAGE(text.find(part) != std::string::npos, "missing: " << part);
    // The defaults of the model too, and a pure fluid scene (no [flag], no [circuit]).
    const Params scene = parse_case("[fluid]\nmodel = \"navier_stokes\"\n", "case.toml");
    const std::string scene_text = resolved_toml(scene);
    INFO(scene_text);
    check_same(parse_case(scene_text, "config.toml"), scene);
    CHECK(scene_text.find("\n[flag") == std::string::npos);
    CHECK(scene_text.find("\n[circuit]") == std::string::npos);
    CHECK(scene_text.find("[[fluid.lines]]") == std::string::npos);
    CHECK(scene_text.find("[fluid.boundary]") != std::string::npos);
    // model = "none" writes none of the navier_stokes keys.
    const std::string none_text = resolved_toml(Params{});
    CHECK(none_text.find("[fluid.") == std::string::npos);
    CHECK(none_text.find("\nre = ") == std::string::npos);
  }

  TEST_CASE("navier_stokes: enum names") {
    CHECK(std::string(to_string(BoundaryKind::Inflow)) == "inflow");
    CHECK(std::string(to_string(BoundaryKind::Outflow)) == "outflow");
    CHECK(std::string(to_string(BoundaryKind::NoSlip)) == "no_slip");
    CHECK(std::string(to_string(BoundaryKind::FreeSlip)) == "free_slip");
    CHECK(std::string(to_string(BoundaryKind::Periodic)) == "periodic");
    CHECK(std::string(to_string(FluidInit::Uniform)) == "uniform");
    CHECK(std::string(to_string(FluidInit::Rest)) == "rest");
    CHECK(std::string(to_string(FluidInit::TaylorGreen)) == "taylor_green");
    CHECK(std::string(to_string(FluidSolverKind::Fdm)) == "fdm");
    CHECK(std::string(to_string(FluidSolverKind::Cholmod)) == "cholmod");
  }

  TEST_CASE("navier_stokes: its keys with another model say which model they are for") {
    struct Bad {
      const char* toml;
      const char* what;
      const char* where;
    };
    const Bad cases[] = {
        {"[fluid]\nre = 100\n", "fluid.re = 100", "case.toml:2:1"},
        {"[fluid]\nmodel = \"none\"\ncfl = 0.5\n", "fluid.cfl = 0.5", "case.toml:3:1"},
        {"[fluid]\nmodel = \"none\"\nbody_force = [1, 0]\n", "fluid.body_force = [1, 0]",
         "case.toml:3:1"},
        {"[fluid]\nmodel = \"none\"\n[fluid.x]\ncells = 8\n", "[fluid.x]", "case.toml:3:"},
        {"[fluid.boundary]\ntop = \"no_slip\"\n", "[fluid.boundary]", "case.toml:1:"},
        {"[[fluid.lines]]\nname = \"a\"\n", "[[fluid.lines]]", "case.toml:1:"},
    };
    for (const Bad& bad : cases) {
      CAPTURE(bad.toml);
      check_contains(error_of(bad.toml),
                     {bad.what, "applies only to fluid.model = \"navier_stokes\"",
                      "(here fluid.model = \"none\")", bad.where});
    }
    // Through --set as well, and a typo is still an unknown key.
    check_contains(error_of("", {"fluid.re=100"}),
                   {"fluid.re = 100", "applies only to", "--set fluid.re=100"});
    check_contains(error_of("[fluid]\nree = 100\n"),
                   {"unknown key 'fluid.ree'", "allowed keys in [fluid]: model"});
    // With the model, the same keys are fine; its own typo lists them all.
    CHECK(parse_case("[fluid]\nre = 100\n", "c", {"fluid.model=navier_stokes"}).fluid.ns.re ==
          100.0);
    check_contains(error_of(ns_case("ree = 100")),
                   {"unknown key 'fluid.ree'", "model, re, inflow_speed, cfl", "boundary, lines"});
    check_contains(error_of(ns_case("", "[fluid.x]\ncell = 8\n")),
                   {"unknown key 'fluid.x.cell'", "range, cells, uniform, spacing"});
    check_contains(error_of(ns_case("", "[fluid.boundary]\nlid_speed = 1\n")),
                   {"unknown key 'fluid.boundary.lid_speed'", "left_speed", "top_speed"});
    check_contains(error_of(ns_case("", "[[fluid.lines]]\nname = \"a\"\npoints = 3\n")),
                   {"unknown key 'fluid.lines[0].points'", "name, from, to, n"});
  }

  TEST_CASE("navier_stokes: out-of-range values name key, value and allowed range") {
    struct Bad {
      std::string toml;
      const char* key;
      const char* allowed;
    };
    const Bad cases[] = {
        {ns_case("re = 0"), "fluid.re = 0", "0.001 <= re <= 100000000"},
        {ns_case("re = -100"), "fluid.re = -100", "0.001 <= re <= 100000000"},
        {ns_case("inflow_speed = 0.0"), "fluid.inflow_speed = 0.0", "1e-06 <= inflow_speed <= 1000000"},
        {ns_case("cfl = 0"), "fluid.cfl = 0", "0 < cfl <= 1"},
        {ns_case("cfl = 1.01"), "fluid.cfl = 1.01", "0 < cfl <= 1"},
        {ns_case("dt = -1e-3"), "fluid.dt = -0.001", "0 <= dt <= 1000000"},
        {ns_case("max_stretch = 1"), "fluid.max_stretch = 1", "1 < max_stretch <= 1.25"},
        {ns_case("max_stretch = 1.3"), "fluid.max_stretch = 1.3", "1 < max_stretch <= 1.25"},
        {ns_case("steady_tol = -1"), "fluid.steady_tol = -1", "steady_tol >= 0"},
        {ns_case("body_force = [inf, 0]"), "fluid.body_force = [inf, 0]", "2 numbers [x, y], each in [-1e6, 1e6]"},
        {ns_case("", "[fluid.x]\ncells = 7\n"), "fluid.x.cells = 7", "8 <= cells <= 20000"},
        {ns_case("", "[fluid.y]\ncells = 20001\n"), "fluid.y.cells = 20001", "8 <= cells <= 20000"},
        {ns_case("", "[fluid.x]\nspacing = -0.1\n"), "fluid.x.spacing = -0.1", "0 <= spacing <= 2000000"},
        {ns_case("", "[fluid.x]\nrange = [1, 1]\n"), "fluid.x.range = [1, 1]",
         "range[0] < range[1]"},
        {ns_case("", "[fluid.y]\nrange = [0, nan]\n"), "fluid.y.range = [0, nan]",
         "2 numbers [x, y], each in [-1e6, 1e6]"},
        {ns_case("", "[fluid.x]\nrange = [0, 1]\nspacing = 1\n"), "fluid.x.spacing = 1",
         "spacing < range[1] - range[0] = 1"},
        {ns_case("", "[fluid.boundary]\nleft_speed = inf\n"), "fluid.boundary.left_speed",
         "-1000000 <= left_speed <= 1000000"},
        {ns_case("", "[[fluid.lines]]\nname = \"a\"\nn = 1\n"), "fluid.lines[0].n = 1",
         "2 <= n <= 1000000"},
        {ns_case("", "[[fluid.lines]]\nname = \"\"\n"), "fluid.lines[0].name = \"\"", "non-empty"},
    };
    for (const Bad& bad : cases) {
      CAPTURE(bad.toml);
      check_contains(error_of(bad.toml), {bad.key, bad.allowed, "case.toml:"});
    }
    // The ends of closed ranges are accepted.
    const Params p =
        parse_case(ns_case("cfl = 1\nmax_stretch = 1.25\ndt = 0\nsteady_tol = 0",
                           "[fluid.x]\ncells = 8\nspacing = 0\n[fluid.y]\ncells = 20000\n"
                           "[[fluid.lines]]\nname = \"p\"\nn = 1000000\n"),
                   "case.toml");
    CHECK(p.fluid.ns.cfl == 1.0);
    CHECK(p.fluid.ns.x.cells == 8);
    CHECK(p.fluid.ns.y.cells == 20000);
    CHECK(p.fluid.ns.lines.at(0).n == 1000000);
  }

  TEST_CASE("navier_stokes: wrong types and unknown names") {
    check_contains(error_of(ns_case("re = \"high\"")),
                   {"fluid.re = \"high\"", "wrong type", "number"});
    check_contains(error_of(ns_case("body_force = [1, 2, 3]")),
                   {"fluid.body_force = [1, 2, 3]", "array of 2 numbers"});
    check_contains(error_of(ns_case("", "[fluid.x]\nrange = 5\n")),
                   {"fluid.x.range = 5", "array of 2 numbers"});
    check_contains(error_of(ns_case("", "[fluid.x]\ncells = 64.0\n")),
                   {"fluid.x.cells = 64.0", "an integer"});
    check_contains(error_of(ns_case("x = 3")), {"fluid.x = 3", "a table [fluid.x]"});
    check_contains(error_of(ns_case("lines = [1, 2]")),
                   {"fluid.lines = [1, 2]", "an array of tables [[fluid.lines]]"});
    check_contains(error_of(ns_case("lines = 1")), {"fluid.lines = 1", "an array of tables"});
    CHECK(parse_case(ns_case("lines = []"), "c").fluid.ns.lines.empty());
    check_contains(error_of(ns_case("", "[fluid.boundary]\ntop = \"wall\"\n")),
                   {"fluid.boundary.top = \"wall\"",
                    "\"inflow\", \"outflow\", \"no_slip\", \"free_slip\", \"periodic\"",
                    "case.toml:5:7"});
    check_contains(error_of(ns_case("initial = \"vortex\"")),
                   {"fluid.initial = \"vortex\"", "\"uniform\", \"rest\", \"taylor_green\""});
    check_contains(error_of(ns_case("linear_solver = \"cg\"")),
                   {"fluid.linear_solver = \"cg\"", "\"fdm\", \"cholmod\""});
  }

  TEST_CASE("navier_stokes: the grid's uniform box") {
    // Inside the range when spacing > 0.
    check_contains(error_of(ns_case("", "[fluid.x]\nrange = [0, 4]\nuniform = [-1, 1]\n"
                                        "spacing = 0.1\ncells = 64\n")),
                   {"fluid.x.uniform = [-1, 1]", "out of range",
                    "range[0] <= uniform[0] < uniform[1] <= range[1]", "fluid.x.range = [0, 4]",
                    "case.toml:6:"});
    check_contains(error_of(ns_case("", "[fluid.y]\nuniform = [1, 11]\n")),
                   {"fluid.y.uniform = [1, 11]", "fluid.y.range = [-10, 10]"});
    check_contains(error_of(ns_case("", "[fluid.x]\nuniform = [1, 1]\n")),
                   {"fluid.x.uniform = [1, 1]", "uniform[0] < uniform[1]"});
    // Ignored when the grid is uniform over the range (spacing = 0).
    CHECK(parse_case(ns_case("", "[fluid.x]\nrange = [0, 1]\nuniform = [5, 2]\nspacing = 0\n"), "c")
              .fluid.ns.x.uniform == std::array{5.0, 2.0});
    // The box must fit in the cells: ceil(3 / 0.011) = 273 for the default box.
    check_contains(error_of(ns_case("", "[fluid.x]\ncells = 272\n")),
                   {"fluid.x.cells = 272", "fluid.x.uniform = [-0.5, 2.5]",
                    "fluid.x.spacing = 0.011", "273 cells", "allowed cells >= 273",
                    "case.toml:5:"});
    CHECK(parse_case(ns_case("", "[fluid.x]\ncells = 273\n"), "c").fluid.ns.x.cells == 273);
    // A box that is a whole number of cells, to rounding, takes that number.
    CHECK(parse_case(ns_case("", "[fluid.x]\nrange = [-1, 3]\nuniform = [0, 1.1]\n"
                                 "spacing = 0.1\ncells = 11\n"),
                     "c")
              .fluid.ns.x.cells == 11);
    // The spacing must be below the range's length even when the grid is uniform.
    check_contains(error_of(ns_case("", "[fluid.y]\nrange = [0, 1]\nspacing = 1.5\n")),
                   {"fluid.y.spacing = 1.5", "spacing < range[1] - range[0] = 1"});
  }

  TEST_CASE("navier_stokes: boundary kinds and wall speeds") {
    check_contains(error_of(ns_case("", "[fluid.boundary]\nbottom = \"inflow\"\n")),
                   {"fluid.boundary.bottom = \"inflow\"", "x sides (left, right) only",
                    "allowed for bottom: \"no_slip\", \"free_slip\", \"periodic\"",
                    "case.toml:5:"});
    check_contains(error_of(ns_case("", "[fluid.boundary]\ntop = \"outflow\"\n")),
                   {"fluid.boundary.top = \"outflow\"", "x sides"});
    // Inflow and outflow may go on either x side.
    const Params swapped =
        parse_case(ns_case("", "[fluid.boundary]\nleft = \"outflow\"\nright = \"inflow\"\n"), "c");
    CHECK(swapped.fluid.ns.boundary.left == BoundaryKind::Outflow);
    // Periodic on both opposite sides or neither.
    check_contains(error_of(ns_case("", "[fluid.boundary]\nleft = \"periodic\"\n")),
                   {"fluid.boundary.left = \"periodic\" needs fluid.boundary.right = \"periodic\"",
                    "(here \"outflow\")", "both opposite sides or neither", "case.toml:5:"});
    check_contains(
        error_of(ns_case("", "[fluid.boundary]\ntop = \"periodic\"\n")),
        {"fluid.boundary.top = \"periodic\" needs fluid.boundary.bottom = \"periodic\""});
    // A periodic direction must be uniform: the default x grid is stretched.
    check_contains(error_of(ns_case("", "[fluid.boundary]\nleft = \"periodic\"\n"
                                        "right = \"periodic\"\n")),
                   {"fluid.x.spacing = 0.011", "periodic direction",
                    "fluid.boundary.left = fluid.boundary.right = \"periodic\"",
                    "allowed spacing = 0", "case.toml:5:"});
    check_contains(error_of(ns_case("", "[fluid.y]\nspacing = 0.02\ncells = 200\n"
                                        "[fluid.boundary]\nbottom = \"periodic\"\n"
                                        "top = \"periodic\"\n")),
                   {"fluid.y.spacing = 0.02", "must be uniform", "case.toml:5:"});
    const Params periodic =
        parse_case(ns_case("", "[fluid.x]\nspacing = 0\n[fluid.boundary]\nleft = \"periodic\"\n"
                               "right = \"periodic\"\n"),
                   "c");
    CHECK(periodic.fluid.ns.boundary.right == BoundaryKind::Periodic);
    // A wall speed only on a no_slip side.
    check_contains(error_of(ns_case("", "[fluid.boundary]\ntop_speed = 1\n")),
                   {"fluid.boundary.top_speed = 1", "needs fluid.boundary.top = \"no_slip\"",
                    "(here \"free_slip\")", "case.toml:5:"});
    check_contains(error_of(ns_case("", "[fluid.boundary]\nleft_speed = 0.5\n")),
                   {"fluid.boundary.left_speed = 0.5", "(here \"inflow\")"});
    const Params lid =
        parse_case(ns_case("", "[fluid.boundary]\ntop = \"no_slip\"\ntop_speed = -2\n"), "c");
    CHECK(lid.fluid.ns.boundary.top_speed == -2.0);
    CHECK(parse_case(ns_case("", "[fluid.boundary]\ntop_speed = 0\n"), "c")
              .fluid.ns.boundary.top_speed == 0.0);
  }

  TEST_CASE("navier_stokes: line probes") {
    const std::string domain = "[fluid.x]\nrange = [0, 1]\nspacing = 0\n"
                               "[fluid.y]\nrange = [-1, 1]\nspacing = 0\n";
    check_contains(
        error_of(ns_case("", domain + "[[fluid.lines]]\nname = \"a\"\nfrom = [1.5, 0]\n")),
        {"fluid.lines[0].from = [1.5, 0]", "outside the domain",
         "x in fluid.x.range = [0, 1] and y in fluid.y.range = [-1, 1]", "case.toml:12:"});
    check_contains(error_of(ns_case("", domain + "[[fluid.lines]]\nname = \"a\"\n"
                                                 "[[fluid.lines]]\nname = \"b\"\n"
                                                 "to = [0.5, -1.01]\n")),
                   {"fluid.lines[1].to = [0.5, -1.01]", "outside the domain"});
    check_contains(error_of(ns_case("", domain + "[[fluid.lines]]\nfrom = [0, 0]\n")),
                   {"fluid.lines[0].name is missing", "case.toml:10:"});
    check_contains(error_of(ns_case("", domain + "[[fluid.lines]]\nname = \"a/b\"\n")),
                   {"fluid.lines[0].name = \"a/b\"", "letters, digits, _ and -"});
    check_contains(error_of(ns_case("", domain + "[[fluid.lines]]\nname = \"u v\"\n")),
                   {"fluid.lines[0].name = \"u v\"", "not allowed"});
    check_contains(error_of(ns_case("", domain + "[[fluid.lines]]\nname = \"u\"\n"
                                                 "[[fluid.lines]]\nname = \"v\"\n"
                                                 "[[fluid.lines]]\nname = \"u\"\n")),
                   {"fluid.lines[2].name = \"u\"", "fluid.lines[0] has the same name", "unique",
                    "case.toml:15:"});
    // The domain's boundary is inside; the defaults of from/to are the flag's chord.
    const Params p = parse_case(
        ns_case("", domain + "[[fluid.lines]]\nname = \"edge\"\nfrom = [0, -1]\nto = [1, 1]\n"
                             "[[fluid.lines]]\nname = \"chord\"\n"),
        "c");
    REQUIRE(p.fluid.ns.lines.size() == 2);
    CHECK(p.fluid.ns.lines[1].from == std::array{0.0, 0.0});
    CHECK(p.fluid.ns.lines[1].to == std::array{1.0, 0.0});
    CHECK(p.fluid.ns.lines[1].n == 101);
  }

  TEST_CASE("has_flag: a case without [flag] is a pure fluid scene, given a fluid") {
    CHECK(parse_case("", "c").has_flag); // model = "none": a structure case with defaults
    CHECK(parse_case("[fluid]\nmodel = \"none\"\n", "c").has_flag);
    CHECK(parse_case("[run]\nt_end = 1\n", "c").has_flag);
    CHECK_FALSE(parse_case(ns_case(""), "c").has_flag);
    CHECK(parse_case(ns_case("", "[flag]\n"), "c").has_flag); // an empty [flag] is a flag
    CHECK(parse_case(kNavierStokesCase, "c").has_flag);
    // --set can add the flag, or the model.
    CHECK(parse_case(ns_case(""), "c", {"flag.stiffness=0.5"}).has_flag);
    CHECK_FALSE(parse_case("", "c", {"fluid.model=navier_stokes"}).has_flag);
    // Without a flag, a circuit has nothing to sit on.
    check_contains(error_of(ns_case("", "[circuit]\nalpha = 0.5\n")),
                   {"[circuit] needs a [flag]", "fluid.model = \"navier_stokes\"", "case.toml:4:"});
    check_contains(error_of(ns_case(""), {"circuit.alpha=0.5"}),
                   {"[circuit] needs a [flag]", "--set circuit.alpha=0.5"});
    CHECK(parse_case(ns_case("", "[flag]\n[circuit]\nalpha = 0.5\n"), "c").circuit.alpha == 0.5);
    // The resolved case of a scene has no [flag] and reads back as a scene.
    const Params scene = parse_case(ns_case("re = 50"), "c");
    CHECK_FALSE(parse_case(resolved_toml(scene), "config.toml").has_flag);
  }

  TEST_CASE("navier_stokes: the examples parse and say what they are named for") {
    const std::string dir = PIEZOFLAG_EXAMPLES_DIR;
    {
      const Params p = load_case(dir + "/cavity_re100.toml");
      const NavierStokesParams& ns = p.fluid.ns;
      CHECK_FALSE(p.has_flag);
      CHECK(ns.re == 100.0);
      CHECK(ns.x.cells == 128);
      CHECK(ns.y.cells == 128);
      CHECK(ns.x.spacing == 0.0);
      CHECK(ns.boundary.top == BoundaryKind::NoSlip);
      CHECK(ns.boundary.left == BoundaryKind::NoSlip);
      CHECK(ns.boundary.top_speed == 1.0);
      CHECK(ns.initial == FluidInit::Rest);
      CHECK(ns.steady_tol == 1e-5);
      CHECK(p.run.t_end == 30.0);
      REQUIRE(ns.lines.size() == 2);
      CHECK(ns.lines[0].name == "u_vertical");
      CHECK(ns.lines[1].name == "v_horizontal");
      CHECK(ns.lines[1].n == 129);
    }
    {
      const Params p = load_case(dir + "/cavity_re1000.toml");
      CHECK(p.fluid.ns.re == 1000.0);
      CHECK(p.fluid.ns.x.cells == 160);
      CHECK(p.run.t_end == 120.0);
    }
    {
      const Params p = load_case(dir + "/taylor_green.toml");
      CHECK(p.fluid.ns.x.range[1] == kTwoPi);
      CHECK(p.fluid.ns.y.range[1] == kTwoPi);
      CHECK(p.fluid.ns.boundary.bottom == BoundaryKind::Periodic);
      CHECK(p.fluid.ns.initial == FluidInit::TaylorGreen);
      CHECK(p.fluid.ns.x.cells == 64);
    }
    {
      const Params p = load_case(dir + "/freestream_empty.toml");
      CHECK_FALSE(p.has_flag);
      NavierStokesParams expected;
      expected.lines = p.fluid.ns.lines;
      check_same_ns(p.fluid.ns, expected); // the defaults, written out
      REQUIRE(p.fluid.ns.lines.size() == 1);
      CHECK(p.fluid.ns.lines[0].n == 201);
    }
    {
      const Params p = load_case(dir + "/channel_flow.toml");
      const NavierStokesParams& ns = p.fluid.ns;
      CHECK(ns.boundary.left == BoundaryKind::Periodic);
      CHECK(ns.boundary.bottom == BoundaryKind::NoSlip);
      CHECK(ns.body_force[0] * ns.re / 8 == 1.0); // steady centre speed G Re / 8
      CHECK(ns.steady_tol == 1e-7);
    }
    // Every example, old and new, round-trips.
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
      if (entry.path().extension() != ".toml") continue;
      // Sweep files (examples/sweep_*.toml) are not case files; tests `sweep_unit` load them.
      if (entry.path().filename().string().rfind("sweep_", 0) == 0) continue;
      // Nor are optimization files (examples/optimize_*.toml; tests `examples` check them).
      if (entry.path().filename().string().rfind("optimize_", 0) == 0) continue;
      CAPTURE(entry.path().string());
      const Params p = load_case(entry.path().string());
      check_same(parse_case(resolved_toml(p), "config.toml"), p);
    }
  }

  TEST_CASE("[[flag]]: the first flag is Params::flag, the others more_flags, each once") {
    const std::string three = ns_case("", "[[flag]]\nstiffness = 0.1\n[[flag]]\nstiffness = 0.2\n"
                                          "position = [0, 1]\n[[flag]]\nstiffness = 0.3\n"
                                          "position = [0, -1]\n");
    const Params p = parse_case(three, "case.toml");
    CHECK(p.flag.stiffness == 0.1);
    REQUIRE(p.more_flags.size() == 2);
    CHECK(p.more_flags[0].stiffness == 0.2);
    CHECK(p.more_flags[1].position == std::array{0.0, -1.0});
    REQUIRE(all_flags(p).size() == 3);
    CHECK(all_flags(p)[2].stiffness == 0.3);
    // An edit of the first flag is seen by everything that walks the flags.
    Params q = p;
    q.flag.stiffness = 0.7;
    CHECK(all_flags(q)[0].stiffness == 0.7);
    // The resolved case keeps every flag, in order.
    const Params back = parse_case(resolved_toml(p), "config.toml");
    REQUIRE(back.more_flags.size() == 2);
    CHECK(back.more_flags[1].stiffness == 0.3);
    CHECK(resolved_toml(back) == resolved_toml(p));
    // One [[flag]] is the flag alone, and is written as [flag].
    const Params one = parse_case(ns_case("", "[[flag]]\nstiffness = 0.4\n"), "c");
    CHECK(one.flag.stiffness == 0.4);
    CHECK(one.more_flags.empty());
    CHECK(resolved_toml(one).find("\n[flag]\n") != std::string::npos);
    // A single [flag] has no more flags either.
    CHECK(parse_case("[flag]\nstiffness = 0.5\n", "c").more_flags.empty());
    check_contains(error_of("flag = []\n"), {"[[flag]] is empty"});
    check_contains(error_of("[[flag]]\n[[flag]]\n"),
                   {"2 flags in [[flag]] need fluid.model = \"navier_stokes\""});
    check_contains(error_of(ns_case("", "[[flag]]\n[[flag]]\nstifness = 1\n")),
                   {"unknown key 'flag[1].stifness'"});
  }

  TEST_CASE("enum names: every value of every enum has a name that reads back") {
    const auto check_table = [](auto tag) {
      using E = decltype(tag);
      for (const EnumName<E>& entry : enum_names<E>()) {
        CAPTURE(entry.name);
        CHECK(std::string(to_string(entry.value)) == entry.name);
        CHECK(enum_from_name<E>(entry.name) == entry.value);
      }
      CHECK_FALSE(enum_from_name<E>("no such name").has_value());
    };
    check_table(Ends{});
    check_table(HeaveStart{});
    check_table(Orientation{});
    check_table(ShapeKind{});
    check_table(Method{});
    check_table(BodyKind{});
    check_table(BoundaryKind{});
    check_table(FluidInit{});
    check_table(FluidSolverKind{});
    check_table(FluidModelKind{});
    CHECK(std::string(to_string(FluidModelKind::None)) == "none");
    CHECK(std::string(to_string(FluidModelKind::NavierStokes)) == "navier_stokes");
    CHECK(enum_names<FluidModelKind>().size() == 2);
  }

  TEST_CASE("docs/case-keys.md is the key reference of the schema the parser reads") {
    // Regenerate: ./build/piezoflag keys > docs/case-keys.md
    const std::filesystem::path path =
        std::filesystem::path(PIEZOFLAG_EXAMPLES_DIR).parent_path() / "docs" / "case-keys.md";
    const std::string generated = case_key_reference_markdown();
    std::ifstream in(path, std::ios::binary);
    std::ostringstream committed;
    committed << in.rdbuf();
    // The first line that differs, to say where the two part.
    std::istringstream a(committed.str()), b(generated);
    std::string line_a, line_b;
    int line = 0;
    while (true) {
      ++line;
      const bool more_a = static_cast<bool>(std::getline(a, line_a));
      const bool more_b = static_cast<bool>(std::getline(b, line_b));
      if (!more_a && !more_b) break;
      if (more_a != more_b || line_a != line_b) break;
    }
    const bool same = committed.str() == generated; // (doctest would print both files)
    CHECK_MESSAGE(same,
                  path.string() << " is not the key reference of the case schema "
                                   "(src/config/case_schema.cpp); regenerate it with\n"
                                   "  ./build/piezoflag keys > docs/case-keys.md\n"
                                << "first difference at line " << line << ":\n  file:   "
                                << line_a << "\n  schema: " << line_b);
  }

  TEST_CASE("every key of the reference is read by the parser, with the default it lists") {
    const std::vector<config::TableDoc> tables = config::case_key_tables();
    REQUIRE(tables.size() > 10);
    std::size_t keys = 0;
    for (const config::TableDoc& t : tables) {
      CAPTURE(t.title);
      CHECK_FALSE(t.doc.empty());
      // The model's keys are read only with it; a base case that names it.
      const std::string base =
          t.model ? "[fluid]\nmodel = \"" + std::string(to_string(*t.model)) + "\"\n" : "";
      const std::string expected = resolved_toml(parse_case(base, "c"));
      for (const config::KeyDoc& k : t.keys) {
        CAPTURE(k.name);
        ++keys;
        CHECK_FALSE(k.doc.empty());
        CHECK_FALSE(k.allowed.empty());
        if (t.array) continue; // --set cannot reach the entries of an array of tables
        // Setting the key to its listed default changes nothing. flag.position places a
        // flag in a flow and is refused without one.
        const bool in_flow = t.path == "flag" && k.name == "position";
        const std::string key_base = in_flow ? "[fluid]\nmodel = \"navier_stokes\"\n[flag]\n" : base;
        const std::string set = t.path + "." + k.name + "=" + k.default_value;
        CAPTURE(set);
        CHECK(resolved_toml(parse_case(key_base, "c", {set})) ==
              (in_flow ? resolved_toml(parse_case(key_base, "c")) : expected));
        // And the parser lists the key among the allowed ones of its table.
        const std::string message = error_of(base, {t.path + ".no_such_key=1"});
        CHECK(message.find(k.name) != std::string::npos);
      }
    }
    CHECK(keys > 70);
    // The arrays' keys: an entry written with every listed default is a default entry.
    const std::string body = "[fluid]\nmodel = \"navier_stokes\"\n[[body]]\n";
    const Params with_body = parse_case(body, "c");
    REQUIRE(with_body.bodies.size() == 1);
    CHECK(with_body.bodies[0].diameter == BodyParams{}.diameter);
  }

  TEST_CASE("the resolved case lists the keys of the reference, in its order") {
    // Every section of the reference that the defaults of navier_stokes write, in order.
    const Params p = parse_case(kNavierStokesCase, "c");
    const std::string text = resolved_toml(p);
    std::size_t at = 0;
    for (const config::TableDoc& t : config::case_key_tables()) {
      if (t.path == "body" || t.path == "electrode") continue; // none in this case
      for (const config::KeyDoc& k : t.keys) {
        CAPTURE(t.title);
        CAPTURE(k.name);
        const std::size_t found = text.find("\n" + k.name + " = ", at);
        REQUIRE(found != std::string::npos);
        at = found;
      }
    }
  }

} // TEST_SUITE("config")

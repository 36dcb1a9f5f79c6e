// Case files: defaults, every key, every kind of bad input, --set overrides, round trips.

#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <string>
#include <vector>

#include <unistd.h>

#include "config.hpp"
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

/// Field-by-field equality, exact: the round trip must give the same bits.
void check_same(const Params& a, const Params& b) {
  CHECK(a.run.t_end == b.run.t_end);
  CHECK(a.run.sample_dt == b.run.sample_dt);
  CHECK(a.run.field_dt == b.run.field_dt);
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
  CHECK(a.fluid.model == b.fluid.model);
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

} // namespace

TEST_SUITE("config") {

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
    CHECK(p.fluid.model == "none");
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
        {"[run]\nt_end = 0\n", "run.t_end = 0", "t_end > 0"},
        {"[run]\nsample_dt = -0.1\n", "run.sample_dt = -0.1", "sample_dt > 0"},
        {"[run]\nfield_dt = -1\n", "run.field_dt = -1", "field_dt >= 0"},
        {"[run]\nout = \"\"\n", "run.out = \"\"", "non-empty"},
        {"[flag]\nn_segments = 100001\n", "flag.n_segments = 100001", "4 <= n_segments <= 100000"},
        {"[flag]\nmass_ratio = 0\n", "flag.mass_ratio = 0", "mass_ratio > 0"},
        {"[flag]\nstiffness = -1\n", "flag.stiffness = -1", "stiffness > 0"},
        {"[flag]\nfroude = -0.5\n", "flag.froude = -0.5", "froude >= 0"},
        {"[flag.initial]\namplitude = 0.6\n", "flag.initial.amplitude = 0.6",
         "-0.5 <= amplitude <= 0.5"},
        {"[flag.initial]\ncurvature = -6.3\n", "flag.initial.curvature = -6.3",
         "-6.283185307179586 <= curvature <= 6.283185307179586"},
        {"[flag.heave]\namplitude = -0.51\nomega = 1\n", "flag.heave.amplitude = -0.51",
         "-0.5 <= amplitude <= 0.5"},
        {"[flag.heave]\nomega = -1\n", "flag.heave.omega = -1", "omega >= 0"},
        {"[flag.heave]\namplitude = 0.1\n", "flag.heave.omega = 0",
         "omega > 0 when flag.heave.amplitude != 0"},
        {"[circuit]\nalpha = 10.5\n", "circuit.alpha = 10.5", "0 <= alpha <= 10"},
        {"[circuit]\nalpha = -0.1\n", "circuit.alpha = -0.1", "0 <= alpha <= 10"},
        {"[circuit]\nbeta = 0\n", "circuit.beta = 0", "beta > 0"},
        {"[circuit]\nomega0 = -2\n", "circuit.omega0 = -2", "omega0 >= 0"},
        {"[solver]\nrtol = 1\n", "solver.rtol = 1", "0 < rtol < 1"},
        {"[solver]\nrtol = 0\n", "solver.rtol = 0", "0 < rtol < 1"},
        {"[solver]\natol = 0\n", "solver.atol = 0", "atol > 0"},
        {"[solver]\ndt = -1e-3\n", "solver.dt = -0.001", "dt > 0"},
        {"[flag]\nmass_ratio = 0.0\n", "flag.mass_ratio = 0.0", "mass_ratio > 0"},
        {"[solver]\nmax_order = 6\n", "solver.max_order = 6", "1 <= max_order <= 5"},
        {"[solver]\nmax_order = 0\n", "solver.max_order = 0", "1 <= max_order <= 5"},
        {"[solver]\nmax_step = -1\n", "solver.max_step = -1", "max_step >= 0"},
        {"[solver]\nmax_steps = 0\n", "solver.max_steps = 0", "max_steps >= 1"},
        {"[solver]\nnewton_tol = 0\n", "solver.newton_tol = 0", "newton_tol > 0"},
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
                     {"flag.stiffness", "not a finite number", "stiffness > 0", "case.toml:2:13"});
      check_contains(error_of("", {std::string("run.t_end=") + value}),
                     {"run.t_end", "not a finite number", "--set"});
    }
    check_contains(error_of("[flag]\ngravity_direction = [inf, 0]\n"),
                   {"flag.gravity_direction", "nonzero"});
  }

} // TEST_SUITE("config")

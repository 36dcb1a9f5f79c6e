// The optimizer's parts (src/optimize/) on problems whose answer is known: the Gaussian
// process interpolates and knows where it does not know, expected improvement has its
// closed form, the Latin hypercube fills its bins, and Bayesian optimization finds the
// forced-heave optimum of the linear beam theory (src/model/analytic.hpp) within 1%,
// reproducibly, in a stated number of evaluations.
#include <doctest/doctest.h>

#include "test_helpers.hpp"

#include <algorithm>
#include <fstream>
#include <cmath>
#include <numbers>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "model/analytic.hpp"
#include "optimize/bayes_opt.hpp"
#include "optimize/gaussian_process.hpp"
#include "optimize/optimize_file.hpp"
#include "piezoflag/errors.hpp"

using namespace piezoflag::optimize;
namespace analytic = piezoflag::analytic;

namespace {

/// The clamp's heave frequency of the checks: below the first bending mode (3.52 for
/// K* = m* = 1), where the power has one smooth peak in each key.
constexpr double kHeaveOmega = 2.0;

double heave_power(double beta, double omega0) {
  analytic::LinearBeam p;
  p.alpha = 0.3;
  p.beta = beta;
  p.omega0 = omega0;
  return analytic::heave_mean_resistor_power(p, kHeaveOmega);
}

/// The exact optimum of f over the box by a dense grid refined three times about its best
/// cell (f is smooth on the scale of a cell).
template <class F>
double dense_maximum(F f, const std::vector<Dimension>& dims) {
  std::vector<double> lo(dims.size(), 0.0), hi(dims.size(), 1.0), best_u(dims.size(), 0.0);
  double best = -1e300;
  const int n = 200;
  for (int level = 0; level < 4; ++level) {
    for (int i = 0; i <= n; ++i)
      for (int j = 0; j <= (dims.size() > 1 ? n : 0); ++j) {
        std::vector<double> u{lo[0] + (hi[0] - lo[0]) * i / n};
        if (dims.size() > 1) u.push_back(lo[1] + (hi[1] - lo[1]) * j / n);
        std::vector<double> x;
        for (std::size_t k = 0; k < dims.size(); ++k)
          x.push_back(dims[k].value(u[k]));
        const double v = f(x);
        if (v > best) {
          best = v;
          best_u = u;
        }
      }
    for (std::size_t k = 0; k < dims.size(); ++k) {
      const double w = 4.0 * (hi[k] - lo[k]) / n;
      lo[k] = std::max(0.0, best_u[k] - w);
      hi[k] = std::min(1.0, best_u[k] + w);
    }
  }
  return best;
}

/// Bayesian optimization as `piezoflag optimize` runs it (a Latin-hypercube start, then
/// batches by expected improvement): the values in evaluation order.
template <class F>
std::vector<double> run_bo(F f, const std::vector<Dimension>& dims, std::size_t initial,
                           std::size_t batch, std::size_t budget, std::uint64_t seed,
                           double noise_sd = 0.0) {
  std::vector<Observation> obs;
  std::vector<double> values;
  auto evaluate = [&](const std::vector<double>& u) {
    std::vector<double> x;
    for (std::size_t k = 0; k < dims.size(); ++k)
      x.push_back(dims[k].value(u[k]));
    const double v = f(x);
    obs.push_back({u, v, noise_sd});
    values.push_back(v);
  };
  for (const auto& u : latin_hypercube(initial, dims.size(), seed))
    evaluate(u);
  for (int round = 1; obs.size() < budget; ++round)
    for (const auto& u :
         propose_batch(obs, std::min(batch, budget - obs.size()), seed * 1000003 + round))
      evaluate(u);
  return values;
}

/// How many evaluations the running best took to come within `tol` of `exact`.
std::size_t evaluations_to(const std::vector<double>& values, double exact, double tol) {
  double best = -1e300;
  for (std::size_t i = 0; i < values.size(); ++i) {
    best = std::max(best, values[i]);
    if (best >= (1 - tol) * exact) return i + 1;
  }
  return values.size() + 1;
}

} // namespace

TEST_SUITE("optimize" * piezoflag::testing::unit) {

TEST_CASE("the Gaussian process interpolates noise-free data and is unsure away from it") {
  std::vector<std::vector<double>> x;
  std::vector<double> y, s;
  for (int i = 0; i < 9; ++i) {
    x.push_back({i / 8.0});
    y.push_back(std::sin(6.0 * i / 8.0));
    s.push_back(0.0);
  }
  const GaussianProcess gp(x, y, s);
  for (int i = 0; i < 9; ++i) {
    const GpPrediction p = gp.predict(x[i]);
    CHECK(p.mean == doctest::Approx(y[i]).epsilon(1e-3).scale(1.0));
    CHECK(p.sd < 0.02);
  }
  // Between the points of a smooth function the mean is close (spacing 1/8, sin(6x)).
  for (int i = 0; i < 8; ++i) {
    const double u = (i + 0.5) / 8.0;
    CHECK(std::abs(gp.predict({u}).mean - std::sin(6.0 * u)) < 0.02);
  }
  // Far from every point (a second dimension it has not seen vary) it is less sure.
  std::vector<std::vector<double>> x2;
  for (const auto& p : x)
    x2.push_back({p[0], 0.0});
  const GaussianProcess gp2(x2, y, s);
  CHECK(gp2.predict({0.5, 1.0}).sd > 5 * gp2.predict({0.5, 0.0}).sd);
}

TEST_CASE("with noise the Gaussian process smooths: the mean is not forced through the data") {
  std::vector<std::vector<double>> x;
  std::vector<double> y, s;
  for (int i = 0; i < 21; ++i) {
    x.push_back({i / 20.0});
    y.push_back(1.0 + (i % 2 ? 0.1 : -0.1)); // a constant with +-0.1 alternating noise
    s.push_back(0.1);
  }
  const GaussianProcess gp(x, y, s);
  for (double u : {0.1, 0.5, 0.9})
    CHECK(std::abs(gp.predict({u}).mean - 1.0) < 0.05);
}

TEST_CASE("expected improvement has its closed form") {
  // At mean = best it is sd phi(0) = sd / sqrt(2 pi).
  CHECK(expected_improvement(1.0, 0.5, 1.0) ==
        doctest::Approx(0.5 / std::sqrt(2 * std::numbers::pi)).epsilon(1e-12));
  CHECK(expected_improvement(2.0, 0.0, 1.0) == doctest::Approx(1.0));
  CHECK(expected_improvement(0.0, 0.0, 1.0) == 0.0);
  // Far above the bar it tends to the gain; far below, to zero.
  CHECK(expected_improvement(11.0, 1.0, 1.0) == doctest::Approx(10.0).epsilon(1e-9));
  CHECK(expected_improvement(-9.0, 1.0, 1.0) < 1e-20);
  // It grows with the sd at a fixed mean.
  CHECK(expected_improvement(0.0, 2.0, 1.0) > expected_improvement(0.0, 1.0, 1.0));
}

TEST_CASE("the Latin hypercube puts one point in each bin of each coordinate") {
  const auto pts = latin_hypercube(7, 3, 42);
  REQUIRE(pts.size() == 7);
  for (std::size_t k = 0; k < 3; ++k) {
    std::set<int> bins;
    for (const auto& p : pts)
      bins.insert(static_cast<int>(p[k] * 7));
    CHECK(bins.size() == 7);
  }
  CHECK(latin_hypercube(7, 3, 42) == pts);
  CHECK(latin_hypercube(7, 3, 43) != pts);
}

TEST_CASE("a searched key maps the unit interval onto its range, log or linear") {
  Dimension lin{"circuit.omega0", 0.5, 3.0, Scale::Linear};
  Dimension log{"circuit.beta", 0.1, 30.0, Scale::Log};
  CHECK(lin.value(0.0) == 0.5);
  CHECK(lin.value(1.0) == 3.0);
  CHECK(log.value(0.5) == doctest::Approx(std::sqrt(3.0)));
  for (double u : {0.0, 0.3, 1.0}) {
    CHECK(lin.unit(lin.value(u)) == doctest::Approx(u));
    CHECK(log.unit(log.value(u)) == doctest::Approx(u));
  }
}

TEST_CASE("Bayesian optimization finds the forced-heave RC optimum within 1%") {
  // The resistor alone: one smooth peak in beta (near beta omega = 1).
  const std::vector<Dimension> dims{{"circuit.beta", 0.01, 10.0, Scale::Log}};
  auto f = [](const std::vector<double>& x) { return heave_power(x[0], 0.0); };
  const double exact = dense_maximum(f, dims);
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    const std::size_t n = evaluations_to(run_bo(f, dims, 4, 2, 12, seed), exact, 0.01);
    INFO("seed " << seed << ": within 1% after " << n << " evaluations");
    CHECK(n <= 8); // measured: 7 for each of the seeds 1 to 12
  }
  const auto values = run_bo(f, dims, 4, 2, 12, 1);
  CHECK(run_bo(f, dims, 4, 2, 12, 1) == values); // reproducible for a seed
}

TEST_CASE("Bayesian optimization finds the forced-heave RLC optimum within 1%") {
  // The circuit's resonance near the heave frequency, and the load at its upper bound:
  // a ridge 0.2 wide in omega0 (4% of its range), the kind of peak a map's grid misses.
  const std::vector<Dimension> dims{{"circuit.beta", 0.1, 3.0, Scale::Log},
                                    {"circuit.omega0", 0.5, 6.0, Scale::Linear}};
  auto f = [](const std::vector<double>& x) { return heave_power(x[0], x[1]); };
  const double exact = dense_maximum(f, dims);
  // Measured over the seeds 1 to 12: 12 to 21 evaluations, median 17 (a 6-point start,
  // batches of 2). Every seed within 24; the median of the first 8 within 18.
  std::vector<std::size_t> counts;
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    counts.push_back(evaluations_to(run_bo(f, dims, 6, 2, 24, seed), exact, 0.01));
    INFO("seed " << seed << ": within 1% after " << counts.back() << " evaluations");
    CHECK(counts.back() <= 24);
  }
  std::sort(counts.begin(), counts.end());
  MESSAGE("RLC: exact max " << exact << "; evaluations to 1%, seeds 1-8: " << counts.front()
                            << " to " << counts.back() << ", median " << counts[4]);
  CHECK(counts[4] <= 18);
  const auto values = run_bo(f, dims, 6, 2, 16, 1);
  CHECK(run_bo(f, dims, 6, 2, 16, 1) == values);
  // With each value known only to 1% (as a run's sampling error states it), within 2%.
  auto noisy = [&, k = 0](const std::vector<double>& x) mutable {
    return f(x) * (1.0 + 0.01 * std::sin(12.9898 * ++k));
  };
  const auto nv = run_bo(noisy, dims, 6, 2, 30, 1, 0.01 * exact);
  CHECK(evaluations_to(nv, exact, 0.02) <= 30);
}

TEST_CASE("optimization files: keys, bounds and scales are checked and named") {
  const std::string ok = R"(
[optimize]
base = "case.toml"
evaluations = 10
[optimize.vary]
"circuit.beta" = { min = 0.1, max = 30.0, scale = "log" }
"circuit.omega0" = { min = 0.25, max = 3.0 }
)";
  const OptimizeSpec spec = parse_optimize(ok, "opt.toml");
  CHECK(spec.dims.size() == 2);
  CHECK(spec.initial_count() == 6);
  CHECK(spec.batch_size() == 2);
  CHECK(spec.objective == "cp");
  auto message = [](const std::string& text) {
    try {
      parse_optimize(text, "opt.toml");
    } catch (const piezoflag::InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  auto with = [&](const std::string& extra, const std::string& vary) {
    return "[optimize]\nbase = \"case.toml\"\n" + extra + "\n[optimize.vary]\n" + vary + "\n";
  };
  const std::string beta = R"("circuit.beta" = { min = 0.1, max = 30.0, scale = "log" })";
  CHECK(message(with("colour = 1", beta)).find("unknown key optimize.colour") != std::string::npos);
  CHECK(message(with("evaluations = 0", beta)).find("optimize.evaluations = 0: allowed an integer from 1 to 500") != std::string::npos);
  CHECK(message(with("goal = \"up\"", beta)).find("allowed \"max\", \"min\"") != std::string::npos);
  CHECK(message(with("", R"("circuit.beta" = { min = 3.0, max = 1.0 })")).find("allowed min < max") != std::string::npos);
  CHECK(message(with("", R"("circuit.beta" = { min = 0.0, max = 1.0, scale = "log" })")).find("allowed min > 0") != std::string::npos);
  CHECK(message(with("", R"("circuit.omega0" = { min = 0.0, max = 3.0 })")).find("RC circuit") != std::string::npos);
  CHECK(message(with("", R"("circuit.beta" = { min = 0.1, max = 3.0, step = 1 })")).find("unknown key optimize.vary.circuit.beta.step") != std::string::npos);
  CHECK(message(with("[optimize.set]\n\"circuit.beta\" = 1.0", beta)).find("both set") != std::string::npos);
  CHECK(message("[optimize]\nbase = \"c.toml\"\n").find("[optimize.vary] is missing") != std::string::npos);
  CHECK(message(with("[optimize.si]\ncapacitance = 1e-8", beta)).find("needs all of") != std::string::npos);
}

} // TEST_SUITE

namespace {

const std::string kExe = PIEZOFLAG_EXECUTABLE;

/// The forced-heave case of the end-to-end checks: the N = 40 beam heaved at omega = 2
/// from the linear theory's harmonic state (steady from the start: 3 periods suffice; its
/// Cp is 0.22% above the continuous theory's at beta = 0.45).
constexpr const char* kHeaveCase = R"([run]
t_end = 19.0
sample_dt = 0.02
field_dt = 0.0
[flag]
n_segments = 40
orientation = "regular"
[flag.heave]
amplitude = 0.002
omega = 2.0
start = "harmonic"
[circuit]
alpha = 0.3
beta = 1.0
omega0 = 0.0
)";

std::string heave_study(const std::string& out, int evaluations) {
  return "[optimize]\nbase = \"heave.toml\"\nout = \"" + out + "\"\nevaluations = " +
         std::to_string(evaluations) +
         "\ninitial = 4\nbatch = 2\njobs = 2\nseed = 3\n[optimize.vary]\n"
         "\"circuit.beta\" = { min = 0.01, max = 10.0, scale = \"log\" }\n";
}

std::size_t case_dirs(const std::filesystem::path& dir) {
  std::size_t n = 0;
  if (!std::filesystem::exists(dir)) return 0;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    n += e.path().filename().string().rfind("case_", 0) == 0;
  return n;
}

} // namespace

TEST_SUITE("optimize_cli" * piezoflag::testing::unit) {

TEST_CASE("piezoflag optimize finds the forced-heave RC load from runs, resumes, and runs rounds elsewhere") {
  piezoflag::testing::TempDir tmp("optimize");
  const auto& dir = tmp.path;
  {
    std::ofstream(dir / "heave.toml") << kHeaveCase;
    std::ofstream(dir / "opt.toml") << heave_study((dir / "study").string(), 8);
  }
  REQUIRE(piezoflag::testing::run_command({kExe, "optimize", (dir / "opt.toml").string()},
                                          dir / "log1") == 0);
  const auto j = piezoflag::testing::read_json(dir / "study" / "optimize.json");
  INFO(piezoflag::testing::read_text(dir / "log1"));
  CHECK(j["status"] == "complete");
  CHECK(j["evaluations"].size() == 8);
  CHECK(case_dirs(dir / "study" / "evaluations") == 8);
  // The closed form's optimum of the continuous beam.
  const std::vector<Dimension> dims{{"circuit.beta", 0.01, 10.0, Scale::Log}};
  double beta_star = 0;
  const double exact = 0.002 * 0.002 * dense_maximum([&](const std::vector<double>& x) {
    const double v = heave_power(x[0], 0.0);
    static double best = 0;
    if (v > best) { best = v; beta_star = x[0]; }
    return v;
  }, dims);
  const auto& best = j["report"]["best_evaluation"];
  MESSAGE("best run Cp " << best["objective"] << " at beta " << best["values"]["circuit.beta"]
                         << "; closed form " << exact << " at beta " << beta_star);
  // Within 1% of the optimum (the N = 40 beam adds +0.2%).
  CHECK(std::abs(best["objective"].get<double>() / exact - 1) < 0.01);
  const double beta_model = j["report"]["model_optimum"]["values"]["circuit.beta"].get<double>();
  CHECK(std::abs(std::log(beta_model / beta_star)) < std::log(1.05));
  const auto range = j["report"]["model_optimum"]["near_optimal_range"]["circuit.beta"];
  CHECK(range[0].get<double>() <= beta_model);
  CHECK(range[1].get<double>() >= beta_model);
  CHECK(std::filesystem::exists(dir / "study" / "optimize.csv"));
  CHECK(piezoflag::testing::read_lines(dir / "study" / "surrogate.csv").size() == 42);

  // Resumed with a larger budget: the 8 runs stand, 2 more are proposed and run.
  const std::string before = piezoflag::testing::read_text(dir / "study" / "evaluations" / "case_0000" / "summary.json");
  std::ofstream(dir / "opt.toml") << heave_study((dir / "study").string(), 10);
  REQUIRE(piezoflag::testing::run_command({kExe, "optimize", (dir / "opt.toml").string()},
                                          dir / "log2") == 0);
  CHECK(case_dirs(dir / "study" / "evaluations") == 10);
  CHECK(piezoflag::testing::read_text(dir / "study" / "evaluations" / "case_0000" / "summary.json") == before);
  CHECK(piezoflag::testing::read_json(dir / "study" / "optimize.json")["evaluations"].size() == 10);

  // --no-run: each call writes a round and stops; the rounds run as sweeps (as under
  // mpirun or as array tasks); the same evaluations as the local study.
  std::ofstream(dir / "opt2.toml") << heave_study((dir / "split").string(), 8);
  int calls = 0;
  for (; calls < 10; ++calls) {
    REQUIRE(piezoflag::testing::run_command({kExe, "optimize", (dir / "opt2.toml").string(), "--no-run"},
                                            dir / "log3") == 0);
    if (piezoflag::testing::read_json(dir / "split" / "optimize.json")["status"] == "complete") break;
    REQUIRE(piezoflag::testing::run_command({kExe, "sweep", (dir / "split" / "evaluations.toml").string()},
                                            dir / "log4") == 0);
  }
  CHECK(calls == 3); // the start and two rounds of 2
  const auto split = piezoflag::testing::read_json(dir / "split" / "optimize.json");
  const auto local = j;
  REQUIRE(split["evaluations"].size() == 8);
  for (std::size_t i = 0; i < 8; ++i)
    CHECK(split["evaluations"][i]["values"] == local["evaluations"][i]["values"]);

  // Another study's file on the same out is refused, and nothing of it is touched.
  std::ofstream(dir / "opt3.toml") << "[optimize]\nbase = \"heave.toml\"\nout = \"" +
                                          (dir / "study").string() +
                                          "\"\nseed = 9\n[optimize.vary]\n\"circuit.beta\" = { min = 0.01, max = 10.0, scale = \"log\" }\n";
  CHECK(piezoflag::testing::run_command({kExe, "optimize", (dir / "opt3.toml").string()}, dir / "log5") == 2);
  CHECK(piezoflag::testing::read_text(dir / "log5").find("holds the evaluations of another study") != std::string::npos);
  CHECK(case_dirs(dir / "study" / "evaluations") == 10);
  // A key the case does not have, at the box's corners: exit 2 before any run.
  std::ofstream(dir / "opt4.toml") << "[optimize]\nbase = \"heave.toml\"\nout = \"" +
                                          (dir / "bad").string() +
                                          "\"\n[optimize.vary]\n\"circuit.beta\" = { min = 0.01, max = 1e9, scale = \"log\" }\n\"flag.colour\" = { min = 0, max = 1 }\n";
  CHECK(piezoflag::testing::run_command({kExe, "optimize", (dir / "opt4.toml").string()}, dir / "log6") == 2);
  CHECK(piezoflag::testing::read_text(dir / "log6").find("flag.colour") != std::string::npos);
  CHECK(!std::filesystem::exists(dir / "bad" / "evaluations"));
}

} // TEST_SUITE

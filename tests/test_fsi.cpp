// The immersed-boundary coupling: the kernel's response matrix, the implicit feedback
// solve, the case keys of bodies and flags, the geometry checks, and coupled runs (a fixed
// cylinder against published data; a piezoelectric inverted flag's energy bookkeeping).
#include <doctest/doctest.h>

#include "test_helpers.hpp"
#include "test_scenes.hpp"

#include <cmath>
#include <filesystem>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "config.hpp"
#include "coupling/feedback_forcing.hpp"
#include "coupling/sheet_points.hpp"
#include "drivers/fsi_driver.hpp"
#include "drivers/run_case.hpp"
#include "piezoflag/errors.hpp"
#include "piezoflag/fluid_model.hpp"
#include "validation/fsi_cases.hpp"

using namespace piezoflag;
using piezoflag::testing::read_text;
using piezoflag::testing::TempDir;

namespace {

/// A uniform stream on [-2, 4] x [-2, 2] with h = 0.05 on [-1, 2] x [-1, 1].
FluidParams small_stream() {
  FluidParams f;
  f.model = FluidModelKind::NavierStokes;
  auto& ns = f.ns;
  ns.re = 100;
  ns.x = GridAxisParams{{-2, 4}, 90, {-1, 2}, 0.05};
  ns.y = GridAxisParams{{-2, 2}, 64, {-1, 1}, 0.05};
  ns.boundary = {BoundaryKind::Inflow, BoundaryKind::Outflow, BoundaryKind::FreeSlip,
                 BoundaryKind::FreeSlip};
  return f;
}

IbPoints ring(double r, int n) {
  IbPoints p;
  for (int k = 0; k < n; ++k) {
    const double th = 2 * std::numbers::pi * k / n;
    p.x.push_back(0.5 + r * std::cos(th));
    p.y.push_back(r * std::sin(th));
  }
  p.vx.assign(n, 0), p.vy.assign(n, 0), p.dx.assign(n, 0), p.dy.assign(n, 0);
  p.w.assign(n, 2 * std::numbers::pi * r / n);
  return p;
}

const std::string& kFlagCase = piezoflag::testing::kFlagH002;

} // namespace

TEST_SUITE("fsi_unit" * piezoflag::testing::unit) {
  TEST_CASE("the kernel response: diagonal (3/8)^2 w / h^2 anywhere, symmetric Gram, zero far") {
    auto flow = make_fluid_model(small_stream());
    // Peskin's 4-point kernel has sum_j phi(r - j)^2 = 3/8 for every shift r, so the
    // diagonal is known exactly wherever the point sits.
    const std::vector<double> x{0.013, 0.04, 1.37, 1.0}, y{-0.2, -0.19, 0.31, -0.9};
    const std::vector<double> w{0.01, 0.02, 0.03, 0.005};
    for (int c = 0; c < 2; ++c) {
      std::vector<double> R;
      flow->ib_response(x, y, w, c, R);
      const double h = flow->grid().h;
      for (int k = 0; k < 4; ++k)
        CHECK(R[k * 4 + k] == doctest::Approx(w[k] * 0.140625 / (h * h)).epsilon(1e-12));
      CHECK(R[0 * 4 + 1] / w[1] == doctest::Approx(R[1 * 4 + 0] / w[0]).epsilon(1e-12));
      CHECK(R[0 * 4 + 1] > 0);
      CHECK(R[0 * 4 + 2] == 0.0); // 4 h apart and more: kernels do not overlap
      CHECK(R[3 * 4 + 2] == 0.0);
    }
  }

  TEST_CASE("retracted sheet points: on the beam, evenly spaced, and their force is the transpose") {
    using V2 = SheetPoints::Vec2;
    const int n = 10;
    const double ds = 0.1, delta = 0.03;
    // A bent polygon: node j at (j ds, (j ds)^2), so every point lies on a known segment.
    std::vector<V2> X(n + 1), V(n + 1);
    for (int j = 0; j <= n; ++j)
      X[j] = V2(j * ds, j * ds * j * ds), V[j] = V2(std::sin(j), std::cos(2.0 * j));
    SheetPoints at_nodes(n, ds, 0.0, 0.0);
    CHECK(at_nodes.at_nodes());
    CHECK(at_nodes.at_point(X, 7) == X[7]);
    CHECK(at_nodes.weight(0) == doctest::Approx(0.05));
    SheetPoints pts(n, ds, delta, delta);
    REQUIRE(pts.size() == std::size_t(n + 1));
    // The ends sit delta in from the nodes 0 and n along the first and last segments.
    CHECK(pts.at_point(X, 0).x() == doctest::Approx(delta).epsilon(1e-12));
    CHECK(pts.at_point(X, n).x() == doctest::Approx(1.0 - delta).epsilon(1e-12));
    double w_sum = 0;
    for (std::size_t k = 0; k < pts.size(); ++k) {
      w_sum += pts.weight(k);
      const double s = delta + k * (1.0 - 2 * delta) / n; // arc parameter along x
      const int j = std::min(int(s / ds), n - 1);
      const double t = s / ds - j;
      CHECK(pts.at_point(X, k).y() ==
            doctest::Approx((1 - t) * X[j].y() + t * X[j + 1].y()).epsilon(1e-12));
    }
    CHECK(w_sum == doctest::Approx(1.0 - 2 * delta).epsilon(1e-12));
    // Transpose: the total force and the power on the nodes are the points' own.
    std::vector<double> fx(n + 1), fy(n + 1);
    for (int k = 0; k <= n; ++k)
      fx[k] = 1.0 + 0.3 * k, fy[k] = std::cos(0.7 * k);
    const std::vector<V2> F = pts.to_nodes(fx, fy);
    V2 total_nodes = V2::Zero(), total_points = V2::Zero();
    double power_nodes = 0, power_points = 0;
    for (int j = 0; j <= n; ++j) {
      const double wj = (j == 0 || j == n) ? 0.5 * ds : ds;
      total_nodes += wj * F[j], power_nodes += wj * F[j].dot(V[j]);
    }
    for (int k = 0; k <= n; ++k) {
      total_points += pts.weight(k) * V2(fx[k], fy[k]);
      power_points += pts.weight(k) * V2(fx[k], fy[k]).dot(pts.at_point(V, k));
    }
    CHECK((total_nodes - total_points).norm() < 1e-13);
    CHECK(power_nodes == doctest::Approx(power_points).epsilon(1e-13));
    CHECK_THROWS_AS(SheetPoints(n, ds, 0.5, 0.5), std::invalid_argument);
  }

  TEST_CASE("the implicit feedback brings a stream to rest at a ring, stably for any gain") {
    // The explicit form (F from the velocity before the step) is unstable once
    // |b| dt R > 2 (here R dt ~ 3, so |b| > 1); the implicit one is stable for all gains.
    // Its model leaves out the projection, which gives back part of an impulsive start's
    // slip: the integral term removes that over the next steps.
    for (double b : {-10.0, -1e3, -1e5}) {
      auto flow = make_fluid_model(small_stream());
      const IbPoints p = ring(0.25, 32);
      FeedbackForcing ff(100 * b, b, p.size(), true);
      std::vector<double> slips;
      for (int n = 0; n < 40; ++n) {
        const double t0 = flow->time();
        flow->clear_force();
        flow->step();
        const double dt = flow->time() - t0;
        ff.spread_step_force(*flow, p, dt);
        flow->apply_force_impulse();
        ff.finish_step(*flow, p, dt);
        slips.push_back(ff.slip());
      }
      INFO("b = " << b << ", slip after 1, 10, 40 steps: " << slips[0] << ", " << slips[9]
                  << ", " << slips[39]);
      CHECK(std::isfinite(slips.back()));
      CHECK(slips.back() < slips[0]);
      if (b <= -1e3) CHECK(slips.back() < 0.02);
      if (b <= -1e3) CHECK(ff.body_force(p)[0] > 0); // drag: the body holds the stream back
    }
  }

  TEST_CASE("bodies, flags and coupling keys parse, round-trip, and reject bad values") {
    const std::string base = kFlagCase + R"(
[[body]]
kind = "cylinder"
center = [1.5, 0.8]
diameter = 0.2
rotation_rate = 0.5
rotation_until = 1.0
[coupling]
feedback_a = -1e4
feedback_b = -50
extrapolation = 0
max_iterations = 4
iteration_tol = 1e-5
)";
    const Params p = parse_case(base, "case.toml");
    REQUIRE(p.bodies.size() == 1);
    CHECK(p.bodies[0].center[1] == 0.8);
    CHECK(p.coupling.feedback_b == -50);
    CHECK(p.coupling.extrapolation == 0);
    CHECK(p.coupling.max_iterations == 4);
    CHECK(p.coupling.iteration_tol == 1e-5);
    CHECK(all_flags(p).size() == 1);
    CHECK(run_kind(p) == RunKind::Coupled);
    const Params q = parse_case(resolved_toml(p), "config.toml");
    CHECK(resolved_toml(q) == resolved_toml(p));
    CHECK_THROWS_WITH_AS(parse_case(base, "c", {"coupling.feedback_a=1"}),
                         doctest::Contains("coupling.feedback_a"), InputError);
    CHECK_THROWS_WITH_AS(parse_case(base, "c", {"coupling.extrapolation=2"}),
                         doctest::Contains("coupling.extrapolation"), InputError);
    CHECK_THROWS_AS(parse_case(base, "c", {"coupling.kernel=\"gauss6\""}), InputError);
    CHECK_THROWS_WITH_AS(parse_case(base, "c", {"coupling.max_iterations=0"}),
                         doctest::Contains("coupling.max_iterations"), InputError);
    CHECK_THROWS_WITH_AS(parse_case(base, "c", {"coupling.iteration_tol=1"}),
                         doctest::Contains("coupling.iteration_tol"), InputError);
    CHECK_THROWS_WITH_AS(parse_case("[[body]]\ndiameter = 1\n", "c"),
                         doctest::Contains("needs fluid.model"), InputError);
  }

  TEST_CASE("geometry checks: outside the uniform block, overlapping, too long") {
    const Params p = parse_case(kFlagCase, "case.toml");
    CHECK_NOTHROW(check_fsi_geometry(p));
    CHECK_THROWS_WITH_AS(check_fsi_geometry(parse_case(kFlagCase, "c", {"flag.position=[1.8, 0]"})),
                         doctest::Contains("outside the uniform block"), InputError);
    Params cyl = p;
    cyl.bodies = {BodyParams{BodyKind::Cylinder, {0.5, 0.1}, 0.3}};
    CHECK_THROWS_WITH_AS(check_fsi_geometry(cyl), doctest::Contains("overlap"), InputError);
    cyl.bodies = {BodyParams{BodyKind::Cylinder, {1.8, 0.7}, 0.2},
                  BodyParams{BodyKind::Cylinder, {1.9, 0.7}, 0.2}};
    CHECK_THROWS_WITH_AS(check_fsi_geometry(cyl), doctest::Contains("overlap"), InputError);
    Params small = parse_case(kFlagCase, "c", {"fluid.y.range=[-0.9, 0.9]", "fluid.y.uniform=[-0.8, 0.8]", "fluid.y.cells=90"});
    CHECK_THROWS_WITH_AS(check_fsi_geometry(small), doctest::Contains("too long"), InputError);
    // The retracted points must keep 3/4 of the flag: on a grid of h = 0.05 that allows
    // up to 2.5 h per edge, and the message names the key and that bound.
    const std::vector<std::string> coarse{"fluid.x.spacing=0.05", "fluid.y.spacing=0.05",
                                          "fluid.x.cells=120", "fluid.y.cells=90"};
    auto with = [&](const std::string& kv) {
      std::vector<std::string> o = coarse;
      o.push_back(kv);
      return parse_case(kFlagCase, "c", o);
    };
    CHECK_NOTHROW(check_fsi_geometry(with("coupling.edge_retraction=2.5")));
    CHECK_THROWS_WITH_AS(check_fsi_geometry(with("coupling.edge_retraction=2.6")),
                         doctest::Contains("allowed up to 2.5"), InputError);
    CHECK_THROWS_AS(parse_case(kFlagCase, "c", {"coupling.edge_retraction=-0.5"}), InputError);
    CHECK_THROWS_AS(parse_case(kFlagCase, "c", {"coupling.edge_retraction=5"}), InputError);
    // The fixed-step integrator restarts and lands on fluid steps like IDA: no refusal.
    CHECK_NOTHROW(check_fsi_geometry(parse_case(kFlagCase, "c", {"solver.method=\"fixed_step\""})));
  }
}

TEST_SUITE("fsi_cylinder" * piezoflag::testing::validation) {
  TEST_CASE("cylinder, Re 100, h = D/20: Cd, lift and St within the published spread") {
    // The coarse grid (CI) may sit outside the spread by half its width; the full check
    // (h = D/40, t = 150) is `piezoflag validate cylinder --re 100` (slow suite).
    const validation::Report rep = validation::cylinder_report(100, 20, 60.0, 0.5);
    for (const auto& row : rep.rows) {
      INFO(row.quantity << ": " << row.measured << " (error " << row.error << ", tolerance "
                        << row.tolerance << ")");
      CHECK(row.pass());
    }
  }
}

TEST_SUITE("fsi_flag" * piezoflag::testing::validation) {
  TEST_CASE("piezoelectric inverted flag in a stream: it deflects, and the work balances") {
    // With the points held back from the edges too: a wrong map from the nodes to the
    // points (positions, velocities or the step's displacement) shows as slip.
    for (const std::string& retraction : std::vector<std::string>{"0", "0.5"}) {
    CAPTURE(retraction);
    const Params p = parse_case(kFlagCase, "case.toml",
                                {"coupling.edge_retraction=" + retraction});
    const FsiOutput out = simulate_fsi(p);
    REQUIRE(out.status == "complete");
    const auto tip = out.series("tip_y"), em = out.series("e_mech"), ee = out.series("e_elec");
    const auto win = out.series("w_in"), wr = out.series("w_r"), fx = out.series("fx");
    const auto slip = out.series("slip"), cerr = out.series("constraint_err");
    // K* = 0.25 is past the divergence threshold: the bent flag bends further.
    CHECK(tip.back() > 0.12);
    // Energy of the structure: what the fluid's force did on it went into the flag and
    // the resistor (to the IDA tolerance of the coupled run, rtol 1e-4).
    const double e0 = em.front() + ee.front();
    double worst = 0;
    for (std::size_t k = 0; k < em.size(); ++k)
      worst = std::max(worst, std::abs(em[k] + ee[k] + wr[k] - e0 - win[k]));
    CHECK(worst < 1e-3 * std::max(1e-3, win.back()));
    CHECK(wr.back() > 0);
    // The stream drags the flag downstream, and holds no-slip to a few percent.
    CHECK(fx.back() > 0);
    double max_slip = 0;
    for (std::size_t k = slip.size() / 4; k < slip.size(); ++k)
      max_slip = std::max(max_slip, slip[k]);
    CHECK(max_slip < 0.05);
    CHECK(*std::max_element(cerr.begin(), cerr.end()) < 1e-6);
    }
  }
}

TEST_SUITE("fsi_flag" * piezoflag::testing::validation) {
  TEST_CASE("the structure-force iteration converges each step, keeps the work balance, and converges in dt") {
    // tip_y at exactly t (runs end at the first step past t_end): linear between samples.
    const auto tip_at = [](const FsiOutput& o, double t) {
      const auto ts = o.series("t"), y = o.series("tip_y");
      for (std::size_t k = 1; k < ts.size(); ++k)
        if (ts[k] >= t) return y[k - 1] + (y[k] - y[k - 1]) * (t - ts[k - 1]) / (ts[k] - ts[k - 1]);
      return y.back();
    };
    const auto run = [](const std::vector<std::string>& set) {
      FsiOutput o = simulate_fsi(parse_case(kFlagCase, "case.toml", set));
      REQUIRE(o.status == "complete");
      return o;
    };
    const FsiOutput lag = run({"coupling.max_iterations=1"});
    std::vector<double> tips;
    for (const char* cfl : {"fluid.cfl=0.5", "fluid.cfl=0.25", "fluid.cfl=0.125"}) {
      const FsiOutput b = run({cfl, "coupling.max_iterations=30"});
      // Every step converged to the default tolerance (1e-3), in a few passes: the fixed
      // point's gain is the inertia of the fluid under the kernel over the flag's, ~h/m*.
      CHECK(b.cost.unconverged_steps == 0);
      CHECK(b.cost.max_iteration_residual <= 1e-3);
      const double passes = double(b.cost.passes) / b.cost.fluid_steps;
      CHECK(passes >= 1.5);
      CHECK(passes < 4.0);
      // The work balance holds as in the lagged scheme: each pass restarts the works from
      // the step's start, so the passes thrown away leave no trace.
      const auto em = b.series("e_mech"), ee = b.series("e_elec"), win = b.series("w_in"),
                 wr = b.series("w_r");
      double worst = 0;
      for (std::size_t k = 0; k < em.size(); ++k)
        worst = std::max(worst, std::abs(em[k] + ee[k] + wr[k] - em.front() - ee.front() - win[k]));
      CHECK(worst < 1e-3 * std::max(1e-3, win.back()));
      tips.push_back(tip_at(b, 1.0));
      MESSAGE(std::string(cfl) << ": passes per step " << passes << ", tip at t = 1: " << tips.back());
    }
    CHECK(lag.cost.passes == lag.cost.fluid_steps);
    // Halving dt at least halves the change (measured 1.2e-3, then 3.3e-4): the iterated
    // step converges in dt. (The lagged one, at CFL 0.125 here, loses the flag's
    // stability: dt collapses to 2e-4 — docs/validation.md "Coupled runs".)
    const double d1 = std::abs(tips[0] - tips[1]), d2 = std::abs(tips[1] - tips[2]);
    CHECK(d2 < 0.5 * d1);
    CHECK(d1 < 0.01 * std::abs(tips[2]));
    // The lagged force's first-order error at CFL 0.5 is a few percent of the deflection
    // (measured 2.9% against the iterated step at CFL 0.125).
    const double e_lag = std::abs(tip_at(lag, 1.0) - tips[2]) / std::abs(tips[2]);
    MESSAGE("lagged scheme's tip error at CFL 0.5: " << e_lag);
    CHECK(e_lag < 0.05);
  }
}

TEST_SUITE("fsi_flag" * piezoflag::testing::validation) {
  TEST_CASE("a diverging coupling stops at once with the time, the body and the point, partial") {
    namespace fs = std::filesystem;
    // A limit below any real slip stands in for a blow-up: the same path, in one step.
    const Params p = parse_case(kFlagCase, "case.toml", {"coupling.max_slip=1e-9"});
    const FsiOutput out = simulate_fsi(p);
    CHECK(out.status == "partial");
    CHECK(out.cost.fluid_steps == 1);
    CHECK(out.reason.find("diverged at t = ") != std::string::npos);
    CHECK(out.reason.find("flag 1 node ") != std::string::npos);
    CHECK(out.reason.find("coupling.max_slip = 1e-09") != std::string::npos);
    REQUIRE(out.rows.size() == 2); // t = 0 and the diverged state
    CHECK(out.series("slip").back() > 1e-9);
    const TempDir tmp("fsi_diverge");
    const fs::path dir = tmp.path / "run";
    CHECK(run_fsi_case(p, dir, false) == 3);
    const std::string text = read_text(dir / "summary.json");
    CHECK(text.find("\"partial\"") != std::string::npos);
    CHECK(text.find("diverged") != std::string::npos);
  }
}

TEST_SUITE("fsi_restart" * piezoflag::testing::validation) {
  TEST_CASE("a run stopped at a checkpoint and restarted matches the uninterrupted run bit for bit") {
    namespace fs = std::filesystem;
    const TempDir tmp("fsi_restart");
    const fs::path& root = tmp.path;
    Params p = parse_case(kFlagCase, "case.toml",
                          {"coupling.checkpoint_dt=0.25", "run.field_dt=0.2", "run.t_end=0.8"});
    CHECK(run_fsi_case(p, root / "a", false) == 0);
    // Interrupted at the checkpoint after t = 0.4; the rows and fields past it (none
    // here) would be dropped on restart, so at most one checkpoint interval is lost.
    CHECK(run_fsi_case(p, root / "b", false, 0.4) == 3);
    CHECK(fs::exists(root / "b" / "checkpoint.h5"));
    CHECK(restart_case(root / "b", false) == 0);
    const std::string a = read_text(root / "a" / "timeseries.csv"),
                      b = read_text(root / "b" / "timeseries.csv");
    CHECK(a.size() > 1000);
    CHECK(a == b);
    // A restart needs a checkpoint: a run without one is refused with the reason.
    CHECK_THROWS_WITH_AS(restart_case(root / "nowhere", false), doctest::Contains("no such"),
                         InputError);
  }
}

TEST_SUITE("slow" * piezoflag::testing::slow) {
  TEST_CASE("hard cases in the flow run to their end: K* = 0.1, K* = 0.4, beta = 100, omega0 = 10") {
    struct Hard {
      double k, beta, omega0;
    };
    for (const Hard c : {Hard{0.1, 0.3, 0.0}, Hard{0.4, 0.3, 0.0}, Hard{0.25, 100.0, 0.0},
                         Hard{0.25, 0.3, 10.0}}) {
      const Params p = validation::piezo_flag_case(c.k, 0.9, c.beta, c.omega0, 0.02, 80, 20.0);
      const FsiOutput out = simulate_fsi(p);
      INFO("K* " << c.k << ", beta " << c.beta << ", omega0 " << c.omega0 << ": " << out.reason);
      CHECK(out.status == "complete");
      const auto slip = out.series("slip"), cerr = out.series("constraint_err");
      CHECK(*std::max_element(slip.begin() + slip.size() / 4, slip.end()) < 0.1);
      CHECK(*std::max_element(cerr.begin(), cerr.end()) < 1e-5);
    }
  }

  TEST_CASE("cylinder, Re 100 at h = D/40 and Re 200 at D/80, t = 150: within the published spread") {
    // Re 200 needs the finer grid: its lift amplitude converges from below (0.677 at D/40,
    // 0.689 at D/60, 0.692 at D/80, Richardson 0.693; docs/validation.md "Cylinders").
    for (const auto& [re, cells] : {std::pair{100, 40}, std::pair{200, 80}}) {
      const validation::Report rep = validation::cylinder_report(re, cells, 150.0, 0.0);
      for (const auto& row : rep.rows) {
        INFO("Re " << re << ", " << row.quantity << ": " << row.measured);
        CHECK(row.pass());
      }
    }
  }
}

// Validation of the Navier–Stokes solver against exact solutions and published data.
// Grid sizes fit CI; the `slow` suite repeats the cavity on finer grids.
#include <doctest/doctest.h>

#include "test_helpers.hpp"

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "drivers/flow_driver.hpp"
#include "drivers/run_case.hpp"
#include "validation/fluid_cases.hpp"

using namespace piezoflag;
using namespace piezoflag::validation;

namespace {
void check_report(const Report& rep) {
  REQUIRE_MESSAGE(!rep.rows.empty(), "the report has no rows: nothing was checked");
  for (const Row& r : rep.rows) {
    CAPTURE(r.quantity);
    CAPTURE(r.measured);
    CAPTURE(r.reference);
    CHECK(r.pass());
  }
}
} // namespace

TEST_SUITE("fluid_taylor_green" * piezoflag::testing::validation) {
  TEST_CASE("Taylor-Green vortex: second order in space and time, divergence-free to round-off") {
    // Orders >= 1.8 (the rows carry the bound); the space errors are against the exact decay
    // e^{-2t/Re}, the time errors against the semi-discrete decay (docs/theory.md).
    check_report(taylor_green_report());
  }
  TEST_CASE("Taylor-Green: the exact and the CHOLMOD solvers give the factored one's answer") {
    const double re = 100;
    for (FluidSolverKind k : {FluidSolverKind::Fdm, FluidSolverKind::Cholmod}) {
      Params p = taylor_green_case(32, 0.05, 1.0, re);
      p.fluid.ns.linear_solver = k;
      const FlowRunOutput a = simulate_flow(p);
      p.fluid.ns.linear_solver = FluidSolverKind::Factored;
      const FlowRunOutput b = simulate_flow(p);
      const GridSnapshot ga = a.solver->snapshot(), gb = b.solver->snapshot();
      double d = 0;
      for (std::size_t i = 0; i < ga.u.size(); ++i)
        d = std::max(d, std::abs(ga.u[i] - gb.u[i]));
      // Both are second order in dt; they differ by the factorization term O(dt^2 / Re^2).
      CHECK(d < 1e-8);
    }
  }
}

TEST_SUITE("fluid_cavity" * piezoflag::testing::validation) {
  TEST_CASE("cavity from rest: fdm and cholmod agree, factored differs by O(dt^2)") {
    // Walls on all sides (Dirichlet and Neumann ends, a singular Poisson problem), 200 steps
    // at a fixed dt: the two exact solvers must give the same flow to round-off.
    const auto run = [](FluidSolverKind k, double dt) {
      Params p = cavity_case(100, 48);
      p.fluid.ns.dt = dt;
      p.fluid.ns.linear_solver = k;
      p.fluid.ns.steady_tol = 0;
      p.run.t_end = 1.0;
      return simulate_flow(p).solver->snapshot();
    };
    const auto diff = [](const GridSnapshot& a, const GridSnapshot& b) {
      double d = 0;
      for (std::size_t i = 0; i < a.u.size(); ++i)
        d = std::max({d, std::abs(a.u[i] - b.u[i]), std::abs(a.v[i] - b.v[i])});
      return d;
    };
    const GridSnapshot fdm = run(FluidSolverKind::Fdm, 0.01);
    CHECK(diff(fdm, run(FluidSolverKind::Cholmod, 0.01)) < 1e-11);
    // The factorization error is O(dt^2) globally: halving dt divides it by about 4.
    const double e1 = diff(fdm, run(FluidSolverKind::Factored, 0.01));
    const double e2 = diff(run(FluidSolverKind::Fdm, 0.005), run(FluidSolverKind::Factored, 0.005));
    CAPTURE(e1);
    CAPTURE(e2);
    CHECK(e1 < 1e-3);
    CHECK(e1 / e2 > 3.0);
  }
}

TEST_SUITE("fluid_channel" * piezoflag::testing::validation) {
  TEST_CASE("plane Poiseuille flow: the steady parabola to discretization accuracy") {
    check_report(channel_report());
  }
}

TEST_SUITE("fluid_cavity" * piezoflag::testing::validation) {
  TEST_CASE("lid-driven cavity Re = 100 and 1000 on 128 x 128: within 2% of Ghia et al.") {
    for (int re : {100, 1000}) {
      CAPTURE(re);
      check_report(cavity_report(re, 128));
    }
  }
}

TEST_SUITE("fluid_freestream" * piezoflag::testing::validation) {
  TEST_CASE("an empty freestream on the stretched default grid stays uniform") {
    // The paper's 500 x 400 grid (ratios ~1.03-1.04), inflow, convective outflow, free slip.
    Params p;
    p.has_flag = false;
    p.fluid.model = FluidModelKind::NavierStokes;
    p.run.t_end = 3.0; // 546 steps at CFL 0.5: the outflow boundary is updated every step
    p.run.sample_dt = 0.1;
    const FlowRunOutput out = simulate_flow(p);
    REQUIRE(out.status == "complete");
    const GridSnapshot g = out.solver->snapshot();
    double dev = 0;
    for (std::size_t k = 0; k < g.u.size(); ++k)
      dev = std::max({dev, std::abs(g.u[k] - 1.0), std::abs(g.v[k]), std::abs(g.p[k] - g.p[0])});
    CHECK(dev < 1e-12);
    CHECK(out.solver->diagnostics().max_divergence < 1e-12 / 0.011);
    CHECK(out.solver->steps() > 500);
  }

  TEST_CASE("a vortex carried through the convective outflow leaves little behind") {
    // A Gaussian-core vortex (peak swirl A = 0.1 at r = 0.5) in the unit stream, Re = 200,
    // on a block of h = 0.04 stretched to dx ~ 0.34 at the outflow (ratio 1.02). It leaves
    // at t ~ 12; what remains afterwards is reflection from the outflow condition and the
    // stretched cells. Measured: 4.7% of A at t = 16, 0.7% at t = 20.
    FluidParams fp;
    fp.model = FluidModelKind::NavierStokes;
    fp.ns.re = 200;
    fp.ns.x = GridAxisParams{{-4, 12}, 220, {-2, 2}, 0.04};
    fp.ns.y = GridAxisParams{{-5, 5}, 130, {-1.5, 1.5}, 0.04};
    auto f = make_fluid_model(fp);
    const double a = 0.1, rc = 0.5;
    f->set_velocity([&](double x, double y) {
      const double r = std::hypot(x, y);
      if (r == 0) return std::array<double, 2>{1.0, 0.0};
      const double ut = a * (r / rc) * std::exp(0.5 * (1 - r * r / (rc * rc)));
      return std::array<double, 2>{1 - ut * y / r, ut * x / r};
    });
    const auto deviation = [&] {
      const GridSnapshot g = f->snapshot();
      double d = 0;
      for (std::size_t k = 0; k < g.u.size(); ++k)
        d = std::max({d, std::abs(g.u[k] - 1.0), std::abs(g.v[k])});
      return d / a;
    };
    CHECK(deviation() > 0.8); // the vortex is there at the start
    while (f->time() < 20.0 - 1e-9) {
      f->limit_next_step_to(20.0);
      f->step();
    }
    CHECK(deviation() < 0.02);
  }

  TEST_CASE("a run that blows up stops at once, says where, and is marked partial") {
    Params p = taylor_green_case(32, 0.5, 20.0, 100); // CFL ~5 with fixed dt
    namespace fs = std::filesystem;
    const piezoflag::testing::TempDir tmp("fluid_blowup");
    const fs::path dir = tmp.path / "run";
    const int rc = run_case(p, dir, false);
    CHECK(rc == 3);
    const auto j = piezoflag::testing::read_json(dir / "summary.json");
    CHECK(j["status"] == "partial");
    const std::string reason = j["reason"];
    CHECK(reason.find("blew up") != std::string::npos);
    CHECK(reason.find("step") != std::string::npos);
    CHECK(reason.find("(x, y)") != std::string::npos);
    CHECK(j["t_reached"].get<double>() < 20.0);
    CHECK(fs::exists(dir / "timeseries.csv"));
    CHECK(fs::exists(dir / "fields.h5"));
  }
}

TEST_SUITE("slow" * piezoflag::testing::slow) {
  TEST_CASE("lid-driven cavity on 256 x 256: still within 2% of Ghia et al.") {
    // Not closer than on 128 x 128 everywhere: Ghia's own 129 x 129 solution differs from
    // converged spectral ones by up to 1.2% at Re = 1000 (Botella & Peyret 1998: v_min
    // -0.5271 against Ghia's -0.5155), and a finer grid converges towards those.
    for (int re : {100, 1000}) {
      CAPTURE(re);
      check_report(cavity_report(re, 256));
    }
  }
}

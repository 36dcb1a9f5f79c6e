#include "bench/bench_fluid.hpp"

#include <fmt/format.h>
#include <omp.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <vector>

#include "piezoflag/errors.hpp"
#include "piezoflag/fluid_model.hpp"
#include "piezoflag/params.hpp"
#include "util/stopwatch.hpp"

namespace piezoflag {

namespace {


struct Timed {
  std::string solver;
  double setup_s = 0;
  FlowTimings per_step; ///< ms
  double wall_ms = 0;   ///< ms per step, wall clock around step()
  double dt = 0;
  double max_dev = 0; ///< max |u - 1|, |v| after the timed steps (stays 0 for a freestream)
  bool mirrored = false; ///< the pressure transforms used the mirror symmetry
};

FluidSolverKind solver_kind(const std::string& s) {
  if (s == "fdm") return FluidSolverKind::Fdm;
  if (s == "cholmod") return FluidSolverKind::Cholmod;
  if (s == "factored") return FluidSolverKind::Factored;
  throw InputError(
      fmt::format("bench fluid --solvers: unknown '{}'; allowed: fdm, cholmod, factored", s));
}

Timed time_solver(const std::string& name, const FluidBenchOptions& opt) {
  FluidParams fp;
  fp.model = FluidModelKind::NavierStokes;
  fp.ns.linear_solver = solver_kind(name);
  if (opt.nx != 500 || opt.ny != 400) {
    fp.ns.x.cells = opt.nx, fp.ns.y.cells = opt.ny;
    fp.ns.x.spacing = fp.ns.y.spacing = 0.0; // uniform: a small grid cannot hold the block
  }
  Timed t;
  t.solver = name;
  Stopwatch watch;
  auto f = make_fluid_model(fp);
  t.setup_s = watch.seconds();
  for (int k = 0; k < 3; ++k)
    f->step();
  const FlowTimings before = f->timings();
  watch.restart();
  for (int k = 0; k < opt.steps; ++k)
    f->step();
  t.wall_ms = 1e3 * watch.seconds() / opt.steps;
  const FlowTimings after = f->timings();
  const double s = 1e3 / opt.steps;
  t.per_step = {(after.convection - before.convection) * s,
                (after.diffusion - before.diffusion) * s, (after.pressure - before.pressure) * s,
                (after.rest - before.rest) * s};
  t.dt = f->dt();
  t.mirrored = f->pressure_mirrored();
  const GridSnapshot g = f->snapshot();
  for (std::size_t k = 0; k < g.u.size(); ++k)
    t.max_dev = std::max({t.max_dev, std::abs(g.u[k] - 1.0), std::abs(g.v[k])});
  return t;
}

/// Streaming bandwidth (bytes/s) of a = b + s c over arrays far larger than the caches,
/// with the threads the solver uses; the best of a few repetitions.
double stream_bandwidth() {
  const std::size_t n = std::size_t(1) << 24; // 3 x 128 MiB
  std::vector<double> a(n, 0.0), b(n, 1.0), c(n, 2.0);
  double best = 0;
  for (int rep = 0; rep < 5; ++rep) {
    const Stopwatch watch;
#pragma omp parallel for schedule(static)
    for (std::size_t k = 0; k < n; ++k)
      a[k] = b[k] + 0.5 * c[k];
    const double s = watch.seconds();
    best = std::max(best, 3.0 * 8.0 * n / s);
  }
  if (a[n / 2] != 2.0) throw std::runtime_error("stream check failed");
  return best;
}

/// Milliseconds of one (rows x k)(k x k) dense product, the shape of a pressure transform.
double time_product(int rows, int k) {
  Eigen::MatrixXd a = Eigen::MatrixXd::Random(rows, k), q = Eigen::MatrixXd::Random(k, k),
                  c(rows, k);
  c.noalias() = a * q; // warm-up
  double best = 1e30;
  for (int rep = 0; rep < 10; ++rep) {
    const Stopwatch watch;
    c.noalias() = a * q;
    best = std::min(best, 1e3 * watch.seconds());
    a(0, 0) += 1e-300 * c(0, 0); // keep the product live
  }
  return best;
}

/// Full-grid array passes (8 bytes x cells each) one step of the factored default must
/// make, counted from the code: every read or written field counts once per sweep.
struct PassModel {
  const char* phase;
  int passes;
  const char* what;
};
const std::vector<PassModel>& pass_model() {
  static const std::vector<PassModel> m{
      {"convection", 13, "read u, v, p, H, H_old, f (x2 components), write H, rhs (x2)"},
      {"diffusion", 2 * 14, "per component: weight, transpose, 2 tridiagonal sweeps (r+w), back"},
      {"pressure", 12, "weight, 2 transforms in, tridiagonal sweeps, 2 transforms out (r+w)"},
      {"rest", 14, "update u, v; divergence; projection; pressure; CFL and change scans"},
  };
  return m;
}

} // namespace

int bench_fluid(const FluidBenchOptions& opt) {
  fmt::print("bench fluid: empty freestream, {} x {} cells, Re = 200, CFL 0.5, {} timed steps, "
             "{} OpenMP thread(s)\n\n",
             opt.nx, opt.ny, opt.steps, omp_get_max_threads());
  std::vector<Timed> rows;
  for (const std::string& s : opt.solvers) {
    rows.push_back(time_solver(s, opt));
    fmt::print(stderr, "  {} done\n", s);
  }
  fmt::print("{:<10} {:>8} {:>11} {:>10} {:>10} {:>8} {:>9} {:>9}  {}\n", "solver", "setup_s",
             "convection", "diffusion", "pressure", "rest", "total_ms", "wall_ms", "max|u-U|");
  for (const Timed& t : rows)
    fmt::print("{:<10} {:>8.2f} {:>11.2f} {:>10.2f} {:>10.2f} {:>8.2f} {:>9.2f} {:>9.2f}  {:.1e}\n",
               t.solver, t.setup_s, t.per_step.convection, t.per_step.diffusion,
               t.per_step.pressure, t.per_step.rest, t.per_step.total(), t.wall_ms, t.max_dev);

  const double bw = stream_bandwidth();
  const double cells = double(opt.nx) * opt.ny;
  int passes = 0;
  fmt::print("\nmemory-bandwidth bound (streaming a = b + s c: {:.1f} GB/s measured):\n", bw / 1e9);
  for (const PassModel& m : pass_model()) {
    passes += m.passes;
    fmt::print("  {:<11} {:>3} passes  {:>6.2f} ms  ({})\n", m.phase, m.passes,
               m.passes * 8 * cells / bw * 1e3, m.what);
  }
  const double bound_ms = passes * 8 * cells / bw * 1e3;
  // The pressure solve's two transforms are dense products, bounded by the flop rate
  // instead: time one product of the same shape.
  // On a grid that is its own mirror image (the default: y is centred at 0) each transform
  // is two products of half the size: half the flops.
  const int n_small = std::min(opt.nx, opt.ny), n_large = std::max(opt.nx, opt.ny);
  const bool mirrored = rows.front().mirrored;
  const double gemm_flops = (mirrored ? 0.5 : 1.0) * 2 * 2.0 * n_small * n_small * n_large;
  const double gemm_ms =
      mirrored ? 4 * time_product(n_large, n_small / 2) : 2 * time_product(n_large, n_small);
  fmt::print("  total       {:>3} passes  {:>6.2f} ms per step\n", passes, bound_ms);
  fmt::print("pressure transforms{}: {:.2f} GFlop of dense products, {:.2f} ms at the measured "
             "Eigen product rate ({:.1f} GFlop/s)\n",
             mirrored ? " (mirrored, half size)" : "", gemm_flops / 1e9, gemm_ms,
             gemm_flops / gemm_ms / 1e6);
  fmt::print("limit of one step: {:.2f} ms (bandwidth) + {:.2f} ms (transforms) = {:.2f} ms\n",
             bound_ms, gemm_ms, bound_ms + gemm_ms);

  auto it =
      std::find_if(rows.begin(), rows.end(), [](const Timed& t) { return t.solver == "factored"; });
  const Timed& def = it != rows.end() ? *it : rows.front();
  fmt::print("\ndefault ({}): {:.2f} ms per step = {:.1f} x the bandwidth bound, {:.1f} x the "
             "bandwidth + transform limit\n",
             def.solver, def.wall_ms, def.wall_ms / bound_ms, def.wall_ms / (bound_ms + gemm_ms));
  const double paper_dt = 2e-4;
  fmt::print("cost per time unit: paper's dt = {:g}: {:.0f} steps = {:.1f} s; CFL 0.5 dt = {:.4g}: "
             "{:.0f} steps = {:.2f} s ({:.1f}x less)\n",
             paper_dt, 1 / paper_dt, def.wall_ms / paper_dt / 1e3, def.dt, 1 / def.dt,
             def.wall_ms / def.dt / 1e3, def.dt / paper_dt);
  fmt::print("ms_per_step {:.2f}\n", def.wall_ms);
  return 0;
}

} // namespace piezoflag

// The coupling behind the fluid door: CoupledSystem driven by a fluid that is not the
// Navier–Stokes solver. The fake is a rigid medium at rest (velocity 0 everywhere, no
// response to forces), in which the feedback force of eq. 3.8 is a spring |a| and a
// dashpot |b| per unit length holding each node at its start position (U = 0, so
// E = int (U - V) dt = -(X - X0)). A cantilever in it is a beam on a Winkler foundation:
// mode k rings at omega_k^2 = m* (K* lambda_k^4 + |a|) (lambda_1 = 1.8751) and decays at
// |b| m* / 2. That checks, through the interface alone, the sign and size of the feedback,
// the structure's substeps, the force iteration and both integrators.
#include <doctest/doctest.h>

#include "test_helpers.hpp"

#include <cmath>
#include <map>
#include <memory>

#include "analysis/time_series.hpp"
#include "config.hpp"
#include "coupling/coupled_system.hpp"
#include "drivers/fsi_driver.hpp"
#include "piezoflag/fluid_model.hpp"

using namespace piezoflag;

namespace {

/// A rigid medium: nothing moves, forces are recorded (their integral) and ignored.
class RigidMedium final : public FluidModel {
public:
  explicit RigidMedium(double dt) : dt_(dt) {}
  std::string name() const override { return "rigid_medium"; }
  void step() override {
    t_ += dt_;
    ++steps_;
  }
  void limit_next_step_to(double) override {}
  double time() const override { return t_; }
  long steps() const override { return steps_; }
  double dt() const override { return dt_; }
  FlowDiagnostics diagnostics() const override { return {}; }
  double max_change() const override { return 0; }
  FlowTimings timings() const override { return {}; }
  FlowGridInfo grid() const override {
    FlowGridInfo g;
    g.nx = g.ny = 1;
    g.h = 0.02;
    g.uniform_box = {-0.5, 2.5, -1.2, 1.2};
    g.domain = {-8, 20, -10, 10};
    return g;
  }
  std::string linear_solver() const override { return "none"; }
  void set_velocity(const std::function<std::array<double, 2>(double, double)>&) override {}
  std::array<double, 3> probe(double, double) const override { return {0, 0, 0}; }
  LineSample sample_line(const LineProbeParams& line) const override { return {line.name}; }
  GridSnapshot snapshot() const override { return {}; }
  void interpolate_velocity(std::span<const double>, std::span<const double>,
                            std::span<double> u, std::span<double> v) const override {
    std::fill(u.begin(), u.end(), 0.0);
    std::fill(v.begin(), v.end(), 0.0);
  }
  void spread_force(std::span<const double> x, std::span<const double> y,
                    std::span<const double> fx, std::span<const double> fy,
                    double ds) override {
    std::vector<double> w(x.size(), ds);
    spread_force_weighted(x, y, fx, fy, w);
  }
  void spread_force_weighted(std::span<const double>, std::span<const double>,
                             std::span<const double> fx, std::span<const double> fy,
                             std::span<const double> w) override {
    for (std::size_t k = 0; k < fx.size(); ++k)
      force_[0] += fx[k] * w[k], force_[1] += fy[k] * w[k];
  }
  void ib_response(std::span<const double> x, std::span<const double>, std::span<const double>,
                   int, std::vector<double>& R) const override {
    R.assign(x.size() * x.size(), 0.0);
  }
  void apply_force_impulse() override {}
  FlowState save_state() const override { return {{"t", {t_}}, {"steps", {double(steps_)}}}; }
  void restore_state(const FlowState& s) override {
    t_ = s.at("t")[0];
    steps_ = long(s.at("steps")[0]);
  }
  void clear_force() override { force_ = {0, 0}; }
  std::array<double, 2> force_integral() const override { return force_; }

private:
  double dt_, t_ = 0;
  long steps_ = 0;
  std::array<double, 2> force_{0, 0};
};

const char* kWinklerCase = R"(
[run]
t_end = 12.0
sample_dt = 0.005
[flag]
n_segments = 40
stiffness = 0.25
[flag.initial]
shape = "loaded"
amplitude = 0.01
[fluid]
model = "navier_stokes"
[coupling]
feedback_a = -5.0
feedback_b = -0.05
)";

/// The tip's angular frequency over the run (mean crossings).
double tip_omega(const FsiOutput& out) {
  const auto t = out.series("t"), y = out.series("tip_y");
  return analysis::periodic_stats(t, y, 0.0).omega;
}

FsiOutput run_in_rigid_medium(const std::vector<std::string>& set, double dt) {
  const Params p = parse_case(kWinklerCase, "winkler.toml", set);
  FsiControl control;
  control.make_fluid = [dt](const FluidParams&) { return std::make_unique<RigidMedium>(dt); };
  return simulate_fsi(p, nullptr, false, &control);
}

} // namespace

TEST_SUITE("coupled_system" * piezoflag::testing::unit) {
  TEST_CASE("a fake fluid through the door: a cantilever on the feedback's Winkler foundation") {
    // lambda_1 of a clamped-free beam: the first root of cos(l) cosh(l) = -1.
    const double lambda1 = 1.8751040687119611, K = 0.25, a = 5.0, m = 1.0;
    const double omega1 = std::sqrt(m * (K * std::pow(lambda1, 4) + a));
    struct Variant {
      const char* what;
      std::vector<std::string> set;
      double dt, tol;
    };
    // The lagged force is one fluid step late: a phase error O(omega dt) per step that
    // shifts the frequency by O(dt^2) but pumps energy at a rate ~ a dt m* / 2 (5e-3 here,
    // below the dashpot's 2.5e-2); the iterated step has neither. Fixed steps of 1e-3
    // (first order) are within 0.2% of the frequency.
    const std::vector<Variant> variants{
        {"ida, lagged", {}, 0.002, 0.005},
        {"ida, iterated", {"coupling.max_iterations=20", "coupling.iteration_tol=1e-6"}, 0.01,
         0.005},
        {"fixed_step, lagged", {"solver.method=\"fixed_step\"", "solver.dt=1e-3"}, 0.002, 0.005},
    };
    for (const Variant& v : variants) {
      CAPTURE(std::string(v.what));
      const FsiOutput out = run_in_rigid_medium(v.set, v.dt);
      REQUIRE(out.status == "complete");
      CHECK(out.cost.fluid_steps == std::lround(12.0 / v.dt));
      const double w = tip_omega(out);
      INFO("omega " << w << " against " << omega1);
      CHECK(std::abs(w / omega1 - 1) < v.tol);
      // The spring holds the mean: the tip oscillates about its start, decaying.
      const auto y = out.series("tip_y");
      const double y0 = y.front();
      double late = 0;
      for (std::size_t k = y.size() * 3 / 4; k < y.size(); ++k)
        late = std::max(late, std::abs(y[k]));
      CHECK(late < 1.05 * std::abs(y0));
      // Momentum: the force the flag reports is minus what the fluid received.
      CHECK(std::abs(out.series("fy").back() + out.flow->force_integral()[1]) <
            1e-12 * (1 + std::abs(out.series("fy").back())));
    }
  }

  TEST_CASE("run.until = settled stops a heaved flag once its cycles repeat, at its state") {
    // The cantilever on the Winkler foundation (omega_1 = 2.84, dashpot -0.5: its free
    // motion decays at 0.25 per time unit), heaved at omega 2: the forced cycle is reached
    // to 0.5% in ln(200) / 0.25 ~ 21 time units. The run is capped at 200.
    const std::vector<std::string> set{"run.t_end=200", "coupling.feedback_b=-0.5",
                                       "flag.heave.amplitude=0.1", "flag.heave.omega=2",
                                       "run.until=\"settled\"", "coupling.checkpoint_dt=5"};
    const Params p = parse_case(kWinklerCase, "winkler.toml", set);
    std::vector<double> checkpoint_times;
    FsiSink sink;
    sink.on_checkpoint = [&](const Checkpoint& c) { checkpoint_times.push_back(c.t); };
    FsiControl control;
    control.make_fluid = [](const FluidParams&) { return std::make_unique<RigidMedium>(0.01); };
    const FsiOutput out = simulate_fsi(p, &sink, false, &control);
    REQUIRE(out.status == "complete");
    REQUIRE(out.settle.has_value());
    INFO(out.settle->reason);
    CHECK(out.settle->settled);
    CHECK(out.settle->state == "periodic");
    const double t_stop = out.series("t").back();
    // Stopped well before the cap: the record must hold 3 + 3 cycles (19 time units) after
    // the 30 the test needs at least, and the transient's 21.
    CHECK(t_stop < 80);
    CHECK(t_stop > 30);
    // The windows' frequency is the heave's (a forced linear response).
    CHECK(std::abs(out.settle->later.omega / 2.0 - 1) < 1e-3);
    // A checkpoint at the stop, from which a neighbour can branch.
    REQUIRE_FALSE(checkpoint_times.empty());
    CHECK(checkpoint_times.back() == doctest::Approx(t_stop));
    // The same case run to t = 100: its last cycles agree with the stop's within the
    // test's tolerance.
    const Params longer =
        parse_case(kWinklerCase, "winkler.toml",
                   {"run.t_end=100", "coupling.feedback_b=-0.5", "flag.heave.amplitude=0.1",
                    "flag.heave.omega=2"});
    FsiControl c2;
    c2.make_fluid = control.make_fluid;
    const FsiOutput full = simulate_fsi(longer, nullptr, false, &c2);
    CHECK_FALSE(full.settle.has_value()); // judged by the summary, not stopped on
    const nlohmann::json j = summarize_fsi(longer, full);
    REQUIRE(j.contains("settle"));
    CHECK(j["settle"]["verdict"] == "settled");
    CHECK(j["settle"]["stopped_early"] == false);
    const double p2p_long = j["settle"]["later"]["tip_amplitude_p2p"].get<double>();
    CHECK(std::abs(out.settle->later.p2p / p2p_long - 1) < 0.005);
    const nlohmann::json js = summarize_fsi(p, out);
    CHECK(js["settle"]["stopped_early"] == true);
    CHECK(js["settling"] == "settled");
  }

  TEST_CASE("save and restore continue a run identically, with any fluid") {
    const Params p = parse_case(kWinklerCase, "winkler.toml", {"run.t_end=1.0"});
    CoupledSystem a(p, std::make_unique<RigidMedium>(0.01));
    for (int k = 0; k < 50; ++k)
      a.step();
    const Checkpoint c = a.save();
    CoupledSystem b(p, std::make_unique<RigidMedium>(0.01));
    b.restore(c);
    for (int k = 0; k < 50; ++k)
      a.step(), b.step();
    CHECK(a.row() == b.row());
    CHECK(a.time() == doctest::Approx(1.0));
  }
}

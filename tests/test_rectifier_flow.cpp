// A diode bridge on the inverted piezoelectric flag in a flow (issue 13, "In the flow"):
// the coupled driver advances the structure's IDA one fluid step at a time, and a bridge
// that switches inside a step stops IDA at the root, restarts it consistently and goes on
// to the step's end (structure/ida_integrator.cpp). The force iteration's passes and the
// checkpoints restart the structure at an earlier state: the bridges' modes go with it
// (src/coupling/coupled_system.cpp). docs/circuits.md has the model.
#include <doctest/doctest.h>

#include "test_helpers.hpp"
#include "test_scenes.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "config.hpp"
#include "config/run_budget.hpp"
#include "drivers/fsi_driver.hpp"
#include "drivers/run_case.hpp"

using namespace piezoflag;
using piezoflag::testing::read_text;
using piezoflag::testing::TempDir;

namespace {

/// The section 4 flag (K* = 0.25, Re 200) on the coarse grid of the coupled tests
/// (test_fsi.cpp: h = 0.02 near the flag, N = 80), bent by 0.1 at the start so that it
/// moves at once; one segment electrode on the downstream half [0.5, 1] (at the clamp)
/// with the paper's alpha = 0.9. (At h = 0.04 and N = 40 the coupling diverges within
/// t = 1 with any feedback gain tried.)
const std::string kCase = std::string(piezoflag::testing::kFlagH002Run) +
                          "[[electrode]]\nspan = [0.5, 1.0]\nkind = \"segment\"\nalpha = 0.9\n" +
                          piezoflag::testing::kFlowH002;

FsiOutput run(const std::vector<std::string>& set) {
  FsiOutput o = simulate_fsi(parse_case(kCase, "case.toml", set));
  INFO(o.reason);
  REQUIRE(o.status == "complete");
  return o;
}

/// max_k |e_mech + e_elec + w_r - w_in - e0| over the run (no damping here): the structure's
/// balance, every bridge term included (w_r: the DC load and the diodes; e_elec: the
/// electrode's and the storage capacitor's energy).
double balance_defect(const FsiOutput& o) {
  const auto em = o.series("e_mech"), ee = o.series("e_elec"), win = o.series("w_in"),
             wr = o.series("w_r");
  double worst = 0;
  for (std::size_t k = 0; k < em.size(); ++k)
    worst = std::max(worst, std::abs(em[k] + ee[k] + wr[k] - em.front() - ee.front() - win[k]));
  return worst;
}

double max_abs(const std::vector<double>& v) {
  double m = 0;
  for (double x : v)
    m = std::max(m, std::abs(x));
  return m;
}

} // namespace

TEST_SUITE("rectifier_flow" * piezoflag::testing::validation) {
  TEST_CASE("a bridge whose storage capacitor is negligible is its DC load as a resistor") {
    // With C_s = gamma C_e, gamma -> 0, a conducting bridge holds |V| = V_dc and its
    // current is V_dc / R_L + O(gamma): the electrode sees R_L, as the RC circuit of
    // beta = load_beta does; the bridge turns over where V crosses 0 (the diode current
    // V_dc/R_L reaches 0 there) and C_s empties within gamma load_beta. So the two runs
    // differ by O(gamma) in the circuit (1e-3 here) and by the solvers' tolerance
    // (coupling.rtol = 1e-4, on different steps; measured 2e-4 in the tip, 1.3e-4 in w_r),
    // below the 0.5% bounds below, which an electrode left open for part of the time
    // (modes lost, a bridge stuck) would break: the open electrode's stiffening is
    // alpha^2 / (1 + alpha^2) = 45% of K*.
    const FsiOutput rc = run({"electrode.0.beta=0.3"});
    const FsiOutput br = run({"electrode.0.load=\"rectifier\"", "electrode.0.storage=1e-3",
                              "electrode.0.load_beta=0.3"});
    const auto tip_rc = rc.series("tip_y"), tip_br = br.series("tip_y");
    REQUIRE(tip_rc.size() == tip_br.size());
    double dtip = 0;
    for (std::size_t k = 0; k < tip_rc.size(); ++k)
      dtip = std::max(dtip, std::abs(tip_br[k] - tip_rc[k]));
    const double wr_rc = rc.series("w_r").back(), wr_br = br.series("w_r").back();
    const double v_rc = max_abs(rc.series("e1_v")), v_br = max_abs(br.series("e1_v"));
    MESSAGE("tip " << tip_rc.back() << " vs " << tip_br.back() << " (max diff " << dtip
                   << "), w_r " << wr_rc << " vs " << wr_br << ", max |V| " << v_rc << " vs "
                   << v_br << ", events " << br.flag_stats.events << ", steps "
                   << br.flag_stats.steps << " vs " << rc.flag_stats.steps);
    CHECK(br.flag_stats.events >= 1); // it started blocking and had to switch
    CHECK(wr_rc > 0);
    CHECK(dtip < 0.005 * max_abs(tip_rc));
    CHECK(wr_br == doctest::Approx(wr_rc).epsilon(0.005));
    CHECK(v_br == doctest::Approx(v_rc).epsilon(0.005));
  }

  TEST_CASE("a charging storage capacitor: the balance across switchings, lagged and iterated") {
    // C_s = 5 C_e: V_dc climbs over the run and the bridge conducts only near the peaks
    // of |V|. The balance's defect is the integrator's (coupling.rtol 1e-4), which the RC
    // run of the same scene shows too: the bridge must add nothing to it. The bridge's own
    // terms, the energy stored in C_s and the load's work, are ~50x that defect here: one
    // left out would show. (A tighter coupling.rtol only cost time: 1e-8 took minutes and
    // the lagged coupling diverged.) The iterated coupling restarts the structure at the
    // step's start for each pass: in the modes of that start, or a pass would begin
    // conducting at a V that is not +-V_dc.
    const double d_rc = balance_defect(run({"electrode.0.beta=2.0"}));
    for (const char* iterations : {"coupling.max_iterations=1", "coupling.max_iterations=30"}) {
      const FsiOutput o = run({"electrode.0.load=\"rectifier\"", "electrode.0.storage=5",
                               "electrode.0.load_beta=2.0", iterations});
      const auto vdc = o.series("e1_vdc"), v = o.series("e1_v"), pdc = o.series("e1_pdc");
      const auto estore = o.series("e1_estore"), wr = o.series("w_r");
      const double d = balance_defect(o);
      // Ideal diodes without a drop clamp the electrode: |V| <= V_dc at every instant (the
      // bridge conducts when |V| reaches V_dc), to the root-finding's tolerance; C_s only
      // charges through them, so V_dc >= 0; P_dc = V_dc^2 / R_L (R_L = load_beta / l).
      double excess = 0;
      for (std::size_t k = 0; k < v.size(); ++k) {
        excess = std::max(excess, std::abs(v[k]) - vdc[k]);
        CHECK(vdc[k] >= 0.0);
        CHECK(pdc[k] == doctest::Approx(vdc[k] * vdc[k] * 0.5 / 2.0).epsilon(1e-9));
      }
      MESSAGE(std::string(iterations) << ": events " << o.flag_stats.events << ", V_dc " << vdc.back()
                         << ", max |V| - V_dc " << excess << ", w_r " << wr.back()
                         << ", stored " << estore.back() << ", defect " << d << " (RC "
                         << d_rc << ")"
                         << ", passes per step " << double(o.cost.passes) / o.cost.fluid_steps
                         << ", steps " << o.flag_stats.steps);
      CHECK(o.flag_stats.events >= 4);
      CHECK(vdc.back() > 0.0);
      CHECK(excess < 1e-6 * max_abs(vdc));
      CHECK(wr.back() > 0);
      CHECK(d < 0.1 * (wr.back() + estore.back()));
      CHECK(d < 3 * d_rc);
    }
  }

  TEST_CASE("a run stopped at a checkpoint and restarted matches the uninterrupted one") {
    // The checkpoints fall while the bridge conducts (C_s = 0.2 C_e follows |V| closely):
    // a restart that lost the bridges' modes would begin blocking there.
    namespace fs = std::filesystem;
    const TempDir tmp("rectifier_flow_restart");
    const Params p = parse_case(kCase, "case.toml",
                                {"electrode.0.load=\"rectifier\"", "electrode.0.storage=0.2",
                                 "electrode.0.load_beta=0.3", "coupling.checkpoint_dt=0.25",
                                 "run.field_dt=0.2", "run.t_end=0.8"});
    {
      // The checkpoint the restart starts from is the first step at or past t = 0.5.
      const FsiOutput o = simulate_fsi(p);
      const auto t = o.series("t"), v = o.series("e1_v"), vdc = o.series("e1_vdc");
      std::size_t k = 0;
      while (k + 1 < t.size() && t[k] < 0.5 - 1e-12)
        ++k;
      INFO("t " << t[k] << ": V " << v[k] << ", V_dc " << vdc[k]);
      CHECK(std::abs(v[k]) == doctest::Approx(vdc[k]).epsilon(1e-9)); // conducting there
    }
    CHECK(run_fsi_case(p, tmp.path / "a", false) == 0);
    CHECK(run_fsi_case(p, tmp.path / "b", false, 0.4) == 3);
    CHECK(restart_case(tmp.path / "b", false) == 0);
    const std::string a = read_text(tmp.path / "a" / "timeseries.csv"),
                      b = read_text(tmp.path / "b" / "timeseries.csv");
    CHECK(a.find("e1_vdc") != std::string::npos);
    CHECK(a.size() > 1000);
    CHECK(a == b);
  }

  TEST_CASE("SSHI and SECE in the flow: the balance across their jumps, and a restart that matches") {
    // The same scene with the synchronized-switch interfaces (docs/circuits.md): their
    // voltage jumps inside a fluid step (an inversion, an extraction) at IDA roots; a run
    // stopped at a checkpoint and restarted repeats the uninterrupted one byte for byte.
    namespace fs = std::filesystem;
    // The coupling's own defect, the RC run of the same scene: the interfaces add none.
    const double rc_defect =
        balance_defect(run({"electrode.0.beta=0.3", "coupling.checkpoint_dt=0.25",
                            "run.field_dt=0.2", "run.t_end=0.8"}));
    for (const char* load : {"sshi", "sece"}) {
      const TempDir tmp(std::string("switched_flow_") + load);
      const Params p = parse_case(kCase, "case.toml",
                                  {std::string("electrode.0.load=\"") + load + "\"",
                                   "electrode.0.storage=0.5", "electrode.0.load_beta=0.3",
                                   "electrode.0.inversion=0.7", "coupling.checkpoint_dt=0.25",
                                   "run.field_dt=0.2", "run.t_end=0.8"});
      const FsiOutput o = simulate_fsi(p);
      INFO(std::string(load) << ": " << o.reason);
      REQUIRE(o.status == "complete");
      // The storage has charged, and the balance's defect is the coupling's, no more.
      const auto vdc = o.series("e1_vdc"), wr = o.series("w_r");
      CHECK(vdc.back() > 0.0);
      CHECK(wr.back() > 0.0);
      CHECK(balance_defect(o) < 3 * rc_defect);
      CHECK(run_fsi_case(p, tmp.path / "a", false) == 0);
      CHECK(run_fsi_case(p, tmp.path / "b", false, 0.4) == 3);
      CHECK(restart_case(tmp.path / "b", false) == 0);
      const std::string a = read_text(tmp.path / "a" / "timeseries.csv"),
                        b = read_text(tmp.path / "b" / "timeseries.csv");
      CHECK(a.size() > 1000);
      CHECK(a == b);
    }
  }

  TEST_CASE("a restart at a checkpoint taken mid-inversion matches the uninterrupted run") {
    // A resolved SSHI switch (switching_time = 0.2: long, so that a checkpoint falls
    // inside an inversion) holds the loop's current as a state and its mode (+-2) as the
    // bridges' do: a restart that lost either would end the inversion at once.
    // Series SSHI (its loop through the bridge into C_s = 2 C_e, closed for about 0.16)
    // likewise, with a hold-off of 0.05 (its clock restarts with it; measured: closed at 0.01, open
    // at 0.02, held off to 0.06, closed again at 0.072 to the end).
    for (const char* load : {"sshi", "series_sshi"}) {
    INFO(std::string(load));
    const bool series = load == std::string("series_sshi");
    const TempDir tmp(std::string("switched_flow_mid_inversion_") + load);
    std::vector<std::string> set = {std::string("electrode.0.load=\"") + load + "\"",
                                    std::string("electrode.0.storage=") + (series ? "2" : "0.5"),
                                    std::string("electrode.0.hold_off=") + (series ? "0.05" : "0"),
                                    "electrode.0.load_beta=0.3", "electrode.0.inversion=0.7",
                                    "electrode.0.switching_time=0.2", "run.field_dt=0.2",
                                    "run.t_end=0.8"};
    const FsiOutput o = run(set);
    const auto t = o.series("t"), isw = o.series("e1_isw");
    // The first inversion that lasts 0.1 (at the start the flag's own motion ends the
    // tiny first ones early, or carries V past the opposite rail).
    auto closed_for = [&](std::size_t k, double span) {
      for (std::size_t i = k; i < t.size() && t[i] < t[k] + span; ++i)
        if (isw[i] == 0.0) return false;
      return true;
    };
    std::size_t k = 0;
    while (k < t.size() && !(isw[k] != 0.0 && closed_for(k, 0.1)))
      ++k;
    REQUIRE(k < t.size());
    const double t_closed = t[k];
    MESSAGE("an inversion from t = " << t_closed);
    REQUIRE(t_closed + 0.2 < 0.8);
    // Checkpoints every 0.05: the one the stop takes is the first at or after t_closed,
    // inside the inversion.
    set.push_back("coupling.checkpoint_dt=0.05");
    const Params p = parse_case(kCase, "case.toml", set);
    CHECK(run_fsi_case(p, tmp.path / "a", false) == 0);
    CHECK(run_fsi_case(p, tmp.path / "b", false, t_closed) == 3);
    CHECK(restart_case(tmp.path / "b", false) == 0);
    const std::string a = read_text(tmp.path / "a" / "timeseries.csv"),
                      b = read_text(tmp.path / "b" / "timeseries.csv");
    CHECK(a.find("e1_isw") != std::string::npos);
    CHECK(a.size() > 1000);
    CHECK(a == b);
    }
  }

  TEST_CASE("an instantaneous switch in a flow is warned about, a resolved one is not") {
    auto warned = [](const std::vector<std::string>& set) {
      for (const std::string& w : stability_warnings(parse_case(kCase, "case.toml", set)))
        if (w.find("electrode[0].switching_time") != std::string::npos) return true;
      return false;
    };
    CHECK(warned({"electrode.0.load=\"sshi\""}));
    CHECK(warned({"electrode.0.load=\"sece\""}));
    CHECK_FALSE(warned({"electrode.0.load=\"sshi\"", "electrode.0.switching_time=0.02"}));
    CHECK_FALSE(warned({"electrode.0.load=\"rectifier\""}));
  }
}

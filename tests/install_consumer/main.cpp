// A tiny outside user of the installed beam–circuit DAE: a clamped–free flag released from
// an arc with a resistive circuit, advanced a little with IDA. It must keep its
// length (the constraint) and its energy balance: e_mech + e_elec + w_r + w_damp - w_in
// stays at its initial value, the resistor takes energy out (w_r > 0).
// Built against piezoflag::structure alone, and with CONSUMER_PROVENANCE against the
// whole package, where it also prints the provenance line (piezoflag::provenance).
#include <piezoflag/structure/beam.hpp>
#include <piezoflag/structure/initial_shape.hpp>
#include <piezoflag/structure/integrator.hpp>

// The installed headers live under piezoflag/: a header of the consumer's own named like
// one of piezoflag's (beam.hpp) cannot be shadowed by it, nor shadow it.
#if __has_include(<beam.hpp>) || __has_include(<integrator.hpp>)
#error "piezoflag's headers are on the include path without their piezoflag/ prefix"
#endif

#include <cmath>
#include <cstdio>
#include <vector>

#ifdef CONSUMER_PROVENANCE
#include <piezoflag/util/provenance.hpp>
#endif

using namespace piezoflag;

int main() {
  FlagParams flag;
  flag.n_segments = 20;
  flag.stiffness = 0.5;
  flag.initial.shape = ShapeKind::Arc;
  flag.initial.curvature = 0.5;
  CircuitParams circuit;
  circuit.alpha = 0.3;
  circuit.beta = 1.0;
  SolverParams solver;
  solver.rtol = 1e-8;
  solver.atol = 1e-11;
  const double t_end = 0.5;

  Beam beam(flag, circuit);
  std::vector<Vec2> X = initial_positions(beam, flag.initial), V(X.size(), Vec2(0.0, 0.0));
  std::vector<double> y, yp;
  beam.consistent_state(0.0, X, V, std::vector<double>(), std::vector<double>(), y, yp);
  auto integ = make_integrator(beam, solver, t_end);
  integ->initialize(0.0, y, yp);

  BeamKinematics kin;
  auto balance = [&](Sample& s) {
    beam.evaluate(integ->time(), integ->state().data(), kin);
    s = beam.diagnostics(kin, integ->state().data());
    return s.e_mech + s.e_elec + integ->w_r() + integ->w_damp() - integ->w_in();
  };
  Sample s0, s1;
  const double b0 = balance(s0);
  integ->advance_to(t_end);
  const double b1 = balance(s1);
  const double drift = std::abs(b1 - b0) / std::abs(b0);
#ifdef CONSUMER_PROVENANCE
  std::printf("%s\n", version_line().c_str());
#endif
  std::printf("t = %g, steps %ld, energy %.12g -> %.12g (drift %.2e), w_r %.3e, "
              "constraint %.2e\n",
              integ->time(), static_cast<long>(integ->stats().steps),
              b0, b1, drift, integ->w_r(), s1.constraint_err);
  const bool ok = integ->time() >= t_end && drift < 1e-4 && integ->w_r() > 0 &&
                  s1.constraint_err < 1e-6;
  std::printf("%s\n", ok ? "PASS" : "FAIL");
  return ok ? 0 : 1;
}

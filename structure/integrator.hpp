#pragma once
/// \file integrator.hpp
/// The structure's time integrators behind one interface, chosen by name
/// ([solver] method = "ida" | "fixed_step").

#include <memory>
#include <string>
#include <vector>

#include "beam.hpp"
#include "piezoflag/params.hpp"
#include "piezoflag/results.hpp"

namespace piezoflag {

class StructureIntegrator {
public:
  virtual ~StructureIntegrator() = default;
  /// Start at t0 from a consistent state (see Beam::consistent_state).
  virtual void initialize(double t0, const std::vector<double>& y0,
                          const std::vector<double>& yp0) = 0;
  /// Starts afresh at (t, y, y') with the cumulative works and step counts carried on (the
  /// history of a multistep method is dropped). The coupling restarts at a fluid step's
  /// start for each pass of its force iteration, and at every checkpoint, so that a run
  /// restarted from a checkpoint and one that passes it continue identically.
  virtual void restart(double t, const std::vector<double>& y, const std::vector<double>& yp,
                       double w_in, double w_r, double w_damp, const SolverStats& before) = 0;
  /// y' at time(), consistent with state() (what restart needs to continue from it).
  virtual std::vector<double> state_derivative() const = 0;
  /// Advance so that state() is the solution at exactly t (>= time()).
  /// Throws SolverError (with the time) if the integrator gives up.
  virtual void advance_to(double t) = 0;
  /// Make every advance_to stop at its target instead of stepping past it and
  /// interpolating back: needed when the load changes between calls (the fluid coupling),
  /// since a step past the target would see a load that is not yet known.
  virtual void set_stop_at_targets(bool on) = 0;
  virtual double time() const = 0;
  /// DAE vector (Beam layout) at time().
  virtual const std::vector<double>& state() const = 0;
  /// Cumulative work on the beam by the held ends and loads, and resistor dissipation.
  virtual double w_in() const = 0;
  virtual double w_r() const = 0;
  /// Cumulative internal damping dissipation (0 without flag.damping).
  virtual double w_damp() const = 0;
  virtual SolverStats stats() const = 0;
  virtual std::string name() const = 0;
};

/// Factory keyed by SolverParams::method.
std::unique_ptr<StructureIntegrator> make_integrator(const Beam& beam, const SolverParams& p,
                                                     double t_stop);

} // namespace piezoflag

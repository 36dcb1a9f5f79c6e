#include "navier_stokes.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "piezoflag/errors.hpp"

namespace piezoflag::fluid {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

bool is_periodic(BoundaryKind k) { return k == BoundaryKind::Periodic; }

/// End condition of the tangential velocity at a side.
EndKind tangential_end(BoundaryKind k) {
  switch (k) {
  case BoundaryKind::FreeSlip: return EndKind::Neumann;
  case BoundaryKind::Periodic: return EndKind::Periodic;
  default: return EndKind::Dirichlet; // no_slip, inflow (v = 0), outflow (convected value)
  }
}
EndKind pressure_end(BoundaryKind k) {
  return is_periodic(k) ? EndKind::Periodic : EndKind::Neumann;
}

} // namespace

NavierStokes::NavierStokes(const NavierStokesParams& p)
    : p_(p), x_(build_axis(p.x, p.max_stretch, is_periodic(p.boundary.left), "fluid.x")),
      y_(build_axis(p.y, p.max_stretch, is_periodic(p.boundary.bottom), "fluid.y")), nx_(x_.n),
      ny_(y_.n) {
  check_boundaries();
  tabulate_metrics();
  iu0_ = x_.periodic ? 0 : 1;
  jv0_ = y_.periodic ? 0 : 1;
  nux_ = nx_ - iu0_, nuy_ = ny_;
  nvx_ = nx_, nvy_ = ny_ - jv0_;
  u_ = Field(-1, nx_ + 1, -1, ny_);
  v_ = Field(-1, nx_, -1, ny_ + 1);
  p_field_ = Field(-1, nx_, -1, ny_);
  phi_ = Field(-1, nx_, -1, ny_);
  hu_ = hu_old_ = fx_ = u_;
  hv_ = hv_old_ = fy_ = v_;
  rhs_u_.resize(static_cast<std::size_t>(nux_) * nuy_);
  rhs_v_.resize(static_cast<std::size_t>(nvx_) * nvy_);
  rhs_p_.resize(static_cast<std::size_t>(nx_) * ny_);
  init_boundary_values();
  set_initial_field();
  apply_boundaries(bnd_);
  const double rate = std::max(max_rate(), boundary_speed() / std::min(x_.h, y_.h));
  dt_ = p_.dt > 0 ? p_.dt : p_.cfl / rate;
  build_solvers();
}

void NavierStokes::check_boundaries() const {
  const auto& b = p_.boundary;
  if (is_periodic(b.left) != is_periodic(b.right) || is_periodic(b.bottom) != is_periodic(b.top))
    throw InputError("fluid.boundary: periodic must be set on both opposite sides or neither");
  for (auto [k, name] : {std::pair{b.bottom, "bottom"}, std::pair{b.top, "top"}})
    if (k == BoundaryKind::Inflow || k == BoundaryKind::Outflow)
      throw InputError(fmt::format("fluid.boundary.{} = \"{}\" is not allowed: inflow and outflow "
                                   "are for the left and right sides",
                                   name, to_string(k)));
  const bool in = b.left == BoundaryKind::Inflow || b.right == BoundaryKind::Inflow;
  const bool out = b.left == BoundaryKind::Outflow || b.right == BoundaryKind::Outflow;
  if (in && !out)
    throw InputError("fluid.boundary: an inflow side needs an outflow side (left or right) for "
                     "the mass to leave");
}

/// Widths and centre gaps with one ghost each side: the mirror image of the end cell at
/// a wall, the opposite end across a periodic seam.
void NavierStokes::tabulate_metrics() {
  const auto widths = [](const Axis& a) {
    std::vector<double> w(a.n + 2);
    for (int i = -1; i <= a.n; ++i) {
      const int k = i < 0 ? (a.periodic ? a.n - 1 : 0) : i >= a.n ? (a.periodic ? 0 : a.n - 1) : i;
      w[i + 1] = a.dx[k];
    }
    return w;
  };
  const auto gaps = [](const Axis& a) {
    std::vector<double> g(a.n + 2);
    for (int i = -1; i <= a.n; ++i)
      g[i + 1] = a.centre_gap(i);
    return g;
  };
  dxg_ = widths(x_), dyg_ = widths(y_), gx_ = gaps(x_), gy_ = gaps(y_);
  const auto reciprocal = [](std::vector<double> v) {
    for (double& x : v) x = 1.0 / x;
    return v;
  };
  // Interpolation weight to the face between centres c and c + 1, and the reciprocal
  // control width of face c (between centres c - 1 and c).
  const auto weights = [](const std::vector<double>& w, const std::vector<double>& g) {
    std::vector<double> r(w.size());
    for (std::size_t k = 0; k < w.size(); ++k) r[k] = 0.5 * w[k] / g[k];
    return r;
  };
  const auto face_widths = [](const std::vector<double>& w) {
    std::vector<double> r(w.size(), 0.0);
    for (std::size_t k = 1; k < w.size(); ++k) r[k] = 1.0 / (0.5 * (w[k - 1] + w[k]));
    return r;
  };
  idxg_ = reciprocal(dxg_), idyg_ = reciprocal(dyg_);
  igx_ = reciprocal(gx_), igy_ = reciprocal(gy_);
  wx_ = weights(dxg_, gx_), wy_ = weights(dyg_, gy_);
  iwfx_ = face_widths(dxg_), iwfy_ = face_widths(dyg_);
}

double NavierStokes::boundary_speed() const {
  const auto& b = p_.boundary;
  double s = 0;
  if (b.left == BoundaryKind::Inflow || b.right == BoundaryKind::Inflow) s = p_.inflow_speed;
  for (double w : {b.left_speed, b.right_speed, b.bottom_speed, b.top_speed})
    s = std::max(s, std::abs(w));
  return s > 0 ? s : 1.0;
}

// ------------------------------------------------------------------ boundaries

void NavierStokes::init_boundary_values() {
  const auto& b = p_.boundary;
  BoundaryValues& v = bnd_;
  const double u_in = p_.inflow_speed;
  const auto normal_x = [&](BoundaryKind k) {
    return std::vector<double>(ny_, k == BoundaryKind::Inflow || k == BoundaryKind::Outflow ? u_in
                                                                                            : 0.0);
  };
  v.u_left = normal_x(b.left), v.u_right = normal_x(b.right);
  v.v_bottom.assign(nx_, 0.0), v.v_top.assign(nx_, 0.0);
  const auto tangent = [](BoundaryKind k, double speed, int n) {
    return std::vector<double>(n, k == BoundaryKind::NoSlip ? speed : 0.0);
  };
  v.v_left = tangent(b.left, b.left_speed, ny_ + 1);
  v.v_right = tangent(b.right, b.right_speed, ny_ + 1);
  v.u_bottom = tangent(b.bottom, b.bottom_speed, nx_ + 1);
  v.u_top = tangent(b.top, b.top_speed, nx_ + 1);
}

void NavierStokes::apply_boundaries(const BoundaryValues& b) {
  if (!x_.periodic)
    for (int j = 0; j < ny_; ++j)
      u_(0, j) = b.u_left[j], u_(nx_, j) = b.u_right[j];
  if (!y_.periodic)
    for (int i = 0; i < nx_; ++i)
      v_(i, 0) = b.v_bottom[i], v_(i, ny_) = b.v_top[i];
  bnd_ = b;
  fill_ghosts();
}

void NavierStokes::fill_ghosts() {
  const auto& k = p_.boundary;
  // u: x-direction (normal) wraps or is given; y-direction (tangential) by mirror ghosts.
  for (int j = 0; j < ny_; ++j) {
    if (x_.periodic) {
      u_(-1, j) = u_(nx_ - 1, j), u_(nx_, j) = u_(0, j), u_(nx_ + 1, j) = u_(1, j);
    } else {
      u_(-1, j) = u_(0, j), u_(nx_ + 1, j) = u_(nx_, j);
    }
  }
  for (int i = -1; i <= nx_ + 1; ++i) {
    const int ib = std::clamp(i, 0, nx_);
    if (y_.periodic) {
      u_(i, -1) = u_(i, ny_ - 1), u_(i, ny_) = u_(i, 0);
      continue;
    }
    u_(i, -1) = k.bottom == BoundaryKind::FreeSlip ? u_(i, 0) : 2 * bnd_.u_bottom[ib] - u_(i, 0);
    u_(i, ny_) =
        k.top == BoundaryKind::FreeSlip ? u_(i, ny_ - 1) : 2 * bnd_.u_top[ib] - u_(i, ny_ - 1);
  }
  // v: y-direction (normal) wraps or is given; x-direction (tangential) by mirror ghosts.
  for (int i = 0; i < nx_; ++i) {
    if (y_.periodic) {
      v_(i, -1) = v_(i, ny_ - 1), v_(i, ny_) = v_(i, 0), v_(i, ny_ + 1) = v_(i, 1);
    } else {
      v_(i, -1) = v_(i, 0), v_(i, ny_ + 1) = v_(i, ny_);
    }
  }
  for (int j = -1; j <= ny_ + 1; ++j) {
    const int jb = std::clamp(j, 0, ny_);
    if (x_.periodic) {
      v_(-1, j) = v_(nx_ - 1, j), v_(nx_, j) = v_(0, j);
      continue;
    }
    v_(-1, j) = k.left == BoundaryKind::FreeSlip ? v_(0, j) : 2 * bnd_.v_left[jb] - v_(0, j);
    v_(nx_, j) =
        k.right == BoundaryKind::FreeSlip ? v_(nx_ - 1, j) : 2 * bnd_.v_right[jb] - v_(nx_ - 1, j);
  }
}

/// Convective outflow d(u, v)/dt + U_c d(u, v)/dn = 0, explicit upwind over one step.
BoundaryValues NavierStokes::advance_boundaries(double dt) const {
  BoundaryValues b = bnd_;
  const auto& k = p_.boundary;
  const double uc = p_.inflow_speed;
  if (k.right == BoundaryKind::Outflow) {
    const double cu = uc * dt / x_.dx[nx_ - 1], cv = uc * dt / (0.5 * x_.dx[nx_ - 1]);
    for (int j = 0; j < ny_; ++j)
      b.u_right[j] -= cu * (bnd_.u_right[j] - u_(nx_ - 1, j));
    for (int j = 1; j < ny_; ++j)
      b.v_right[j] -= cv * (bnd_.v_right[j] - v_(nx_ - 1, j));
  }
  if (k.left == BoundaryKind::Outflow) {
    const double cu = uc * dt / x_.dx[0], cv = uc * dt / (0.5 * x_.dx[0]);
    for (int j = 0; j < ny_; ++j)
      b.u_left[j] -= cu * (bnd_.u_left[j] - u_(1, j));
    for (int j = 1; j < ny_; ++j)
      b.v_left[j] -= cv * (bnd_.v_left[j] - v_(0, j));
  }
  balance_outflow(b);
  return b;
}

/// Shifts the outflow normal velocity uniformly so that the boundary fluxes sum to zero,
/// which the pressure Poisson problem (Neumann everywhere) needs to be solvable.
void NavierStokes::balance_outflow(BoundaryValues& b) const {
  const auto& k = p_.boundary;
  if (k.left != BoundaryKind::Outflow && k.right != BoundaryKind::Outflow) return;
  double inward = 0, out_length = 0;
  for (int j = 0; j < ny_; ++j)
    inward += (b.u_left[j] - b.u_right[j]) * y_.dx[j];
  for (int i = 0; i < nx_; ++i)
    inward += (b.v_bottom[i] - b.v_top[i]) * x_.dx[i];
  if (k.right == BoundaryKind::Outflow) out_length += y_.length();
  if (k.left == BoundaryKind::Outflow) out_length += y_.length();
  const double shift = inward / out_length;
  if (k.right == BoundaryKind::Outflow)
    for (double& u : b.u_right)
      u += shift;
  if (k.left == BoundaryKind::Outflow)
    for (double& u : b.u_left)
      u -= shift;
}

// ------------------------------------------------------------------ initial state

void NavierStokes::set_initial_field() {
  u_.fill(0), v_.fill(0), p_field_.fill(0);
  if (p_.initial == FluidInit::Uniform) {
    for (int j = 0; j < ny_; ++j)
      for (int i = 0; i <= nx_; ++i)
        u_(i, j) = p_.inflow_speed;
  } else if (p_.initial == FluidInit::TaylorGreen) {
    // u = sin x cos y, v = -cos x sin y, p = (cos 2x + cos 2y) / 4: exactly divergence-free
    // on the MAC grid too.
    for (int j = 0; j < ny_; ++j)
      for (int i = 0; i <= nx_; ++i)
        u_(i, j) = std::sin(x_.xf[i]) * std::cos(y_.xc[j]);
    for (int j = 0; j <= ny_; ++j)
      for (int i = 0; i < nx_; ++i)
        v_(i, j) = -std::cos(x_.xc[i]) * std::sin(y_.xf[j]);
    for (int j = 0; j < ny_; ++j)
      for (int i = 0; i < nx_; ++i)
        p_field_(i, j) = 0.25 * (std::cos(2 * x_.xc[i]) + std::cos(2 * y_.xc[j]));
  }
  fill_cell_ghosts(p_field_);
}

void NavierStokes::set_velocity(const std::function<std::array<double, 2>(double, double)>& f) {
  for (int j = 0; j < ny_; ++j)
    for (int i = 0; i <= nx_; ++i)
      u_(i, j) = f(x_.xf[i], y_.xc[j])[0];
  for (int j = 0; j <= ny_; ++j)
    for (int i = 0; i < nx_; ++i)
      v_(i, j) = f(x_.xc[i], y_.xf[j])[1];
  apply_boundaries(bnd_);
}

void NavierStokes::build_solvers() {
  const auto& b = p_.boundary;
  ux_ = face_operator(x_);
  uy_ = centre_operator(y_, tangential_end(b.bottom), tangential_end(b.top));
  vx_ = centre_operator(x_, tangential_end(b.left), tangential_end(b.right));
  vy_ = face_operator(y_);
  px_ = centre_operator(x_, pressure_end(b.left), pressure_end(b.right));
  py_ = centre_operator(y_, pressure_end(b.bottom), pressure_end(b.top));
  const double a = dt_ / (2 * p_.re);
  solve_u_ = make_separable_solver(p_.linear_solver, ux_, uy_, 1.0, a);
  solve_v_ = make_separable_solver(p_.linear_solver, vx_, vy_, 1.0, a);
  const FluidSolverKind pk =
      p_.linear_solver == FluidSolverKind::Factored ? FluidSolverKind::Fdm : p_.linear_solver;
  solve_p_ = make_separable_solver(pk, px_, py_, 0.0, 1.0);
  dt_factored_ = dt_;
}

// ------------------------------------------------------------------ the step

// The loops below multiply by tabulated reciprocals and weights (metric tables, one per
// direction): divisions in the innermost loops cost more than the rest of the stencil.

void NavierStokes::convection(Field& hu, Field& hv) const {
  const int nx = nx_, ny = ny_;
#pragma omp parallel for schedule(static)
  for (int j = 0; j < ny; ++j) {
    const double wn = wy(j), ws = wy(j - 1), idy = idy_at(j);
    for (int i = iu0_; i < nx; ++i) {
      const double ue = 0.5 * (u_(i, j) + u_(i + 1, j)), uw = 0.5 * (u_(i - 1, j) + u_(i, j));
      const double wx = wx_at(i - 1);
      const double un = u_(i, j) + (u_(i, j + 1) - u_(i, j)) * wn;
      const double us = u_(i, j - 1) + (u_(i, j) - u_(i, j - 1)) * ws;
      const double vn = v_(i - 1, j + 1) + (v_(i, j + 1) - v_(i - 1, j + 1)) * wx;
      const double vs = v_(i - 1, j) + (v_(i, j) - v_(i - 1, j)) * wx;
      hu(i, j) = (ue * ue - uw * uw) * igx(i - 1) + (un * vn - us * vs) * idy;
    }
  }
#pragma omp parallel for schedule(static)
  for (int j = jv0_; j < ny; ++j) {
    const double ws = wy(j - 1), igs = igy(j - 1);
    for (int i = 0; i < nx; ++i) {
      const double vn = 0.5 * (v_(i, j) + v_(i, j + 1)), vs = 0.5 * (v_(i, j - 1) + v_(i, j));
      const double we = wx_at(i), ww = wx_at(i - 1);
      const double ve = v_(i, j) + (v_(i + 1, j) - v_(i, j)) * we;
      const double vw = v_(i - 1, j) + (v_(i, j) - v_(i - 1, j)) * ww;
      const double ue = u_(i + 1, j - 1) + (u_(i + 1, j) - u_(i + 1, j - 1)) * ws;
      const double uw = u_(i, j - 1) + (u_(i, j) - u_(i, j - 1)) * ws;
      hv(i, j) = (vn * vn - vs * vs) * igs + (ue * ve - uw * vw) * idx_at(i);
    }
  }
}

/// Right sides of the Helmholtz problems for the increments du, dv (packed unknowns).
void NavierStokes::explicit_rhs(double dt, double r_ab) {
  const double c_new = 1 + 0.5 * r_ab, c_old = -0.5 * r_ab, nu = 1.0 / p_.re;
  const double bfx = p_.body_force[0], bfy = p_.body_force[1];
#pragma omp parallel for schedule(static)
  for (int j = 0; j < ny_; ++j) {
    const double ign = igy(j), igs = igy(j - 1), idy = idy_at(j);
    for (int i = iu0_; i < nx_; ++i) {
      const double lap =
          ((u_(i + 1, j) - u_(i, j)) * idx_at(i) - (u_(i, j) - u_(i - 1, j)) * idx_at(i - 1)) *
              iwfx(i) +
          ((u_(i, j + 1) - u_(i, j)) * ign - (u_(i, j) - u_(i, j - 1)) * igs) * idy;
      const double gp = (p_field_(i, j) - p_field_(i - 1, j)) * igx(i - 1);
      const double h = c_new * hu_(i, j) + c_old * hu_old_(i, j);
      rhs_u_[(i - iu0_) + static_cast<std::size_t>(nux_) * j] =
          dt * (-h - gp + fx_(i, j) + bfx + nu * lap);
    }
  }
#pragma omp parallel for schedule(static)
  for (int j = jv0_; j < ny_; ++j) {
    const double idn = idy_at(j), ids = idy_at(j - 1), iwy = iwfy(j), igs = igy(j - 1);
    for (int i = 0; i < nx_; ++i) {
      const double lap =
          ((v_(i + 1, j) - v_(i, j)) * igx(i) - (v_(i, j) - v_(i - 1, j)) * igx(i - 1)) *
              idx_at(i) +
          ((v_(i, j + 1) - v_(i, j)) * idn - (v_(i, j) - v_(i, j - 1)) * ids) * iwy;
      const double gp = (p_field_(i, j) - p_field_(i, j - 1)) * igs;
      const double h = c_new * hv_(i, j) + c_old * hv_old_(i, j);
      rhs_v_[i + static_cast<std::size_t>(nvx_) * (j - jv0_)] =
          dt * (-h - gp + fy_(i, j) + bfy + nu * lap);
    }
  }
}

void NavierStokes::diffusion_solve() {
  solve_u_->solve(rhs_u_);
  solve_v_->solve(rhs_v_);
}

void NavierStokes::project(double dt) {
  // Divergence of u* (boundary faces hold the new boundary values).
#pragma omp parallel for schedule(static)
  for (int j = 0; j < ny_; ++j)
    for (int i = 0; i < nx_; ++i)
      rhs_p_[i + static_cast<std::size_t>(nx_) * j] =
          -((u_(i + 1, j) - u_(i, j)) / x_.dx[i] + (v_(i, j + 1) - v_(i, j)) / y_.dx[j]) / dt;
  std::vector<double>& div = div_;
  div = rhs_p_; // -div/dt, kept for the pressure update
  auto t0 = Clock::now();
  solve_p_->solve(rhs_p_);
  timings_.pressure += seconds_since(t0);
  for (int j = 0; j < ny_; ++j)
    for (int i = 0; i < nx_; ++i)
      phi_(i, j) = rhs_p_[i + static_cast<std::size_t>(nx_) * j];
  fill_cell_ghosts(phi_);
  const double a = dt / (2 * p_.re);
#pragma omp parallel for schedule(static)
  for (int j = 0; j < ny_; ++j) {
    for (int i = iu0_; i < nx_; ++i)
      u_(i, j) -= dt * (phi_(i, j) - phi_(i - 1, j)) / gx(i - 1);
    if (j >= jv0_)
      for (int i = 0; i < nx_; ++i)
        v_(i, j) -= dt * (phi_(i, j) - phi_(i, j - 1)) / gy(j - 1);
    // L phi = div u* / dt, so p += phi - a L phi needs no second Laplacian.
    for (int i = 0; i < nx_; ++i)
      p_field_(i, j) += phi_(i, j) + a * div[i + static_cast<std::size_t>(nx_) * j];
  }
  fill_cell_ghosts(p_field_);
}

/// Ghosts of a cell-centred field: wrapped at periodic seams, copied (zero normal
/// derivative, as for the pressure) elsewhere.
void NavierStokes::fill_cell_ghosts(Field& f) const {
  for (int j = 0; j < ny_; ++j) {
    f(-1, j) = x_.periodic ? f(nx_ - 1, j) : f(0, j);
    f(nx_, j) = x_.periodic ? f(0, j) : f(nx_ - 1, j);
  }
  for (int i = -1; i <= nx_; ++i) {
    f(i, -1) = y_.periodic ? f(i, ny_ - 1) : f(i, 0);
    f(i, ny_) = y_.periodic ? f(i, 0) : f(i, ny_ - 1);
  }
}

void NavierStokes::step() {
  governor_.begin_step();
  const auto step_start = Clock::now();
  double dt = dt_;
  if (limit_ > t_ && t_ + dt > limit_ - 1e-12 * std::max(1.0, limit_)) dt = limit_ - t_;
  limit_ = -1;
  if (std::abs(dt - dt_factored_) > 1e-14 * dt) {
    const double a = dt / (2 * p_.re);
    solve_u_->set_coefficients(1.0, a);
    solve_v_->set_coefficients(1.0, a);
    dt_factored_ = dt;
  }
  auto t0 = Clock::now();
  const double r_ab = steps_ == 0 ? 0.0 : dt / dt_prev_;
  apply_boundaries(bnd_);
  std::swap(hu_, hu_old_), std::swap(hv_, hv_old_);
  convection(hu_, hv_);
  if (steps_ == 0) hu_old_ = hu_, hv_old_ = hv_;
  const BoundaryValues old = bnd_;
  BoundaryValues next = advance_boundaries(dt);
  // Crank–Nicolson: the explicit half sees the boundary values averaged over the step.
  BoundaryValues mid = next;
  const auto average = [](std::vector<double>& m, const std::vector<double>& a) {
    for (std::size_t k = 0; k < m.size(); ++k)
      m[k] = 0.5 * (m[k] + a[k]);
  };
  average(mid.u_left, old.u_left), average(mid.u_right, old.u_right);
  average(mid.v_left, old.v_left), average(mid.v_right, old.v_right);
  apply_boundaries(mid);
  explicit_rhs(dt, r_ab);
  timings_.convection += seconds_since(t0);

  t0 = Clock::now();
  diffusion_solve();
  timings_.diffusion += seconds_since(t0);

  t0 = Clock::now();
  u_prev_.resize(rhs_u_.size()), v_prev_.resize(rhs_v_.size());
  for (int j = 0; j < nuy_; ++j)
    for (int i = iu0_; i < nx_; ++i) {
      const std::size_t k = (i - iu0_) + static_cast<std::size_t>(nux_) * j;
      u_prev_[k] = u_(i, j);
      u_(i, j) += rhs_u_[k];
    }
  for (int j = jv0_; j < ny_; ++j)
    for (int i = 0; i < nx_; ++i) {
      const std::size_t k = i + static_cast<std::size_t>(nvx_) * (j - jv0_);
      v_prev_[k] = v_(i, j);
      v_(i, j) += rhs_v_[k];
    }
  apply_boundaries(next);
  const double pressure_before = timings_.pressure;
  project(dt);
  apply_boundaries(next);
  t_ += dt;
  ++steps_;
  dt_prev_ = dt;
  update_diagnostics(dt);
  choose_next_dt();
  timings_.rest += seconds_since(t0) - (timings_.pressure - pressure_before);
  governor_.end_step(seconds_since(step_start));
}

double NavierStokes::max_rate(int* ci, int* cj) const {
  double worst = 0;
  int wi = 0, wj = 0;
  bool bad = false;
#pragma omp parallel
  {
    double w = 0;
    int li = 0, lj = 0;
    bool lbad = false;
#pragma omp for schedule(static) nowait
    for (int j = 0; j < ny_; ++j)
      for (int i = 0; i < nx_; ++i) {
        const double r = std::max(std::abs(u_(i, j)), std::abs(u_(i + 1, j))) / x_.dx[i] +
                         std::max(std::abs(v_(i, j)), std::abs(v_(i, j + 1))) / y_.dx[j];
        if (!(r <= w) && !lbad) { // NaN lands here and sticks
          w = r, li = i, lj = j;
          lbad = std::isnan(r);
        }
      }
#pragma omp critical
    if ((lbad && !bad) || (!bad && w > worst)) worst = w, wi = li, wj = lj, bad = lbad;
  }
  if (ci) *ci = wi;
  if (cj) *cj = wj;
  return bad ? std::numeric_limits<double>::quiet_NaN() : worst;
}

FlowDiagnostics NavierStokes::diagnostics() const {
  // Divergence and energy are computed when asked (at samples), not every step.
  FlowDiagnostics d = diag_;
  double div = 0, ke = 0;
  for (int j = 0; j < ny_; ++j)
    for (int i = 0; i < nx_; ++i) {
      const double dv = (u_(i + 1, j) - u_(i, j)) / x_.dx[i] + (v_(i, j + 1) - v_(i, j)) / y_.dx[j];
      div = std::max(div, std::abs(dv));
      const double uc = 0.5 * (u_(i, j) + u_(i + 1, j)), vc = 0.5 * (v_(i, j) + v_(i, j + 1));
      ke += 0.5 * (uc * uc + vc * vc) * x_.dx[i] * y_.dx[j];
    }
  d.max_divergence = div;
  d.kinetic_energy = ke;
  return d;
}

/// The step's change and CFL number; throws at once if the flow blew up.
void NavierStokes::update_diagnostics(double dt) {
  double change = 0;
#pragma omp parallel for schedule(static) reduction(max : change)
  for (int j = 0; j < nuy_; ++j)
    for (int i = iu0_; i < nx_; ++i)
      change = std::max(change, std::abs(u_(i, j) - u_prev_[(i - iu0_) + std::size_t(nux_) * j]));
#pragma omp parallel for schedule(static) reduction(max : change)
  for (int j = jv0_; j < ny_; ++j)
    for (int i = 0; i < nx_; ++i)
      change = std::max(change, std::abs(v_(i, j) - v_prev_[i + std::size_t(nvx_) * (j - jv0_)]));
  diag_.max_change = change / dt;
  int ci = 0, cj = 0;
  rate_ = max_rate(&ci, &cj);
  diag_.cfl = dt * rate_;
  check_blow_up(ci, cj);
}

void NavierStokes::check_blow_up(int i, int j) const {
  const double cfl = diag_.cfl;
  // AB2 convection is unstable well below CFL 2: beyond it the run has already failed.
  constexpr double kBlowUp = 2.0;
  if (std::isfinite(cfl) && cfl <= kBlowUp) return;
  throw SolverError(fmt::format("fluid blew up at t = {:.6g} (step {}): {} in cell ({}, {}) at "
                                "(x, y) = ({:.4g}, {:.4g}); the CFL bound is {} (fluid.cfl = {}{})",
                                t_, steps_,
                                std::isfinite(cfl) ? fmt::format("CFL number {:.3g}", cfl)
                                                   : std::string("a non-finite velocity"),
                                i, j, x_.xc[i], y_.xc[j], kBlowUp, p_.cfl,
                                p_.dt > 0 ? fmt::format(", fixed fluid.dt = {}", p_.dt) : ""),
                    t_);
}

void NavierStokes::choose_next_dt() {
  if (p_.dt > 0) {
    dt_ = p_.dt;
    return;
  }
  const double rate = std::max(rate_, 1e-12);
  const double cfl = dt_ * rate;
  // Keep dt while the CFL number stays in [cfl/2, cfl]: every change refactors the
  // Helmholtz solvers.
  if (cfl > p_.cfl)
    dt_ = 0.9 * p_.cfl / rate;
  else if (cfl < 0.5 * p_.cfl)
    dt_ = std::min(1.5 * dt_, 0.9 * p_.cfl / rate);
}

// ------------------------------------------------------------------ sampling

namespace {
/// Index k with pos[k] <= x <= pos[k+1] (clamped), and the weight of pos[k+1].
std::pair<int, double> bracket(const std::vector<double>& pos, double x) {
  auto it = std::upper_bound(pos.begin(), pos.end(), x);
  int k = static_cast<int>(it - pos.begin()) - 1;
  k = std::clamp(k, 0, static_cast<int>(pos.size()) - 2);
  const double w = (x - pos[k]) / (pos[k + 1] - pos[k]);
  return {k, std::clamp(w, 0.0, 1.0)};
}
} // namespace

std::array<double, 3> NavierStokes::probe(double x, double y) const {
  // Positions of each staggered family, ghosts included (mirror images at the ends).
  std::vector<double> xf(x_.xf), yf(y_.xf), xc(nx_ + 2), yc(ny_ + 2);
  xc[0] = x_.xf[0] - 0.5 * dxg(-1), xc[nx_ + 1] = x_.xf[nx_] + 0.5 * dxg(nx_);
  yc[0] = y_.xf[0] - 0.5 * dyg(-1), yc[ny_ + 1] = y_.xf[ny_] + 0.5 * dyg(ny_);
  for (int i = 0; i < nx_; ++i)
    xc[i + 1] = x_.xc[i];
  for (int j = 0; j < ny_; ++j)
    yc[j + 1] = y_.xc[j];
  const auto bilinear = [](const auto& f, const std::vector<double>& px, int ox,
                           const std::vector<double>& py, int oy, double x, double y) {
    auto [i, wx] = bracket(px, x);
    auto [j, wy] = bracket(py, y);
    const int fi = i - ox, fj = j - oy;
    return (1 - wx) * (1 - wy) * f(fi, fj) + wx * (1 - wy) * f(fi + 1, fj) +
           (1 - wx) * wy * f(fi, fj + 1) + wx * wy * f(fi + 1, fj + 1);
  };
  return {bilinear(u_, xf, 0, yc, 1, x, y), bilinear(v_, xc, 1, yf, 0, x, y),
          bilinear(p_field_, xc, 1, yc, 1, x, y)};
}

LineSample NavierStokes::sample_line(const LineProbeParams& line) const {
  LineSample s;
  s.name = line.name;
  for (int k = 0; k < line.n; ++k) {
    const double a = line.n > 1 ? static_cast<double>(k) / (line.n - 1) : 0.0;
    const double x = line.from[0] + a * (line.to[0] - line.from[0]);
    const double y = line.from[1] + a * (line.to[1] - line.from[1]);
    const auto [u, v, p] = probe(x, y);
    s.x.push_back(x), s.y.push_back(y), s.u.push_back(u), s.v.push_back(v), s.p.push_back(p);
  }
  return s;
}

GridSnapshot NavierStokes::snapshot() const {
  GridSnapshot g;
  g.t = t_;
  g.xc = x_.xc, g.yc = y_.xc;
  const std::size_t n = static_cast<std::size_t>(nx_) * ny_;
  g.u.resize(n), g.v.resize(n), g.p.resize(n), g.vorticity.resize(n);
  // Vorticity at the corners (xf_i, yf_j), averaged to the centres.
  Field w(0, nx_, 0, ny_);
  for (int j = 0; j <= ny_; ++j)
    for (int i = 0; i <= nx_; ++i)
      w(i, j) = (v_(i, j) - v_(i - 1, j)) / gx(i - 1) - (u_(i, j) - u_(i, j - 1)) / gy(j - 1);
  for (int j = 0; j < ny_; ++j)
    for (int i = 0; i < nx_; ++i) {
      const std::size_t k = i + static_cast<std::size_t>(nx_) * j;
      g.u[k] = 0.5 * (u_(i, j) + u_(i + 1, j));
      g.v[k] = 0.5 * (v_(i, j) + v_(i, j + 1));
      g.p[k] = p_field_(i, j);
      g.vorticity[k] = 0.25 * (w(i, j) + w(i + 1, j) + w(i, j + 1) + w(i + 1, j + 1));
    }
  return g;
}

FlowGridInfo NavierStokes::grid() const {
  FlowGridInfo g;
  g.nx = nx_, g.ny = ny_;
  g.h = std::min(x_.h, y_.h);
  g.uniform_box = {x_.xf[x_.box_lo], x_.xf[x_.box_hi], y_.xf[y_.box_lo], y_.xf[y_.box_hi]};
  g.domain = {x_.xf.front(), x_.xf.back(), y_.xf.front(), y_.xf.back()};
  g.ratio_x = std::max(x_.ratio_lo, x_.ratio_hi);
  g.ratio_y = std::max(y_.ratio_lo, y_.ratio_hi);
  return g;
}

// ------------------------------------------------------------------ immersed boundary

namespace {
/// The grid indices and weights of the kernel along one direction; positions are
/// pos0 + k h for k in [lo, hi] (inclusive, the uniform unknowns), wrap when periodic.
bool stencil(DeltaKernel kernel, double x, double pos0, double h, int lo, int hi, bool periodic,
             int n, IbStencil& s) {
  const double at = (x - pos0) / h;
  const int k0 = delta_kernel_first_index(kernel, at);
  s.n = delta_kernel_width(kernel);
  for (int m = 0; m < s.n; ++m) {
    int k = k0 + m;
    s.w[m] = delta_kernel_phi(kernel, at - k);
    if (periodic)
      k = ((k % n) + n) % n;
    else if (k < lo || k > hi)
      return false;
    s.k[m] = k;
  }
  return true;
}
} // namespace

/// Throws unless the kernel around (x, y) lies in the uniform block's unknowns.
static void outside_block(double x, double y, const FlowGridInfo& g) {
  throw SolverError(
      fmt::format(
          "immersed boundary: the point ({:.6g}, {:.6g}) is within 2 h of the edge of the uniform "
          "block [{:.6g}, {:.6g}] x [{:.6g}, {:.6g}] (h = {:.6g}); the regularized delta function "
          "needs uniform spacing there: enlarge fluid.x.uniform / fluid.y.uniform",
          x, y, g.uniform_box[0], g.uniform_box[1], g.uniform_box[2], g.uniform_box[3], g.h),
      0.0);
}

/// The kernel's stencils around (x, y) for u (component 0: faces in x, centres in y) or
/// v (component 1: centres in x, faces in y), restricted to the uniform block's unknowns.
void NavierStokes::ib_stencils(double x, double y, int component, IbStencil& sx,
                               IbStencil& sy) const {
  const double hx = x_.h, hy = y_.h;
  const bool ok =
      component == 0
          ? stencil(kernel_, x, x_.xf[x_.box_lo] - x_.box_lo * hx, hx,
                    std::max(x_.box_lo, iu0_), std::min(x_.box_hi, nx_ - 1), x_.periodic, nx_,
                    sx) &&
                stencil(kernel_, y, y_.xc[y_.box_lo] - y_.box_lo * hy, hy, y_.box_lo,
                        y_.box_hi - 1, y_.periodic, ny_, sy)
          : stencil(kernel_, x, x_.xc[x_.box_lo] - x_.box_lo * hx, hx, x_.box_lo,
                    x_.box_hi - 1, x_.periodic, nx_, sx) &&
                stencil(kernel_, y, y_.xf[y_.box_lo] - y_.box_lo * hy, hy,
                        std::max(y_.box_lo, jv0_), std::min(y_.box_hi, ny_ - 1), y_.periodic,
                        ny_, sy);
  if (!ok) outside_block(x, y, grid());
}

void NavierStokes::interpolate_velocity(std::span<const double> x, std::span<const double> y,
                                        std::span<double> u, std::span<double> v) const {
  IbStencil sx, sy;
  for (std::size_t m = 0; m < x.size(); ++m)
    for (int c = 0; c < 2; ++c) {
      ib_stencils(x[m], y[m], c, sx, sy);
      const Field& f = c == 0 ? u_ : v_;
      double acc = 0;
      for (int a = 0; a < sx.n; ++a)
        for (int b = 0; b < sy.n; ++b)
          acc += sx.w[a] * sy.w[b] * f(sx.k[a], sy.k[b]);
      (c == 0 ? u : v)[m] = acc;
    }
}

void NavierStokes::spread_force(std::span<const double> x, std::span<const double> y,
                                std::span<const double> fx, std::span<const double> fy, double ds) {
  const std::vector<double> w(x.size(), ds);
  spread_force_weighted(x, y, fx, fy, w);
}

void NavierStokes::spread_force_weighted(std::span<const double> x, std::span<const double> y,
                                         std::span<const double> fx, std::span<const double> fy,
                                         std::span<const double> w) {
  const double scale = 1.0 / (x_.h * y_.h);
  IbStencil sx, sy;
  for (std::size_t m = 0; m < x.size(); ++m)
    for (int c = 0; c < 2; ++c) {
      ib_stencils(x[m], y[m], c, sx, sy);
      Field& f = c == 0 ? fx_ : fy_;
      const double force = (c == 0 ? fx : fy)[m] * w[m] * scale;
      for (int a = 0; a < sx.n; ++a)
        for (int b = 0; b < sy.n; ++b)
          f(sx.k[a], sy.k[b]) += force * sx.w[a] * sy.w[b];
    }
}

namespace {
/// sum over the shared indices of two 1-D stencils of the product of their weights.
double stencil_overlap(const IbStencil& p, const IbStencil& q) {
  double acc = 0;
  for (int a = 0; a < p.n; ++a)
    for (int b = 0; b < q.n; ++b)
      if (p.k[a] == q.k[b]) acc += p.w[a] * q.w[b];
  return acc;
}
} // namespace

void NavierStokes::ib_response(std::span<const double> x, std::span<const double> y,
                               std::span<const double> w, int component,
                               std::vector<double>& R) const {
  const std::size_t n = x.size();
  std::vector<IbStencil> sx(n), sy(n);
  for (std::size_t m = 0; m < n; ++m)
    ib_stencils(x[m], y[m], component, sx[m], sy[m]);
  R.assign(n * n, 0.0);
  const double scale = 1.0 / (x_.h * y_.h);
  // Kernels overlap only within 4 h (or across a periodic seam): test the indices.
  const auto near = [](const IbStencil& p, const IbStencil& q) {
    for (int a = 0; a < p.n; ++a)
      for (int b = 0; b < q.n; ++b)
        if (p.k[a] == q.k[b]) return true;
    return false;
  };
  for (std::size_t k = 0; k < n; ++k)
    for (std::size_t l = k; l < n; ++l) {
      if (!near(sx[k], sx[l]) || !near(sy[k], sy[l])) continue;
      const double g = stencil_overlap(sx[k], sx[l]) * stencil_overlap(sy[k], sy[l]) * scale;
      R[k * n + l] = g * w[l];
      R[l * n + k] = g * w[k];
    }
}

void NavierStokes::apply_force_impulse() {
  const double dt = dt_prev_;
  if (dt <= 0) return;
  for (int j = 0; j < nuy_; ++j)
    for (int i = iu0_; i < nx_; ++i)
      u_(i, j) += dt * fx_(i, j);
  for (int j = jv0_; j < ny_; ++j)
    for (int i = 0; i < nx_; ++i)
      v_(i, j) += dt * fy_(i, j);
  const BoundaryValues b = bnd_;
  apply_boundaries(b);
  project(dt);
  apply_boundaries(b);
}

FlowState NavierStokes::save_state() const {
  FlowState s;
  s["u"] = u_.data(), s["v"] = v_.data(), s["p"] = p_field_.data();
  s["hu"] = hu_.data(), s["hv"] = hv_.data();
  s["bnd_u_left"] = bnd_.u_left, s["bnd_u_right"] = bnd_.u_right;
  s["bnd_v_bottom"] = bnd_.v_bottom, s["bnd_v_top"] = bnd_.v_top;
  s["bnd_v_left"] = bnd_.v_left, s["bnd_v_right"] = bnd_.v_right;
  s["bnd_u_bottom"] = bnd_.u_bottom, s["bnd_u_top"] = bnd_.u_top;
  s["scalars"] = {t_, dt_, dt_prev_, rate_, static_cast<double>(steps_), diag_.cfl,
                  diag_.max_change};
  return s;
}

void NavierStokes::restore_state(const FlowState& s) {
  const auto take = [&](const char* name, std::vector<double>& into) {
    const auto it = s.find(name);
    if (it == s.end() || it->second.size() != into.size())
      throw std::invalid_argument(fmt::format("flow state: '{}' is missing or has {} values "
                                              "(expected {})",
                                              name, it == s.end() ? 0 : it->second.size(),
                                              into.size()));
    into = it->second;
  };
  take("u", u_.data()), take("v", v_.data()), take("p", p_field_.data());
  take("hu", hu_.data()), take("hv", hv_.data());
  take("bnd_u_left", bnd_.u_left), take("bnd_u_right", bnd_.u_right);
  take("bnd_v_bottom", bnd_.v_bottom), take("bnd_v_top", bnd_.v_top);
  take("bnd_v_left", bnd_.v_left), take("bnd_v_right", bnd_.v_right);
  take("bnd_u_bottom", bnd_.u_bottom), take("bnd_u_top", bnd_.u_top);
  std::vector<double> sc(7);
  take("scalars", sc);
  // The step and its count: a state written by a run has dt > 0 and a whole step count.
  if (!(sc[1] > 0 && sc[2] >= 0 && sc[4] >= 0 && sc[4] <= 9007199254740992.0 &&
        sc[4] == std::floor(sc[4])))
    throw std::invalid_argument(fmt::format(
        "flow state: 'scalars' has dt = {}, previous dt = {}, step count = {}: not a run's",
        sc[1], sc[2], sc[4]));
  t_ = sc[0], dt_ = sc[1], dt_prev_ = sc[2], rate_ = sc[3];
  steps_ = static_cast<long>(sc[4]);
  diag_.cfl = sc[5], diag_.max_change = sc[6];
  if (p_.dt > 0) dt_ = p_.dt; // a case that fixes dt keeps it across a restart
  dt_factored_ = 0; // refactor for the next step (the same dt gives the same factors)
  limit_ = -1;
  const BoundaryValues b = bnd_;
  apply_boundaries(b);
  fill_cell_ghosts(p_field_);
}

void NavierStokes::clear_force() { fx_.fill(0), fy_.fill(0); }

std::array<double, 2> NavierStokes::force_integral() const {
  double sx = 0, sy = 0;
  for (int j = 0; j < ny_; ++j)
    for (int i = iu0_; i < nx_; ++i)
      sx += fx_(i, j) * 0.5 * (dxg(i - 1) + dxg(i)) * y_.dx[j];
  for (int j = jv0_; j < ny_; ++j)
    for (int i = 0; i < nx_; ++i)
      sy += fy_(i, j) * x_.dx[i] * 0.5 * (dyg(j - 1) + dyg(j));
  return {sx, sy};
}

} // namespace piezoflag::fluid


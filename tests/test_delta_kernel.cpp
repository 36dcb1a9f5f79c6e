// The regularized delta functions of the immersed boundary (include/piezoflag/delta_kernel.hpp)
// and their use by the Navier-Stokes fluid: the discrete moment conditions every kernel is
// built on, the kernels' known sums of squares and second moments, and, on a grid, exact
// interpolation of a linear field, conservation of a spread force and its moment, and the
// kernel's response matrix.
#include <doctest/doctest.h>

#include "test_helpers.hpp"

#include <cmath>
#include <vector>

#include "piezoflag/delta_kernel.hpp"
#include "piezoflag/fluid_model.hpp"

using namespace piezoflag;

namespace {

constexpr DeltaKernel kAll[] = {DeltaKernel::Peskin4, DeltaKernel::Roma3, DeltaKernel::Hat2,
                                DeltaKernel::Bspline4, DeltaKernel::Bspline3, DeltaKernel::Keys4};

/// sum over the kernel's points of (r - j)^p phi(r - j) for a point at s grid spacings.
double moment(DeltaKernel k, double s, int p) {
  const int j0 = delta_kernel_first_index(k, s);
  double acc = 0;
  for (int j = j0; j < j0 + delta_kernel_width(k); ++j)
    acc += std::pow(s - j, p) * delta_kernel_phi(k, s - j);
  return acc;
}

double sum_of_squares(DeltaKernel k, double s) {
  const int j0 = delta_kernel_first_index(k, s);
  double acc = 0;
  for (int j = j0; j < j0 + delta_kernel_width(k); ++j)
    acc += delta_kernel_phi(k, s - j) * delta_kernel_phi(k, s - j);
  return acc;
}

/// A uniform stream on [-2, 4] x [-2, 2] with h = 0.05 on [-1, 2] x [-1, 1].
FluidParams small_grid() {
  FluidParams f;
  f.model = FluidModelKind::NavierStokes;
  f.ns.re = 100;
  f.ns.x = GridAxisParams{{-2, 4}, 90, {-1, 2}, 0.05};
  f.ns.y = GridAxisParams{{-2, 2}, 64, {-1, 1}, 0.05};
  f.ns.boundary = {BoundaryKind::Inflow, BoundaryKind::Outflow, BoundaryKind::FreeSlip,
                   BoundaryKind::FreeSlip};
  return f;
}

// Points inside the uniform block, at shifts that cover a cell (nodes, midpoints, others).
const std::vector<double> kX{0.0, 0.025, 0.0131, 0.5, 1.234567, -0.61};
const std::vector<double> kY{0.0, -0.025, 0.3377, -0.5, 0.01, 0.7};

} // namespace

TEST_SUITE("delta_kernel" * piezoflag::testing::unit) {
  TEST_CASE("every kernel: partition of unity and zero first moment at every shift") {
    // These two conditions are what makes interpolation of a linear field exact and a
    // spread force keep its total and moment; a wrong branch or index breaks them by O(1).
    for (DeltaKernel k : kAll)
      for (int m = 0; m <= 200; ++m) {
        const double s = 3.0 + m / 200.0; // one whole cell, its ends included
        CAPTURE(delta_kernel_names[static_cast<int>(k)]);
        CAPTURE(s);
        CHECK(moment(k, s, 0) == doctest::Approx(1.0).epsilon(1e-14));
        CHECK(std::abs(moment(k, s, 1)) < 1e-14);
        CHECK(delta_kernel_phi(k, 0.5 * delta_kernel_width(k)) == doctest::Approx(0.0));
      }
  }

  TEST_CASE("the kernels' known invariants: sums of squares and second moments") {
    for (int m = 0; m <= 100; ++m) {
      const double s = m / 100.0;
      CAPTURE(s);
      // Peskin's and Roma's kernels are built so that sum phi^2 is the same for every shift.
      CHECK(sum_of_squares(DeltaKernel::Peskin4, s) == doctest::Approx(3.0 / 8).epsilon(1e-13));
      CHECK(sum_of_squares(DeltaKernel::Roma3, s) == doctest::Approx(0.5).epsilon(1e-13));
      // The B-splines are the n-fold convolutions of the unit box: variance n/12.
      CHECK(moment(DeltaKernel::Bspline4, s, 2) == doctest::Approx(1.0 / 3).epsilon(1e-13));
      CHECK(moment(DeltaKernel::Bspline3, s, 2) == doctest::Approx(0.25).epsilon(1e-13));
      // Keys' kernel is built to interpolate quadratics: its second moment vanishes.
      CHECK(std::abs(moment(DeltaKernel::Keys4, s, 2)) < 1e-13);
      // The hat's second moment is r (1 - r): the kernel is narrowest at a node.
      CHECK(moment(DeltaKernel::Hat2, s, 2) == doctest::Approx(s * (1 - s)).epsilon(1e-13));
    }
    // Width order over a cell (mean second moment): hat2 1/6 < bspline3 1/4 < roma3 0.298 <
    // bspline4 1/3 < peskin4 0.524. The cubic B-spline's support is Peskin's, but its
    // weight sits nearer.
    double mean[5] = {0, 0, 0, 0, 0};
    for (int m = 0; m < 1000; ++m)
      for (int k = 0; k < 5; ++k) mean[k] += moment(kAll[k], (m + 0.5) / 1000, 2) / 1000;
    CHECK(mean[2] < mean[4]);
    CHECK(mean[4] < mean[1]);
    CHECK(mean[1] < mean[3]);
    CHECK(mean[3] < mean[0]);
    CHECK(mean[2] == doctest::Approx(1.0 / 6).epsilon(1e-5)); // int_0^1 r (1 - r) dr
  }

  TEST_CASE("on the grid: a linear field is interpolated exactly by every kernel") {
    for (DeltaKernel k : kAll) {
      CAPTURE(delta_kernel_names[static_cast<int>(k)]);
      auto flow = make_fluid_model(small_grid());
      flow->set_delta_kernel(k);
      flow->set_velocity([](double x, double y) {
        return std::array<double, 2>{0.3 + 1.7 * x - 0.9 * y, -1.1 + 0.4 * x + 2.3 * y};
      });
      std::vector<double> u(kX.size()), v(kX.size());
      flow->interpolate_velocity(kX, kY, u, v);
      for (std::size_t m = 0; m < kX.size(); ++m) {
        CHECK(u[m] == doctest::Approx(0.3 + 1.7 * kX[m] - 0.9 * kY[m]).epsilon(1e-12));
        CHECK(v[m] == doctest::Approx(-1.1 + 0.4 * kX[m] + 2.3 * kY[m]).epsilon(1e-12));
      }
    }
  }

  TEST_CASE("on the grid: a spread force keeps its total; the response's diagonal") {
    const std::vector<double> fx{1.0, -2.0, 0.5, 3.0, 0.25, -1.0};
    const std::vector<double> fy{0.5, 1.5, -1.0, 0.0, 2.0, 0.75};
    const std::vector<double> w{0.01, 0.02, 0.005, 0.01, 0.03, 0.01};
    double tx = 0, ty = 0;
    for (std::size_t m = 0; m < fx.size(); ++m) tx += fx[m] * w[m], ty += fy[m] * w[m];
    for (DeltaKernel k : kAll) {
      CAPTURE(delta_kernel_names[static_cast<int>(k)]);
      auto flow = make_fluid_model(small_grid());
      flow->set_delta_kernel(k);
      flow->spread_force_weighted(kX, kY, fx, fy, w);
      const auto total = flow->force_integral();
      CHECK(total[0] == doctest::Approx(tx).epsilon(1e-12));
      CHECK(total[1] == doctest::Approx(ty).epsilon(1e-12));
      if (k == DeltaKernel::Roma3) {
        // sum phi^2 = 1/2 in each direction for every shift: R(k, k) = w / (4 h^2).
        std::vector<double> R;
        flow->ib_response(kX, kY, w, 0, R);
        const double h = flow->grid().h;
        for (std::size_t m = 0; m < kX.size(); ++m)
          CHECK(R[m * kX.size() + m] == doctest::Approx(w[m] * 0.25 / (h * h)).epsilon(1e-12));
      }
    }
  }
}

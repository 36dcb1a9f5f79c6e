#include "optimize/bayes_opt.hpp"

#include <nlopt.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <stdexcept>

namespace piezoflag::optimize {

namespace {

double clamp01(double v) { return std::clamp(v, 0.0, 1.0); }

double min_distance(const std::vector<std::vector<double>>& pts) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < pts.size(); ++i)
    for (std::size_t j = 0; j < i; ++j) {
      double r2 = 0;
      for (std::size_t k = 0; k < pts[i].size(); ++k)
        r2 += (pts[i][k] - pts[j][k]) * (pts[i][k] - pts[j][k]);
      best = std::min(best, r2);
    }
  return std::sqrt(best);
}

/// Maximize f over the unit cube from x (in place) with BOBYQA; returns f there.
template <class F> double polish(F& f, std::vector<double>& x) {
  const auto n = static_cast<unsigned>(x.size());
  std::vector<double> lower(n, 0.0), upper(n, 1.0);
  auto trampoline = [](unsigned, const double* v, double*, void* data) -> double {
    auto* g = static_cast<F*>(data);
    return (*g)(std::vector<double>(v, v + static_cast<std::ptrdiff_t>(g->dimension)));
  };
  nlopt_opt opt = nlopt_create(NLOPT_LN_BOBYQA, n);
  nlopt_set_lower_bounds(opt, lower.data());
  nlopt_set_upper_bounds(opt, upper.data());
  nlopt_set_max_objective(opt, trampoline, &f);
  nlopt_set_xtol_abs1(opt, 1e-5);
  nlopt_set_maxeval(opt, 300);
  nlopt_set_initial_step1(opt, 0.02);
  double value = f(x);
  std::vector<double> y = x;
  double polished = 0;
  if (nlopt_optimize(opt, y.data(), &polished) > 0 && polished > value) {
    x = y;
    value = polished;
  }
  nlopt_destroy(opt);
  return value;
}

struct EiObjective {
  const GaussianProcess* gp;
  double best;
  std::size_t dimension;
  double operator()(const std::vector<double>& u) const {
    // A point on top of one already run (or chosen for this batch) would only repeat it:
    // the nugget keeps the model's sd there above zero, so exclude it outright.
    for (const auto& x : gp->points()) {
      double r2 = 0;
      for (std::size_t k = 0; k < u.size(); ++k)
        r2 += (u[k] - x[k]) * (u[k] - x[k]);
      if (r2 < kMinSeparation * kMinSeparation) return 0.0;
    }
    const GpPrediction p = gp->predict(u);
    return expected_improvement(p.mean, p.sd, best);
  }
};

struct MeanObjective {
  const GaussianProcess* gp;
  std::size_t dimension;
  double operator()(const std::vector<double>& u) const { return gp->predict(u).mean; }
};

/// Random points of the cube and small moves about the observed points: where the best
/// of an acquisition function is looked for before polishing.
std::vector<std::vector<double>> candidate_points(const GaussianProcess& gp, std::mt19937_64& rng,
                                                  int count) {
  const std::size_t d = gp.dimension();
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> step(0.0, 0.05);
  std::vector<std::vector<double>> out;
  for (int i = 0; i < count; ++i) {
    std::vector<double> u(d);
    for (double& v : u)
      v = unit(rng);
    out.push_back(std::move(u));
  }
  for (const auto& x : gp.points())
    for (int m = 0; m < 20; ++m) {
      std::vector<double> u = x;
      for (double& v : u)
        v = clamp01(v + step(rng));
      out.push_back(std::move(u));
    }
  return out;
}

/// The best few candidates of f, each polished; the best of those.
template <class F>
std::pair<std::vector<double>, double> search(F f, const std::vector<std::vector<double>>& cands) {
  std::vector<std::pair<double, std::size_t>> scored;
  for (std::size_t i = 0; i < cands.size(); ++i)
    scored.emplace_back(f(cands[i]), i);
  const std::size_t keep = std::min<std::size_t>(5, scored.size());
  std::partial_sort(scored.begin(), scored.begin() + static_cast<std::ptrdiff_t>(keep), scored.end(),
                    [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<double> best_u;
  double best = -std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < keep; ++k) {
    std::vector<double> u = cands[scored[k].second];
    const double v = polish(f, u);
    if (v > best) {
      best = v;
      best_u = u;
    }
  }
  return {best_u, best};
}

} // namespace

std::vector<std::vector<double>> latin_hypercube(std::size_t n, std::size_t d, std::uint64_t seed,
                                                 int tries) {
  if (n == 0 || d == 0) return {};
  std::mt19937_64 rng(seed);
  std::vector<std::vector<double>> best;
  double best_gap = -1;
  for (int t = 0; t < std::max(1, tries); ++t) {
    std::vector<std::vector<double>> pts(n, std::vector<double>(d));
    for (std::size_t k = 0; k < d; ++k) {
      std::vector<std::size_t> bins(n);
      std::iota(bins.begin(), bins.end(), 0);
      std::shuffle(bins.begin(), bins.end(), rng);
      for (std::size_t i = 0; i < n; ++i)
        pts[i][k] = (static_cast<double>(bins[i]) + 0.5) / static_cast<double>(n);
    }
    const double gap = n > 1 ? min_distance(pts) : 0.0;
    if (gap > best_gap) {
      best_gap = gap;
      best = std::move(pts);
    }
  }
  return best;
}

GaussianProcess fit_model(const std::vector<Observation>& obs) {
  if (obs.empty()) throw std::invalid_argument("fit_model: no observations");
  std::vector<std::vector<double>> x;
  std::vector<double> y, s;
  for (const Observation& o : obs) {
    x.push_back(o.u);
    y.push_back(o.y);
    s.push_back(o.noise_sd);
  }
  return GaussianProcess(std::move(x), std::move(y), std::move(s));
}

double incumbent(const GaussianProcess& gp) {
  double best = -std::numeric_limits<double>::infinity();
  for (const auto& x : gp.points())
    best = std::max(best, gp.predict(x).mean);
  return best;
}

std::pair<std::vector<double>, double> maximize_ei(const GaussianProcess& gp, double best,
                                                   std::uint64_t seed, int candidates) {
  std::mt19937_64 rng(seed);
  return search(EiObjective{&gp, best, gp.dimension()}, candidate_points(gp, rng, candidates));
}

std::vector<std::vector<double>> propose_batch(const std::vector<Observation>& obs, std::size_t q,
                                               std::uint64_t seed, std::vector<double>* ei) {
  const GaussianProcess fitted = fit_model(obs);
  std::vector<std::vector<double>> x = fitted.points();
  std::vector<double> y, s;
  for (const Observation& o : obs) {
    y.push_back(o.y);
    s.push_back(o.noise_sd);
  }
  std::vector<std::vector<double>> batch;
  GaussianProcess gp = fitted;
  for (std::size_t k = 0; k < q; ++k) {
    auto [u, value] = maximize_ei(gp, incumbent(gp), seed + 7919 * k);
    if (ei) ei->push_back(value);
    batch.push_back(u);
    if (k + 1 == q) break;
    // Believe the point at the model's mean: its uncertainty collapses, its neighbourhood
    // loses its promise, and the next point goes elsewhere.
    x.push_back(u);
    y.push_back(gp.predict(u).mean);
    s.push_back(0.0);
    gp = GaussianProcess(x, y, s, fitted.hyper());
  }
  return batch;
}

ModelOptimum model_optimum(const GaussianProcess& gp, std::uint64_t seed, int samples) {
  std::mt19937_64 rng(seed);
  const std::vector<std::vector<double>> cands = candidate_points(gp, rng, samples);
  ModelOptimum out;
  auto [u, mean] = search(MeanObjective{&gp, gp.dimension()}, cands);
  out.u = u;
  out.at = gp.predict(u);
  const double bar = out.at.mean - out.at.sd;
  out.near.assign(u.size(), {1.0, 0.0});
  for (std::size_t k = 0; k < u.size(); ++k)
    out.near[k] = {u[k], u[k]};
  for (const auto& c : cands)
    if (gp.predict(c).mean >= bar)
      for (std::size_t k = 0; k < c.size(); ++k) {
        out.near[k].first = std::min(out.near[k].first, c[k]);
        out.near[k].second = std::max(out.near[k].second, c[k]);
      }
  out.ei_left = maximize_ei(gp, incumbent(gp), seed + 1).second;
  return out;
}

} // namespace piezoflag::optimize

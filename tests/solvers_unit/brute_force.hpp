// Brute-force minimisation of a convex f over the Coulomb cone K_mu = {‖x_T‖ ≤ mu x_N}, simple
// and independent of the solvers' algebra. K is swept by rays x = t d(s, phi),
// d = (1, s mu cos phi, s mu sin phi), s ∈ [0, 1]: along each ray f is convex in t and is
// minimised by golden-section search; over (s, phi) a coarse grid is refined by zooming.
#pragma once

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <functional>

namespace fctest {

// argmin over K_mu ∩ {x_N ≤ tmax} of f.
inline Eigen::Vector3d MinimizeOverCone(double mu, double tmax,
                                        const std::function<double(const Eigen::Vector3d &)> &f) {
  auto dir = [mu](double s, double phi) {
    return Eigen::Vector3d(1, s * mu * std::cos(phi), s * mu * std::sin(phi));
  };
  auto ray = [&](double s, double phi, Eigen::Vector3d *x) { // golden section on t ∈ [0, tmax]
    const Eigen::Vector3d d = dir(s, phi);
    const double g = 0.5 * (std::sqrt(5.0) - 1);
    double a = 0, b = tmax, c = b - g * (b - a), e = a + g * (b - a);
    double fc = f(c * d), fe = f(e * d);
    for (int k = 0; k < 64; k++) {
      if (fc < fe) b = e, e = c, fe = fc, c = b - g * (b - a), fc = f(c * d);
      else a = c, c = e, fc = fe, e = a + g * (b - a), fe = f(e * d);
    }
    *x = 0.5 * (a + b) * d;
    return f(*x);
  };
  double s0 = 0, s1 = 1, p0 = 0, p1 = 2 * M_PI, best_s = 0, best_p = 0;
  Eigen::Vector3d best = Eigen::Vector3d::Zero(), x;
  double fbest = f(best);
  int ns = 20, np = 180;
  for (int level = 0; level < 26; level++) {
    const double hs = (s1 - s0) / ns, hp = (p1 - p0) / np;
    for (int i = 0; i <= ns; i++)
      for (int j = 0; j <= np; j++) {
        const double v = ray(s0 + i * hs, p0 + j * hp, &x);
        if (v < fbest) fbest = v, best = x, best_s = s0 + i * hs, best_p = p0 + j * hp;
      }
    // zoom to ±2 cells (spacing halves); phi keeps its full range while s may still be 0,
    // where phi is undetermined
    s0 = std::max(0.0, best_s - 2 * hs), s1 = std::min(1.0, best_s + 2 * hs);
    if (s0 > 0) p0 = best_p - 2 * hp, p1 = best_p + 2 * hp, np = 8;
    ns = 8;
  }
  return best;
}

} // namespace fctest

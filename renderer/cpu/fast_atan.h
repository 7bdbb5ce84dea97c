// fast_atan.h — atan2 without a library call, for the inner loops of the CPU reference and the pyramid build.
//
// atan(z)/z = sum c_k s^k with s = z^2 <= tan^2(pi/8): Chebyshev interpolation of degree 13 in s, computed
// in long double (40 nodes) and expanded in monomials; error < 1e-19, below double rounding. The octant
// reduction maps any (y, x) to |z| <= tan(pi/8): z = min/max, or (min - max)/(min + max) + pi/4 past it.
#pragma once
#include <cmath>

#include "renderer/core/shading.h"

namespace diffenv {

constexpr double kAtanPoly[14] = {1.0,
                                  -0.33333333333333393,
                                  0.20000000000018645,
                                  -0.14285714288086482,
                                  0.1111111126625738,
                                  -0.09090915111049401,
                                  0.076924576156322019,
                                  -0.066691696229370753,
                                  0.059109543782610137,
                                  -0.054872834844370125,
                                  0.059433998593156914,
                                  -0.083266137656494321,
                                  0.11557302565540804,
                                  -0.089610866622024415};
constexpr double kTanPi8 = 0.41421356237309504880;

// Scalar atan2 by the table (Horner's scheme), signs and quadrants as std::atan2; zero or NaN arguments
// go to the library for its conventions. reference.cpp has the branch-free two-lane version.
inline double fastAtan2(double y, double x) {
  const double ax = std::abs(x), ay = std::abs(y);
  const bool swap = ay > ax;
  const double mx = swap ? ay : ax, mn = swap ? ax : ay;
  if (!(mx > 0.0)) return std::atan2(y, x);
  const bool big = mn > kTanPi8 * mx;
  const double z = big ? (mn - mx) / (mn + mx) : mn / mx, q = z * z;
  double p = kAtanPoly[13];
  for (int k = 12; k >= 0; --k) p = p * q + kAtanPoly[k];
  double a = z * p + (big ? 0.25 * DE_PI : 0.0);
  if (swap) a = 0.5 * DE_PI - a;
  if (std::signbit(x)) a = DE_PI - a;
  return std::signbit(y) ? -a : a;
}

}  // namespace diffenv

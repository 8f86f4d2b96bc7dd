#include "kinematics/chi2.hpp"

#include <cmath>
#include <limits>

namespace stewart {

namespace {

// Regularised incomplete gamma by its series (x < a + 1) or Lentz's continued
// fraction (x ≥ a + 1), as in Numerical Recipes §6.2.
double lowerSeries(double a, double x) {
  double sum = 1.0 / a, term = sum;
  for (int n = 1; n < 100000; ++n) {
    term *= x / (a + n);
    sum += term;
    if (std::abs(term) < std::abs(sum) * 1e-15) break;
  }
  return sum * std::exp(-x + a * std::log(x) - std::lgamma(a));
}

double upperFraction(double a, double x) {
  const double tiny = 1e-300;
  double b = x + 1 - a, c = 1 / tiny, d = 1 / b, h = d;
  for (int i = 1; i < 100000; ++i) {
    const double an = -i * (i - a);
    b += 2;
    d = an * d + b;
    if (std::abs(d) < tiny) d = tiny;
    c = b + an / c;
    if (std::abs(c) < tiny) c = tiny;
    d = 1 / d;
    const double del = d * c;
    h *= del;
    if (std::abs(del - 1) < 1e-15) break;
  }
  return std::exp(-x + a * std::log(x) - std::lgamma(a)) * h;
}

}  // namespace

double chi2UpperTail(double x, double dof) {
  if (!(dof > 0)) return std::numeric_limits<double>::quiet_NaN();
  if (x <= 0) return 1.0;
  const double a = dof / 2, y = x / 2;
  return y < a + 1 ? 1.0 - lowerSeries(a, y) : upperFraction(a, y);
}

double chi2Quantile(double p, double dof) {
  double lo = 0, hi = std::max(1.0, dof);
  while (1.0 - chi2UpperTail(hi, dof) < p) hi *= 2;
  for (int it = 0; it < 200 && hi - lo > 1e-12 * hi; ++it) {
    const double mid = 0.5 * (lo + hi);
    (1.0 - chi2UpperTail(mid, dof) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace stewart

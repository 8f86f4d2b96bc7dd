// The χ² distribution, for residual tests (sample rejection, model check).
#pragma once

namespace stewart {

/// P(X > x) for X ~ χ²(dof): the regularised upper incomplete gamma Q(dof/2, x/2).
double chi2UpperTail(double x, double dof);
/// x with P(X ≤ x) = p for X ~ χ²(dof), 0 < p < 1.
double chi2Quantile(double p, double dof);

}  // namespace stewart

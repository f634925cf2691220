#pragma once
// Chi-square quantiles for the library's tests and gates (Boost.Math underneath, header-only),
// so that every threshold of an estimator comes from one exact implementation.

namespace slam {

/// The p-quantile of the chi-square distribution with dof degrees of freedom (dof >= 1,
/// 0 < p < 1): the x with P(X <= x) = p.
double chiSquareQuantile(double p, int dof);

/// P(X > x) for X ~ chi-square(dof): the p-value of a statistic x (1 for x <= 0, NaN for NaN).
double chiSquareSurvival(double x, int dof);

}  // namespace slam

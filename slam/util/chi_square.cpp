#include "slam/util/chi_square.hpp"

#include <boost/math/distributions/chi_squared.hpp>
#include <cassert>
#include <cmath>

namespace slam {

double chiSquareQuantile(double p, int dof) {
  assert(dof >= 1 && p > 0.0 && p < 1.0);
  return boost::math::quantile(boost::math::chi_squared_distribution<double>(dof), p);
}

double chiSquareSurvival(double x, int dof) {
  assert(dof >= 1);
  if (std::isnan(x)) return NAN;
  if (x <= 0.0) return 1.0;
  if (std::isinf(x)) return 0.0;
  return boost::math::cdf(boost::math::complement(boost::math::chi_squared_distribution<double>(dof), x));
}

}  // namespace slam

#include "control/statistics.h"

#include <fmt/format.h>

#include <boost/math/distributions/students_t.hpp>
#include <cmath>
#include <limits>
#include <numeric>

namespace quadmr::control {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}

double Mean(const std::vector<double>& v) {
  if (v.empty()) return kNaN;
  return std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

double SampleVariance(const std::vector<double>& v) {
  if (v.size() < 2) return kNaN;
  const double mean = Mean(v);
  double ss = 0.0;
  for (double x : v) ss += (x - mean) * (x - mean);
  return ss / static_cast<double>(v.size() - 1);
}

WelchComparison WelchOneSided(const std::vector<double>& without, const std::vector<double>& with) {
  WelchComparison c;
  c.n_without = static_cast<int>(without.size());
  c.n_with = static_cast<int>(with.size());
  c.without_mean = Mean(without);
  c.with_mean = Mean(with);
  c.improvement_percent = 100.0 * (c.without_mean - c.with_mean) / c.without_mean;
  c.t = c.dof = c.p = kNaN;
  c.diff_mean = c.with_mean - c.without_mean;
  c.ci95_low = c.ci95_high = kNaN;
  if (without.size() < 2 || with.size() < 2) return c;
  const double a = SampleVariance(with) / c.n_with;
  const double b = SampleVariance(without) / c.n_without;
  const double d = c.with_mean - c.without_mean;
  if (a + b == 0.0) {
    c.ci95_low = c.ci95_high = d;
    if (d != 0.0) {
      c.t = std::copysign(std::numeric_limits<double>::infinity(), d);
      c.p = d < 0 ? 0.0 : 1.0;
    }
    return c;
  }
  c.t = d / std::sqrt(a + b);
  c.dof = (a + b) * (a + b) / (a * a / (c.n_with - 1) + b * b / (c.n_without - 1));
  const boost::math::students_t_distribution<double> student(c.dof);
  c.p = boost::math::cdf(student, c.t);
  const double half = boost::math::quantile(student, 0.975) * std::sqrt(a + b);
  c.ci95_low = d - half;
  c.ci95_high = d + half;
  return c;
}

PairedDifference PairedMeanDifference(const std::vector<double>& d) {
  PairedDifference r;
  r.n = static_cast<int>(d.size());
  r.mean = Mean(d);
  r.ci95_low = r.ci95_high = kNaN;
  if (d.size() < 2) return r;
  const double se = std::sqrt(SampleVariance(d) / r.n);
  const double half =
      boost::math::quantile(boost::math::students_t_distribution<double>(r.n - 1), 0.975) * se;
  r.ci95_low = r.mean - half;
  r.ci95_high = r.mean + half;
  return r;
}

std::string FormatP(double p) {
  if (std::isnan(p)) return "p = n/a";
  if (p < 1e-16) return "p < 1e-16";
  return fmt::format("p = {:.3g}", p);
}

}  // namespace quadmr::control

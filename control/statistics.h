#pragma once
// The statistics of the control study: sample mean and variance, and Welch's
// one-sided t-test of "with model" against "without model" (paper section 6.2).
//   d = mean_with - mean_without,  se^2 = s_with^2 / n_with + s_without^2 / n_without
//   t = d / se   (negative when the model lowers the error)
//   dof = se^4 / ((s_with^2/n_with)^2 / (n_with - 1) + (s_without^2/n_without)^2 / (n_without - 1))
//   p = P(T_dof <= t)   (H1: mean_with < mean_without), Student's t from Boost.Math
//   improvement_percent = 100 (mean_without - mean_with) / mean_without
//   diff_mean = mean_with - mean_without, with its two-sided 95 % confidence interval
//   diff_mean -+ t_{0.975, dof} se (Welch), so a reader sees the size of the effect and
//   its uncertainty beside p.
// Sample variances use n - 1.  With fewer than two values in a group, t, dof and p are
// NaN; with both variances zero, t = -+inf and p = 0 or 1 by the sign of d (NaN if d = 0).

#include <string>
#include <vector>

namespace quadmr::control {

double Mean(const std::vector<double>& v);
double SampleVariance(const std::vector<double>& v);  // NaN for fewer than two values

struct WelchComparison {
  double without_mean = 0, with_mean = 0, improvement_percent = 0;
  double t = 0, dof = 0, p = 0;
  double diff_mean = 0, ci95_low = 0, ci95_high = 0;
  int n_without = 0, n_with = 0;
};

WelchComparison WelchOneSided(const std::vector<double>& without, const std::vector<double>& with);

// The mean of paired differences with its two-sided 95 % interval, mean -+
// t_{0.975, n-1} s / sqrt(n); NaN interval for fewer than two.
struct PairedDifference {
  double mean = 0, ci95_low = 0, ci95_high = 0;
  int n = 0;
};
PairedDifference PairedMeanDifference(const std::vector<double>& d);

// A p-value for text: "p < 1e-16" below 1e-16 (a double's t-distribution tail is not
// resolved further, and "100 % confidence" would claim what no test gives), else
// "p = " with three significant digits; "p = n/a" for NaN.
std::string FormatP(double p);

}  // namespace quadmr::control

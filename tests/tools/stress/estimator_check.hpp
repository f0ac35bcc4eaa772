// A statistical check of a probability estimator against a value known in closed form, over
// seeded repetitions: bias (a z-test on the mean estimate, with the repetitions' own spread),
// coverage of the 95% intervals, and their width against a reference (Monte Carlo's at the same
// budget). The tests are seeded, so a verdict never changes from one run to the next; the
// thresholds say how unlikely a sound estimator is to fail on some seed, not a flake rate.
#pragma once

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

namespace quadplan::testing {

struct EstimatorRun {
  double estimate = 0.0;
  double ci_low = 0.0;  // the run's 95% interval
  double ci_high = 1.0;
};

struct EstimatorCheck {
  // |mean - truth| at most this many standard errors of the mean (sd of the runs / sqrt(runs)):
  // a sound estimator fails on 0.3% of seeds.
  double bias_z = 3.0;
  double coverage = 0.95;  // the intervals' nominal coverage
  // Covered at least nominal minus this many binomial standard errors (rounded down).
  double coverage_z = 3.0;
  double reference_width = 1.0;  // e.g. Monte Carlo's 95% interval at the same budget
  double max_width_ratio = 1.0;  // mean interval width / reference_width at most
};

struct EstimatorVerdict {
  int runs = 0;
  double truth = 0.0;
  double mean = 0.0;
  double standard_error = 0.0;  // of the mean, from the runs' spread
  double z = 0.0;               // (mean - truth) / standard_error
  int covered = 0;
  int min_covered = 0;
  double width_ratio = 0.0;  // mean width / reference
  // The relative bias this check rejects (bias_z + 1 standard errors of the mean: about 84% of
  // the time): a test that must catch a 10% bias asks for this to be at most 0.1.
  double detectable_bias = INFINITY;
  bool unbiased = false, covers = false, narrow = false;

  bool ok() const { return unbiased && covers && narrow; }
  std::string text() const {
    std::ostringstream out;
    out << runs << " runs, truth " << truth << ": mean " << mean << " (relative "
        << mean / truth - 1 << "), standard error " << standard_error << " (relative "
        << standard_error / truth << "), z " << z << (unbiased ? "" : " BIASED") << "; covered "
        << covered << " (at least " << min_covered << ")" << (covers ? "" : " UNDER-COVERS")
        << "; width ratio " << width_ratio << "; detects a relative bias of " << detectable_bias
        << (narrow ? "" : " TOO WIDE");
    return out.str();
  }
};

// Width of Wilson's 95% interval for a true probability p at n episodes: what Monte Carlo
// (`random`) gives at the same budget (to first order in its failure count's spread).
inline double wilson_width(double p, int n) {
  const double z = 1.959963984540054, z2 = z * z;
  return 2 * z * std::sqrt(p * (1 - p) / n + z2 / (4.0 * n * n)) / (1 + z2 / n);
}

inline EstimatorVerdict check_estimator(const std::vector<EstimatorRun>& runs, double truth,
                                        const EstimatorCheck& check = {}) {
  EstimatorVerdict v;
  v.runs = static_cast<int>(runs.size());
  v.truth = truth;
  if (v.runs < 2) return v;  // no spread: nothing is accepted
  double sum = 0.0, width = 0.0;
  for (const EstimatorRun& r : runs) {
    sum += r.estimate;
    width += r.ci_high - r.ci_low;
    v.covered += r.ci_low <= truth && truth <= r.ci_high;
  }
  v.mean = sum / v.runs;
  double sq = 0.0;
  for (const EstimatorRun& r : runs) sq += (r.estimate - v.mean) * (r.estimate - v.mean);
  v.standard_error = std::sqrt(sq / (v.runs - 1) / v.runs);
  // Zero spread (every run the same) proves nothing about bias unless it is the truth itself.
  v.z = v.standard_error > 0 ? (v.mean - truth) / v.standard_error
                             : (v.mean == truth ? 0.0 : INFINITY);
  v.unbiased = std::abs(v.z) <= check.bias_z;
  v.detectable_bias = (check.bias_z + 1) * v.standard_error / truth;
  const double c = check.coverage;
  v.min_covered =
      static_cast<int>(std::floor(v.runs * c - check.coverage_z * std::sqrt(v.runs * c * (1 - c))));
  v.covers = v.covered >= v.min_covered;
  v.width_ratio = width / v.runs / check.reference_width;
  v.narrow = v.width_ratio <= check.max_width_ratio;
  return v;
}

}  // namespace quadplan::testing

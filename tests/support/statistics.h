#pragma once
// Statistical checks shared by the sampler and renderer tests: Pearson's
// chi-square with pooled cells and a Sidak-corrected significance level
// (as pbrt's bsdfs_test.cpp does), and the p-value it needs.

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace mcvr::test {

/// Regularized upper incomplete gamma Q(a, x), series or continued fraction.
inline double gammaQ(double a, double x) {
    if (x <= 0.0) return 1.0;
    const double lg = std::lgamma(a);
    if (x < a + 1.0) {
        double sum = 1.0 / a, term = sum;
        for (int n = 1; n < 10000; ++n) {
            term *= x / (a + n);
            sum += term;
            if (std::abs(term) < std::abs(sum) * 1e-15) break;
        }
        return 1.0 - sum * std::exp(-x + a * std::log(x) - lg);
    }
    double b = x + 1.0 - a, c = 1e300, d = 1.0 / b, h = d;
    for (int i = 1; i < 10000; ++i) {
        const double an = -i * (i - a);
        b += 2.0;
        d = an * d + b;
        if (std::abs(d) < 1e-300) d = 1e-300;
        c = b + an / c;
        if (std::abs(c) < 1e-300) c = 1e-300;
        d = 1.0 / d;
        const double delta = d * c;
        h *= delta;
        if (std::abs(delta - 1.0) < 1e-15) break;
    }
    return std::exp(-x + a * std::log(x) - lg) * h;
}

struct ChiSquareResult {
    double statistic = 0.0;
    int dof = 0;
    double pValue = 1.0;
    std::string describe() const {
        return "chi2 = " + std::to_string(statistic) + " with " + std::to_string(dof) +
               " dof, p = " + std::to_string(pValue);
    }
};

/// Pearson's test of observed counts against expected counts (same total).
/// Cells expecting fewer than `minExpected` are pooled into one cell.
inline ChiSquareResult chiSquare(const std::vector<double>& observed,
                                 const std::vector<double>& expected, double minExpected = 5.0) {
    ChiSquareResult r;
    double pooledObs = 0.0, pooledExp = 0.0;
    int cells = 0;
    for (size_t i = 0; i < observed.size(); ++i) {
        if (expected[i] < minExpected) {
            pooledObs += observed[i];
            pooledExp += expected[i];
            continue;
        }
        const double d = observed[i] - expected[i];
        r.statistic += d * d / expected[i];
        ++cells;
    }
    if (pooledExp > 0.0) {
        const double d = pooledObs - pooledExp;
        r.statistic += d * d / std::max(pooledExp, 1e-300);
        ++cells;
    }
    r.dof = std::max(cells - 1, 1);
    r.pValue = gammaQ(0.5 * r.dof, 0.5 * r.statistic);
    return r;
}

/// Per-test significance so that `tests` tests together keep level alpha.
inline double sidak(double alpha, int tests) { return 1.0 - std::pow(1.0 - alpha, 1.0 / tests); }

}  // namespace mcvr::test

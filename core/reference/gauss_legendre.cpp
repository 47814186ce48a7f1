#include "core/reference/gauss_legendre.h"

#include <cassert>
#include <cmath>
#include <numbers>

namespace mcvr {

QuadratureRule gaussLegendre(int n) {
    assert(n >= 1);
    QuadratureRule r;
    for (int i = 0; i < n; ++i) {
        // Newton on P_n from the Chebyshev guess; the recurrence gives P_n and P_n'.
        double z = std::cos(std::numbers::pi * (i + 0.75) / (n + 0.5)), dp = 1.0;
        for (int iter = 0; iter < 100; ++iter) {
            double p0 = 1.0, p1 = 0.0;
            for (int j = 1; j <= n; ++j) {
                const double p2 = p1;
                p1 = p0;
                p0 = ((2.0 * j - 1.0) * z * p1 - (j - 1.0) * p2) / j;
            }
            dp = n * (z * p0 - p1) / (z * z - 1.0);
            const double dz = p0 / dp;
            z -= dz;
            if (std::abs(dz) < 1e-15) break;
        }
        r.x.push_back(0.5 * (1.0 - z));
        r.w.push_back(1.0 / ((1.0 - z * z) * dp * dp));
    }
    return r;
}

}  // namespace mcvr

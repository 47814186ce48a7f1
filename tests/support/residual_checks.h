#pragma once
// The statistical check of a residual image against the exact one: block
// bias |z| < 4 on 16 x 16 blocks (block_bias.h), the image's own RMS
// estimate equal to the mean of its per-pixel standard errors, and, for
// Monte Carlo, the measured RMS error within 10 % of that estimate
// (quasi-Monte Carlo only below it).

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/image/image_metrics.h"
#include "core/render/residual_film.h"
#include "tests/support/block_bias.h"

namespace mcvr::test {

inline void expectUnbiasedResidualImage(const ResidualFilm& film, const std::vector<double>& exact,
                                        ImageSize size, SamplingMethod method) {
    const std::vector<float> image = film.intensity();
    const std::vector<double> se = film.standardErrors();
    for (const BlockZ& b : blockZScores(image, exact, se, size))
        EXPECT_LT(std::abs(b.z), 4.0) << methodName(method) << " block " << b.x << "," << b.y;
    const double measured = rmsDifferenceGray(image, exact, size);
    const double estimated = film.estimatedRmsGray();
    double square = 0.0;
    for (const double e : se) square += e * e;
    EXPECT_NEAR(estimated, grayScale(size) * std::sqrt(square / double(se.size())),
                1e-12 * estimated);
    if (method == SamplingMethod::MonteCarlo)
        EXPECT_NEAR(measured / estimated, 1.0, 0.1) << measured << " vs " << estimated;
    else
        EXPECT_LT(measured, 1.1 * estimated) << methodName(method);
}

}  // namespace mcvr::test

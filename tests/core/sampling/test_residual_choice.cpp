// --residual auto's choice: each candidate's D/F is the one its plan
// measures, its samples Eq. 17's residual analogue, and the choice the
// candidate of fewest bytes: residual on a smooth volume, plain on one of
// isolated spikes, whose coarse fit only smears them.

#include <gtest/gtest.h>

#include <cmath>

#include "core/sampling/residual_choice.h"
#include "tests/support/test_volumes.h"

namespace mcvr {
namespace {

PreprocessOptions tentOptions() {
    PreprocessOptions o;
    o.kernel = KernelType::Tent;
    o.samples = 4096;
    return o;
}

TEST(ResidualChoice, CandidatesAreTheirPlansCosts) {
    // A smooth field plus a little texture: every K predicts most of it.
    const auto volume = test::makeVolume(24, 20, 16, [](int64_t i, int64_t j, int64_t k) {
        return float(50.0 + 30.0 * std::sin(0.2 * double(i)) * std::cos(0.15 * double(j)) +
                     double(k) + double((i * 7 + j * 3 + k) % 5));
    });
    const PreprocessOptions options = tentOptions();
    const uint64_t plain = 1000000;
    const double perSample = 1.5;
    const ResidualChoice choice = chooseResidual(*volume, options, plain, perSample);
    ASSERT_EQ(choice.candidates.size(), 4u);
    EXPECT_EQ(choice.candidates[0].factor, 0);
    EXPECT_DOUBLE_EQ(choice.candidates[0].bytes, 1.5e6);
    for (size_t i = 1; i < 4; ++i) {
        const ResidualCandidate& c = choice.candidates[i];
        const ResidualPlan plan = planResidual(*volume, options, c.factor);
        const ResidualFields& r = *plan.header.residual;
        EXPECT_DOUBLE_EQ(c.share, r.residualMass() / r.densityMass) << c.factor;
        EXPECT_EQ(c.samples, uint64_t(std::ceil(double(plain) * c.share * c.share)));
        EXPECT_GT(c.coarseBytes, 12u);
        EXPECT_DOUBLE_EQ(c.bytes, double(c.samples) * perSample + double(c.coarseBytes));
        EXPECT_GE(c.bytes, choice.best().bytes);
    }
    ASSERT_GT(choice.chosen, 0u) << describeCandidate(choice.candidates[1]);
    ASSERT_TRUE(choice.plan.has_value());
    EXPECT_EQ(choice.plan->header.residual->factor, choice.best().factor);
    EXPECT_LT(choice.best().share, 0.2);
}

TEST(ResidualChoice, IsolatedSpikesKeepThePlainCloud) {
    const auto volume = test::makeVolume(32, 32, 32, [](int64_t i, int64_t j, int64_t k) {
        return (i % 9 == 4 && j % 11 == 5 && k % 7 == 3) ? 1000.0f : 0.0f;
    });
    const ResidualChoice choice = chooseResidual(*volume, tentOptions(), 1000000, 1.5);
    EXPECT_EQ(choice.chosen, 0u);
    EXPECT_FALSE(choice.plan.has_value());
    for (size_t i = 1; i < 4; ++i) EXPECT_GT(choice.candidates[i].share, 1.0);
}

TEST(ResidualChoice, EachFactorPlannedIsReported) {
    const auto volume = test::makeLumpyVolume(12, 10, 8);
    PreprocessOptions options = tentOptions();
    std::vector<double> seen;
    options.progress = [&](const std::string& phase, double f) {
        EXPECT_EQ(phase, "choose");
        seen.push_back(f);
    };
    chooseResidual(*volume, options, 1000, 1.5);
    EXPECT_EQ(seen, (std::vector<double>{1.0 / 3.0, 2.0 / 3.0, 1.0}));
}

}  // namespace
}  // namespace mcvr

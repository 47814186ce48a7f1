// The density parameters of the cloud and image queries: spelled as the
// command line's options, one transfer at a time, `tf` through the
// server's lookup, and part of the cloud's canonical form only when they
// map anything.

#include <gtest/gtest.h>

#include "protocol/cloud_query.h"
#include "protocol/density_query.h"
#include "protocol/image_query.h"
#include "protocol/parameter_error.h"

namespace mcvr::protocol {
namespace {

constexpr uint64_t kMax = uint64_t(1) << 26;

// The parameter a query is refused under, with the message.
std::pair<std::string, std::string> refusal(const Query& query) {
    try {
        parseCloudQuery(query, kMax);
    } catch (const ParameterError& e) {
        return {e.name(), e.what()};
    }
    ADD_FAILURE() << "accepted";
    return {};
}

TEST(DensityQuery, EachTransferAsTheCommandLineSpellsIt) {
    const DensityMapping hu = parseCloudQuery({{"density", "hu"}}, kMax).density;
    EXPECT_EQ(hu.transfer, DensityTransfer::Hounsfield);
    EXPECT_EQ(hu.muWater, kMuWater);
    EXPECT_EQ(hu.huFloor, kHuFloor);
    const DensityMapping tuned =
        parseCloudQuery({{"density", "hu"}, {"mu_water", "0.02"}, {"hu_floor", "-900"}}, kMax)
            .density;
    EXPECT_EQ(tuned.muWater, 0.02);
    EXPECT_EQ(tuned.huFloor, -900.0);

    const DensityMapping bone = parseCloudQuery({{"window", "bone"}}, kMax).density;
    EXPECT_EQ(bone.transfer, DensityTransfer::Window);
    EXPECT_EQ(bone.low, -500.0);
    EXPECT_EQ(bone.high, 1300.0);
    EXPECT_EQ(bone.label, "bone");
    const DensityMapping ramp =
        parseCloudQuery({{"window", "-160,240"}, {"rescale", "1,-1024"}}, kMax).density;
    EXPECT_EQ(ramp.low, -160.0);
    EXPECT_EQ(ramp.high, 240.0);
    EXPECT_EQ(ramp.rescale, (Rescale{1.0, -1024.0}));
    EXPECT_TRUE(parseCloudQuery({{"density", "values"}}, kMax).density.isIdentity());
    EXPECT_TRUE(parseCloudQuery({}, kMax).density.isIdentity());
}

TEST(DensityQuery, RefusalsNameTheParameter) {
    auto [name, text] = refusal({{"window", "bone"}, {"density", "hu"}});
    EXPECT_EQ(name, "density");
    EXPECT_NE(text.find("give one of density hu, window and tf"), std::string::npos) << text;
    std::tie(name, text) = refusal({{"window", "240,-160"}});
    EXPECT_EQ(name, "window");
    std::tie(name, text) = refusal({{"mu_water", "0.02"}});
    EXPECT_EQ(name, "mu_water");
    EXPECT_NE(text.find("parameters of density hu"), std::string::npos) << text;
    std::tie(name, text) = refusal({{"density", "x-ray"}});
    EXPECT_EQ(name, "density");
    std::tie(name, text) = refusal({{"rescale", "0,5"}});
    EXPECT_EQ(name, "rescale");
    std::tie(name, text) = refusal({{"tf", "bone"}});
    EXPECT_EQ(name, "tf");
    EXPECT_NE(text.find("holds no transfer functions"), std::string::npos) << text;
}

TEST(DensityQuery, TransferFunctionsComeFromTheLookup) {
    DensityMapping table;
    table.transfer = DensityTransfer::Table;
    table.points = {{0.0, 0.0}, {100.0, 2.0}};
    table.label = "ramp";
    std::string asked;
    const TransferLookup lookup = [&](const std::string& name) {
        asked = name;
        if (name != "ramp") throw Error("no transfer function '" + name + "'");
        return table;
    };
    EXPECT_EQ(parseCloudQuery({{"tf", "ramp"}}, kMax, lookup).density, table);
    EXPECT_EQ(asked, "ramp");
    try {
        parseCloudQuery({{"tf", "other"}}, kMax, lookup);
        ADD_FAILURE() << "accepted";
    } catch (const ParameterError& e) {
        EXPECT_EQ(e.name(), "tf");
        EXPECT_NE(std::string(e.what()).find("no transfer function 'other'"), std::string::npos);
    }
    EXPECT_THROW(parseCloudQuery({{"tf", "ramp"}, {"window", "bone"}}, kMax, lookup),
                 ParameterError);
}

TEST(DensityQuery, TheCanonicalFormChangesOnlyWhenValuesAreMapped) {
    const CloudParams plain = parseCloudQuery({}, kMax);
    EXPECT_EQ(plain.canonical().find("density"), std::string::npos);
    EXPECT_EQ(parseCloudQuery({{"density", "values"}}, kMax).canonical(), plain.canonical());
    const std::string bone = parseCloudQuery({{"window", "bone"}}, kMax).canonical();
    const std::string same = parseCloudQuery({{"window", "-500,1300"}}, kMax).canonical();
    EXPECT_EQ(bone, same) << "the label is not part of the identity";
    EXPECT_EQ(bone.rfind(plain.canonical(), 0), 0u) << bone;
    EXPECT_NE(bone, parseCloudQuery({{"window", "-500,1301"}}, kMax).canonical());
    EXPECT_FALSE(plain.needsVersion3());
    EXPECT_TRUE(parseCloudQuery({{"window", "bone"}}, kMax).needsVersion3());
}

TEST(DensityQuery, ImageQueriesTakeTheSameParameters) {
    const ImageQuery q = parseImageQuery({{"window", "lung"}, {"azimuth", "30"}}, "", ImageCaps{});
    EXPECT_EQ(q.density, parseWindow("lung", "window"));
    EXPECT_TRUE(parseImageQuery({}, "", ImageCaps{}).density.isIdentity());
    EXPECT_THROW(parseImageQuery({{"tf", "x"}}, "", ImageCaps{}), ParameterError);
    try {
        parseImageQuery({{"colour", "red"}}, "", ImageCaps{});
        ADD_FAILURE() << "accepted";
    } catch (const ParameterError& e) {
        EXPECT_NE(std::string(e.what()).find("window, tf, rescale"), std::string::npos) << e.what();
    }
}

}  // namespace
}  // namespace mcvr::protocol

// Density mappings: each transfer's values at and between its breakpoints,
// the window presets, the parsers' errors, the JSON form, and transfer
// function files.

#include <cmath>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/util/error.h"
#include "core/volume/density_choice.h"
#include "core/volume/density_mapping.h"
#include "volume_test_files.h"

namespace mcvr {
namespace {

using nlohmann::json;

DensityMapping hounsfield(double floor = kHuFloor) {
    DensityMapping m;
    m.transfer = DensityTransfer::Hounsfield;
    m.huFloor = floor;
    return m;
}

DensityMapping table(std::vector<TransferPoint> points) {
    DensityMapping m;
    m.transfer = DensityTransfer::Table;
    m.points = std::move(points);
    return m;
}

template <typename F>
std::string argumentErrorOf(F&& f) {
    try {
        f();
    } catch (const ArgumentError& e) {
        return e.what();
    }
    ADD_FAILURE() << "no ArgumentError";
    return "";
}

// Expects `m` to map each value to its density (exactly, but for rounding).
void expectMaps(const DensityMapping& m, std::initializer_list<std::pair<double, double>> pairs) {
    for (const auto& [value, density] : pairs)
        EXPECT_DOUBLE_EQ(m.map(value), density) << m.describe() << " at " << value;
}

void expectMentions(const std::string& message, std::initializer_list<std::string> parts) {
    for (const std::string& p : parts)
        EXPECT_NE(message.find(p), std::string::npos) << message << " lacks '" << p << "'";
}

TEST(DensityMapping, HounsfieldUnitsFollowPlastimatch) {
    const DensityMapping m = hounsfield();
    EXPECT_EQ(m.map(-1000.0), 0.0);
    EXPECT_EQ(m.map(-800.0), 0.0);  // at the floor
    EXPECT_NEAR(m.map(-799.0), kMuWater * 0.201, 1e-15);
    EXPECT_DOUBLE_EQ(m.map(0.0), kMuWater);
    EXPECT_DOUBLE_EQ(m.map(1000.0), 2.0 * kMuWater);
    // The floor at -1000 is the plain mu_water max(0, 1 + HU/1000).
    const DensityMapping plain = hounsfield(-1000.0);
    EXPECT_NEAR(plain.map(-900.0), 0.1 * kMuWater, 1e-15);
    EXPECT_EQ(plain.map(-1200.0), 0.0);
    EXPECT_EQ(kMuWater, 0.022);
}

TEST(DensityMapping, WindowRampsFromLowToHigh) {
    expectMaps(parseWindow("-100,300", "--window"),
               {{-1000, 0}, {-100, 0}, {100, 0.5}, {300, 1}, {3000, 1}});
}

TEST(DensityMapping, PresetsAreTheStandardCtWindows) {
    const auto window = [](const char* name) {
        const DensityMapping m = parseWindow(name, "--window");
        EXPECT_EQ(m.label, name);
        return std::pair(m.low, m.high);
    };
    EXPECT_EQ(window("bone"), std::pair(-500.0, 1300.0));        // W 1800, L 400
    EXPECT_EQ(window("soft-tissue"), std::pair(-160.0, 240.0));  // W 400, L 40
    EXPECT_EQ(window("lung"), std::pair(-1350.0, 150.0));        // W 1500, L -600
    EXPECT_EQ(windowPresets().size(), 3u);
}

TEST(DensityMapping, TableInterpolatesAndHoldsItsEnds) {
    expectMaps(table({{-500, 0.5}, {0, 0}, {1000, 2}}),
               {{-2000, 0.5}, {-250, 0.25}, {0, 0}, {250, 0.5}, {5000, 2}});
}

TEST(DensityMapping, RescaleComesFirst) {
    DensityMapping m = parseWindow("0,100", "--window");
    m.rescale = parseRescale("2,-1024", "--rescale");
    EXPECT_DOUBLE_EQ(m.map(537.0), 0.5);  // 2 * 537 - 1024 = 50
    DensityMapping values;
    values.rescale = {0.5, 10.0};
    EXPECT_EQ(values.map(-30.0), -5.0);  // no transfer: negative values stay for the check
    EXPECT_FALSE(values.isIdentity());
    EXPECT_TRUE(DensityMapping{}.isIdentity());
}

TEST(DensityMapping, ApplyEqualsMapOnEverySample) {
    std::vector<float> values;
    for (int i = -1500; i < 2500; i += 3) values.push_back(float(i) + 0.25f);
    values.resize(values.size() * 300, 0.0f);  // long enough to be split over the cores
    for (size_t i = 1334; i < values.size(); ++i) values[i] = values[i % 1334];
    DensityMapping rescaledHu = hounsfield();
    rescaledHu.rescale = {1.5, -200};
    for (const DensityMapping& m : {hounsfield(), rescaledHu, parseWindow("lung", "w"),
                                    table({{-1000, 0}, {-200, 1}, {400, 0.25}})}) {
        std::vector<float> mapped = values;
        m.apply(mapped);
        for (size_t i = 0; i < values.size(); ++i)
            ASSERT_EQ(mapped[i], float(m.map(values[i]))) << m.describe() << " at " << values[i];
    }
}

TEST(DensityMapping, ParsersNameTheOptionAndTheRemedy) {
    expectMentions(argumentErrorOf([] { parseWindow("300,100", "--window"); }),
                   {"--window", "LOW below HIGH"});
    expectMentions(argumentErrorOf([] { parseWindow("brain", "--window"); }),
                   {"--window", "'brain'", "bone", "soft-tissue", "lung"});
    expectMentions(argumentErrorOf([] { parseRescale("1", "--rescale"); }),
                   {"--rescale", "SLOPE,INTERCEPT"});
    expectMentions(argumentErrorOf([] { parseRescale("0,5", "--rescale"); }),
                   {"--rescale", "not 0"});
    expectMentions(argumentErrorOf([] { parseDensityName("mu", "--density"); }),
                   {"--density", "'mu'", "hu", "values"});
    EXPECT_EQ(parseDensityName("hu", "d"), DensityTransfer::Hounsfield);
    EXPECT_EQ(parseDensityName("values", "d"), DensityTransfer::None);
}

TEST(DensityMapping, JsonRoundTripsAndTheIdentityLeavesOutTheLabel) {
    DensityMapping rescaled = hounsfield(-900);
    rescaled.rescale = {1, -1024};
    rescaled.muWater = 0.02;
    for (const DensityMapping& m :
         {rescaled, parseWindow("bone", "w"), table({{0, 0}, {1.5, 2}}), DensityMapping{}}) {
        json j;
        toJson(j, m, true);
        EXPECT_EQ(densityFromJson(json::parse(j.dump()), "density"), m) << j.dump();
    }
    json j;
    toJson(j, rescaled, true);
    EXPECT_EQ(j.dump(), R"({"hu":{"floor":-900.0,"water":0.02},"rescale":[1.0,-1024.0]})");
    DensityMapping unlabelled = parseWindow("bone", "w");
    unlabelled.label.clear();
    EXPECT_EQ(identityText(parseWindow("bone", "w")), identityText(unlabelled));
    EXPECT_EQ(identityText(parseWindow("bone", "w")), R"({"window":[-500.0,1300.0]})");
    EXPECT_NE(identityText(parseWindow("bone", "w")), identityText(parseWindow("lung", "w")));
}

TEST(DensityMapping, JsonIsReadStrictly) {
    const auto error = [](const char* text) {
        return argumentErrorOf([&] { densityFromJson(json::parse(text), "density"); });
    };
    expectMentions(error(R"({"window":[1,2],"hu":{"water":0.02,"floor":-800}})"),
                   {"density", "one of"});
    expectMentions(error(R"({"windows":[1,2]})"), {"unknown field \"windows\""});
    expectMentions(error(R"({"window":[2,1]})"), {"LOW below HIGH"});
    expectMentions(error(R"({"window":[1]})"), {"\"window\"", "two numbers"});
    expectMentions(error(R"({"hu":{"water":0.02}})"), {"\"hu\"", "floor"});
    expectMentions(error(R"({"hu":{"water":-1,"floor":-800}})"), {"mu_water"});
    expectMentions(error(R"({"table":[[0,1],[0,2]]})"), {"increase strictly"});
    expectMentions(error(R"({"rescale":[0,1]})"), {"slope"});
    expectMentions(error(R"([1,2])"), {"JSON object"});
}

TEST(DensityMapping, TransferFunctionFiles) {
    test::TempDir dir;
    test::writeFile(dir / "bone.json", R"({"description": "bone only",
        "points": [[-1000, 0], [200, 0], [1200, 1.5]]})");
    const DensityMapping m = readTransferFunction((dir / "bone.json").string());
    EXPECT_EQ(m.transfer, DensityTransfer::Table);
    EXPECT_EQ(m.label, "bone.json");
    EXPECT_EQ(m.points.size(), 3u);
    EXPECT_DOUBLE_EQ(m.map(700.0), 0.75);

    const auto error = [&](const std::string& text) {
        test::writeFile(dir / "bad.json", text);
        return argumentErrorOf([&] { readTransferFunction((dir / "bad.json").string()); });
    };
    expectMentions(error("{points: 1}"), {"bad.json", "not a JSON transfer function"});
    expectMentions(error(R"({"points": [[0, 1]]})"), {"bad.json", "2 to 1024 points"});
    expectMentions(error(R"({"points": [[0, 1], [1, -1]]})"), {"bad.json", "densities >= 0"});
    expectMentions(error(R"({"points": [[0, 0], [1, 0]]})"), {"bad.json", "every density"});
    expectMentions(error(R"({"points": [[1, 1], [0, 2]]})"), {"bad.json", "increase strictly"});
    expectMentions(error(R"({"points": [[0, 1], [1, 2]], "colour": 3})"),
                   {"bad.json", "unknown field \"colour\""});
    expectMentions(argumentErrorOf([&] { readTransferFunction((dir / "none.json").string()); }),
                   {"none.json", "cannot open"});
}

TEST(DensityMapping, TransferFunctionFilesMayNotNestDeeply) {
    test::TempDir dir;
    test::writeFile(dir / "deep.json",
                    "{\"points\": " + std::string(200000, '[') + std::string(200000, ']') + "}");
    expectMentions(argumentErrorOf([&] { readTransferFunction((dir / "deep.json").string()); }),
                   {"deep.json", "nests too deeply"});
}

TEST(DensityChoice, OneRuleForEverySpelling) {
    EXPECT_TRUE(chooseDensity({}).isIdentity());
    DensityChoice hu;
    hu.density = "hu";
    hu.muWater = "0.02";
    EXPECT_EQ(chooseDensity(hu).transfer, DensityTransfer::Hounsfield);
    EXPECT_EQ(chooseDensity(hu).muWater, 0.02);

    DensityChoice window;
    window.window = "lung";
    window.density = "values";  // the default spelled out goes with a window
    window.rescale = "2,-1024";
    DensityMapping lung = parseWindow("lung", "--window");
    lung.rescale = {2.0, -1024.0};
    EXPECT_EQ(chooseDensity(window), lung);

    const DensityNames query{"density", "mu_water", "hu_floor", "window", "tf", "rescale"};
    DensityChoice both = window;
    both.density = "hu";
    expectMentions(argumentErrorOf([&] { chooseDensity(both, query); }),
                   {"give one of density hu, window and tf"});
    DensityChoice table;
    table.table = parseTransferFunction(R"({"points": [[0, 0], [1, 1]]})", "t.json");
    table.window = "bone";
    expectMentions(argumentErrorOf([&] { chooseDensity(table); }), {"--window and --tf"});
    DensityChoice floorAlone;
    floorAlone.huFloor = "-900";
    expectMentions(argumentErrorOf([&] { chooseDensity(floorAlone, query); }),
                   {"mu_water and hu_floor are parameters of density hu"});
    DensityChoice badName;
    badName.density = "bone";
    expectMentions(argumentErrorOf([&] { chooseDensity(badName, query); }),
                   {"density: 'bone'", "expected hu"});
}

}  // namespace
}  // namespace mcvr

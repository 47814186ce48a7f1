// The shading model of CONVENTIONS.md: one-sided Lambert with coloured
// lights, two-sided on request, ambient only where asked for and where
// there is no normal; the depth-cue formulas; the per-code table the
// renderer uses; scene files and their errors.

#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "core/shading/depth_cue.h"
#include "core/shading/lambert_shading.h"
#include "core/shading/normal_encoding.h"
#include "core/shading/render_mode.h"
#include "core/shading/scene_file.h"
#include "core/shading/shading_table.h"
#include "core/util/error.h"

namespace mcvr {
namespace {

ShadingScene twoLights() {
    ShadingScene s;
    s.lights = {{glm::dvec3(0, 0, -1), {1.0, 0.5, 0.0}}, {glm::dvec3(1, 0, 0), {0.0, 0.0, 2.0}}};
    return validatedScene(s);
}

TEST(LambertShading, OneSidedSumsClampedCosinesTimesColours) {
    const ShadingScene s = twoLights();
    const glm::dvec3 n = glm::normalize(glm::dvec3(1, 0, -1));
    const glm::dvec3 got = lambertShading(s, n);
    const double c = std::sqrt(0.5);
    EXPECT_NEAR(got.r, c, 1e-12);
    EXPECT_NEAR(got.g, 0.5 * c, 1e-12);
    EXPECT_NEAR(got.b, 2 * c, 1e-12);
    // Facing away from both lights: nothing, one-sided.
    EXPECT_EQ(lambertShading(s, glm::dvec3(0, 0, 1)) + lambertShading(s, glm::dvec3(-1, 0, 0)),
              glm::dvec3(0.0));
}

TEST(LambertShading, TwoSidedTakesTheAbsoluteCosine) {
    ShadingScene s = twoLights();
    s.twoSided = true;
    const glm::dvec3 n = glm::normalize(glm::dvec3(-1, 0, 1));
    EXPECT_LT(glm::length(lambertShading(s, n) - lambertShading(s, -n)), 1e-12);
    EXPECT_NEAR(lambertShading(s, n).b, 2 * std::sqrt(0.5), 1e-12);
}

TEST(LambertShading, AmbientIsAddedAndIsAllThereIsWithoutANormal) {
    ShadingScene s = twoLights();
    EXPECT_EQ(lambertShading(s, std::nullopt), glm::dvec3(0.0));
    s.ambient = {0.1, 0.2, 0.3};
    EXPECT_EQ(lambertShading(s, std::nullopt), s.ambient);
    EXPECT_LT(glm::length(lambertShading(s, glm::dvec3(0, 0, 1)) - s.ambient), 1e-15);
}

TEST(ShadingScene, ValidationNormalizesAndRefusesBadValues) {
    ShadingScene s;
    s.lights = {{glm::dvec3(0, 3, 4), glm::dvec3(1)}};
    EXPECT_NEAR(glm::length(validatedScene(s).lights[0].direction), 1.0, 1e-15);
    s.lights[0].direction = glm::dvec3(0);
    EXPECT_THROW(validatedScene(s), ArgumentError);
    s.lights[0] = {glm::dvec3(1, 0, 0), {1, -1, 0}};
    EXPECT_THROW(validatedScene(s), ArgumentError);
    s.lights.clear();
    s.ambient = {0, NAN, 0};
    EXPECT_THROW(validatedScene(s), ArgumentError);
    s.ambient = glm::dvec3(0);
    s.depthCue = {DepthCueKind::Exponential, -1.0};
    EXPECT_THROW(validatedScene(s), ArgumentError);
}

TEST(ShadingScene, DefaultLightsAreRedGreenBlueFromTheCameraSide) {
    const auto lights = defaultLights();
    ASSERT_EQ(lights.size(), 3u);
    for (int l = 0; l < 3; ++l) {
        EXPECT_NEAR(glm::length(lights[size_t(l)].direction), 1.0, 1e-15);
        EXPECT_NEAR(-lights[size_t(l)].direction.z, 1.0 / std::sqrt(3.0), 1e-12);
        glm::dvec3 unit(0.0);
        unit[l] = 1.0;
        EXPECT_EQ(lights[size_t(l)].color, unit);
    }
}

TEST(DepthCue, FormulasOfTheConventions) {
    const DepthCue off{}, linear{DepthCueKind::Linear, 1.0}, exp2{DepthCueKind::Exponential, 2.0};
    EXPECT_EQ(depthCueFactor(off, 0.3), 1.0);
    EXPECT_EQ(depthCueFactor(linear, -1.0), 1.0);
    EXPECT_EQ(depthCueFactor(linear, 0.0), 0.5);
    EXPECT_EQ(depthCueFactor(linear, 1.0), 0.0);
    EXPECT_EQ(depthCueFactor(linear, -1.5), 1.0);  // clamped
    EXPECT_EQ(depthCueFactor(linear, 1.5), 0.0);
    EXPECT_EQ(depthCueFactor(exp2, -1.0), 1.0);
    EXPECT_NEAR(depthCueFactor(exp2, 0.5), std::exp(-3.0), 1e-15);
    EXPECT_EQ(parseDepthCueKind("exp"), DepthCueKind::Exponential);
    EXPECT_THROW(parseDepthCueKind("fog"), ArgumentError);
}

TEST(RenderMode, NamesAndChannels) {
    for (RenderMode m : {RenderMode::XRay, RenderMode::Shaded, RenderMode::Depth})
        EXPECT_EQ(parseRenderMode(renderModeName(m)), m);
    EXPECT_EQ(renderModeChannels(RenderMode::Shaded), 3);
    EXPECT_EQ(renderModeChannels(RenderMode::Depth), 1);
    EXPECT_THROW(parseRenderMode("mip"), ArgumentError);
}

TEST(ShadingTable, EveryCodeHoldsTheShadingOfItsDecodedNormal) {
    ShadingScene s = twoLights();
    s.ambient = {0.05, 0.0, 0.1};
    const ShadingTable table(s);
    for (uint32_t code = 0; code < 65536; ++code) {
        const glm::dvec3 expected = lambertShading(s, decodeOct16(uint16_t(code)));
        for (int c = 0; c < 3; ++c)
            ASSERT_NEAR(table.entry(uint16_t(code))[c], expected[c], 1e-6) << code;
    }
    EXPECT_EQ(table.entry(kNoNormal)[2], 0.1f);
}

TEST(SceneFile, ParsesEveryField) {
    const ShadingScene s = parseSceneJson(R"({
        "lights": [{"direction": [0, 0, -2], "color": [1, 1, 1]}],
        "ambient": [0.1, 0.1, 0.1],
        "twoSided": true,
        "depthCue": {"kind": "exp", "strength": 1.5}})");
    ASSERT_EQ(s.lights.size(), 1u);
    EXPECT_EQ(s.lights[0].direction, glm::dvec3(0, 0, -1));
    EXPECT_EQ(s.ambient, glm::dvec3(0.1));
    EXPECT_TRUE(s.twoSided);
    EXPECT_EQ(s.depthCue.kind, DepthCueKind::Exponential);
    EXPECT_EQ(s.depthCue.strength, 1.5);
    const ShadingScene defaults = parseSceneJson("{}");
    EXPECT_EQ(defaults.lights.size(), 3u);
    EXPECT_EQ(defaults.ambient, glm::dvec3(0.0));
    EXPECT_EQ(defaults.depthCue.kind, DepthCueKind::Off);
}

TEST(SceneFile, ErrorsNameTheFieldAndTheValue) {
    const std::pair<const char*, const char*> cases[] = {
        {"[1]", "JSON object"},
        {"{\"light\": []}", "\"light\""},
        {"{\"lights\": [{\"direction\": [0, 0], \"color\": [1, 1, 1]}]}", "lights[0].direction"},
        {"{\"lights\": [{\"direction\": [0, 0, 1]}]}", "lights[0]"},
        {"{\"lights\": [{\"direction\": [0, 0, 0], \"color\": [1, 1, 1]}]}", "light 1"},
        {"{\"ambient\": [1, \"a\", 1]}", "ambient"},
        {"{\"twoSided\": 1}", "twoSided"},
        {"{\"depthCue\": {\"kind\": \"fog\"}}", "depthCue.kind"},
        {"{\"depthCue\": {\"strength\": -1}}", "strength"},
        {"{", "not valid JSON"},
    };
    for (const auto& [text, mention] : cases) {
        try {
            parseSceneJson(text, "scene.json");
            ADD_FAILURE() << text << " was accepted";
        } catch (const ArgumentError& e) {
            EXPECT_NE(std::string(e.what()).find(mention), std::string::npos)
                << text << ": " << e.what();
            EXPECT_NE(std::string(e.what()).find("scene.json"), std::string::npos) << e.what();
        }
    }
    EXPECT_THROW(readSceneFile("/nonexistent/scene.json"), ArgumentError);
}

}  // namespace
}  // namespace mcvr

#include "core/shading/scene_file.h"

#include <cmath>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/util/error.h"

namespace mcvr {
namespace {

using nlohmann::json;

[[noreturn]] void bad(const std::string& name, const std::string& field, const json& v,
                      const std::string& expected) {
    throw ArgumentError(name + ": field \"" + field + "\" is " + v.dump() + "; expected " +
                        expected);
}

glm::dvec3 readTriple(const std::string& name, const std::string& field, const json& v) {
    if (!v.is_array() || v.size() != 3) bad(name, field, v, "an array of three numbers");
    glm::dvec3 r;
    for (int c = 0; c < 3; ++c) {
        if (!v[size_t(c)].is_number() || !std::isfinite(v[size_t(c)].get<double>()))
            bad(name, field, v, "an array of three finite numbers");
        r[c] = v[size_t(c)].get<double>();
    }
    return r;
}

void checkKeys(const std::string& name, const std::string& where, const json& object,
               std::initializer_list<const char*> known) {
    for (const auto& [key, value] : object.items()) {
        bool ok = false;
        for (const char* k : known) ok |= key == k;
        if (ok) continue;
        std::string list;
        for (const char* k : known) list += (list.empty() ? "\"" : ", \"") + std::string(k) + "\"";
        throw ArgumentError(name + ": unknown field \"" + where + key + "\"; expected " + list);
    }
}

Light readLight(const std::string& name, size_t index, const json& v) {
    const std::string field = "lights[" + std::to_string(index) + "]";
    if (!v.is_object()) bad(name, field, v, "an object with \"direction\" and \"color\"");
    checkKeys(name, field + ".", v, {"direction", "color"});
    if (!v.contains("direction") || !v.contains("color"))
        bad(name, field, v, "an object with \"direction\" and \"color\"");
    return {readTriple(name, field + ".direction", v["direction"]),
            readTriple(name, field + ".color", v["color"])};
}

DepthCue readDepthCue(const std::string& name, const json& v) {
    if (!v.is_object()) bad(name, "depthCue", v, "an object with \"kind\" and \"strength\"");
    checkKeys(name, "depthCue.", v, {"kind", "strength"});
    DepthCue cue;
    if (v.contains("kind")) {
        if (!v["kind"].is_string())
            bad(name, "depthCue.kind", v["kind"], "\"linear\", \"exp\" or \"off\"");
        try {
            cue.kind = parseDepthCueKind(v["kind"].get<std::string>());
        } catch (const ArgumentError&) {
            bad(name, "depthCue.kind", v["kind"], "\"linear\", \"exp\" or \"off\"");
        }
    }
    if (v.contains("strength")) {
        if (!v["strength"].is_number())
            bad(name, "depthCue.strength", v["strength"], "a number >= 0");
        cue.strength = v["strength"].get<double>();
    }
    return cue;
}

}  // namespace

ShadingScene parseSceneJson(const std::string& text, const std::string& name) {
    json j;
    try {
        j = json::parse(text);
    } catch (const json::exception& e) {
        throw ArgumentError(name + " is not valid JSON: " + e.what());
    }
    if (!j.is_object()) throw ArgumentError(name + ": expected a JSON object, found " + j.dump());
    checkKeys(name, "", j, {"lights", "ambient", "twoSided", "depthCue"});
    ShadingScene scene;
    scene.lights = defaultLights();
    if (j.contains("lights")) {
        const json& lights = j["lights"];
        if (!lights.is_array()) bad(name, "lights", lights, "an array of lights");
        scene.lights.clear();
        for (size_t l = 0; l < lights.size(); ++l)
            scene.lights.push_back(readLight(name, l, lights[l]));
    }
    if (j.contains("ambient")) scene.ambient = readTriple(name, "ambient", j["ambient"]);
    if (j.contains("twoSided")) {
        if (!j["twoSided"].is_boolean()) bad(name, "twoSided", j["twoSided"], "true or false");
        scene.twoSided = j["twoSided"].get<bool>();
    }
    if (j.contains("depthCue")) scene.depthCue = readDepthCue(name, j["depthCue"]);
    try {
        return validatedScene(scene);
    } catch (const ArgumentError& e) {
        throw ArgumentError(name + ": " + e.what());
    }
}

ShadingScene readSceneFile(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in)
        throw ArgumentError("cannot read scene file " + path.string() +
                            ": check that it exists and is readable");
    std::ostringstream text;
    text << in.rdbuf();
    return parseSceneJson(text.str(), "scene file " + path.string());
}

}  // namespace mcvr

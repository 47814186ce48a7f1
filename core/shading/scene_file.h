#pragma once
// Shading scenes as JSON, for `render --scene FILE`:
//
//   {
//     "lights": [ {"direction": [-1, 1, -1], "color": [1, 0, 0]}, ... ],
//     "ambient": [0.05, 0.05, 0.05],
//     "twoSided": false,
//     "depthCue": {"kind": "linear" | "exp" | "off", "strength": 2}
//   }
//
// Every field is optional (a missing "lights" means the default lights, a
// missing "ambient" none); unknown fields are errors, so that a misspelt
// one is not silently ignored.

#include <filesystem>
#include <string>

#include "core/shading/shading_scene.h"

namespace mcvr {

/// Parses scene JSON text; `name` stands for its source in messages. Throws
/// ArgumentError naming the field, the value found and what was expected.
ShadingScene parseSceneJson(const std::string& text, const std::string& name = "scene");

/// Reads and parses a scene file. Throws ArgumentError when it cannot be
/// read or does not parse.
ShadingScene readSceneFile(const std::filesystem::path& path);

}  // namespace mcvr

#pragma once
// The shading factor of every possible stored normal. Lights are
// directional, so s_c depends on the normal's 16-bit code alone: the
// renderer looks each sample's factors up in this table (1 MiB) instead of
// decoding its normal and lighting it. An entry is four floats, the three
// factors and a 1, so that one vector load fetches it and the 1
// counts the sample.

#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>

#include "core/shading/shading_scene.h"

namespace mcvr {

class ShadingTable {
  public:
    /// Entries for all 65536 codes of "normal_oct16" (kNoNormal and the
    /// other codes with a byte of 255 hold the ambient term) under `scene`,
    /// which is validated first (validatedScene).
    explicit ShadingTable(const ShadingScene& scene);

    /// s_R, s_G, s_B of `code`, as float (then 1).
    const float* entry(uint16_t code) const { return &values_[4 * size_t(code)]; }
    /// The 4 * 65536 floats, code-major.
    const float* data() const { return values_.data(); }

  private:
    std::vector<float> values_;
};

}  // namespace mcvr

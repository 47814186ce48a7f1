#pragma once
// The registry of per-sample attributes a cloud may carry besides positions
// (normals for shading, gradient magnitude). A name fixes the byte size, so a
// reader can walk a chunk's payload without knowing what the bytes mean.

#include <string>
#include <string_view>
#include <vector>

namespace mcvr {

/// The normals shaded images are drawn from (core/shading/normal_pass.h
/// writes them; normal_encoding.h holds the 16-bit octahedral code).
inline constexpr const char* kNormalAttribute = "normal_oct16";

/// Bytes per sample of a known attribute:
///   "normal_oct16"  2  octahedral unit normal, 8 + 8 bits
///   "normal_oct32"  4  octahedral unit normal, 16 + 16 bits (little-endian)
///   "gradmag_f16"   2  gradient magnitude, IEEE half float (little-endian)
/// Throws CloudError naming the known attributes for any other name.
int attributeBytes(std::string_view name);

/// Whether `name` is in the registry.
bool isKnownAttribute(std::string_view name);

/// Every known attribute name, in registry order.
std::vector<std::string> knownAttributes();

}  // namespace mcvr

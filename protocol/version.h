#pragma once
// The stream protocol's version, its magic numbers and the compatibility
// rule, which no later version may change: a client opens with `hello`
// naming the one version it speaks; the server answers `welcome` in that
// version if it speaks it, and otherwise `version_mismatch` and closes.
// `hello` and `version_mismatch` are frozen in their version-1 shape, so
// that peers of any two versions can always tell each other what is wrong.

#include <cstdint>
#include <string>
#include <string_view>

namespace mcvr::protocol {

/// The version this build speaks, and the oldest one it still speaks.
/// Versions are additive: version N + 1 may add message types, frame types,
/// fields and enumeration values, never change what version N meant, and a
/// peer never sends anything the connection's version lacks.
/// Version 2 adds the cloud parameters "normals" and "image" of `stream`;
/// version 3 adds "density", the mapping from the volume's values to
/// densities, "residual" and the coarse frame (chunk_frame.h); version 4
/// the preview frame, sent before a residual cloud's coarse frame, and
/// coarse frames whose section is in byte planes ("CRS2",
/// core/cloud/coarse_section.h), which version 3 gets as "CRSE".
inline constexpr int kProtocolVersion = 4;
inline constexpr int kMinProtocolVersion = 1;
/// The version binary frames carry: their layout has not changed since
/// version 1, so they say 1 and peers of every version read them.
inline constexpr int kFrameVersion = 1;

/// Carried by `hello` and `welcome`: a WebSocket peer that is not an mcvr
/// stream (a browser, a scanner) is told so rather than misread.
inline constexpr std::string_view kHelloMagic = "mcvr-stream";

/// First four bytes of every binary frame.
inline constexpr std::string_view kFrameMagic = "MCVF";
/// kFrameMagic as its four bytes read as a little-endian u32.
inline constexpr uint32_t kFrameMagicLE = 0x4656434Du;

/// Whether this build speaks protocol `version`.
constexpr bool isSupportedVersion(int64_t version) {
    return version >= kMinProtocolVersion && version <= kProtocolVersion;
}

/// "1" or "1..3": the versions this build speaks, for messages.
std::string supportedVersionsText();

/// What a server tells a client that speaks `clientVersion`, which it does
/// not speak: the versions on each side and which side to upgrade.
std::string versionMismatchText(int64_t clientVersion);

}  // namespace mcvr::protocol

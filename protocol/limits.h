#pragma once
// Every cap the protocol puts on what a peer may send, in one place: the
// decoders check each size against these before they allocate, and the
// README's limits table is this file.

#include <cstdint>

#include "core/cloud/cloud_format.h"
#include "core/render/view.h"

namespace mcvr::protocol {

/// A client's control messages are small; 64 KiB leaves room for long names.
inline constexpr uint32_t kMaxClientMessageBytes = 64u << 10;
/// A server's `cloud` message carries a cloud header of up to
/// kMaxHeaderJsonBytes; the rest of it is a few hundred bytes.
inline constexpr uint32_t kMaxServerMessageBytes = kMaxHeaderJsonBytes + (64u << 10);
/// Nesting depth of arrays and objects in any control message. The deepest
/// version-1 field is four levels down; headers may carry extra fields.
inline constexpr int kMaxJsonDepth = 32;

/// Longest client name in `hello`, server name in `welcome`, volume name in
/// `stream`, and message text in `error` and `version_mismatch`.
inline constexpr uint32_t kMaxPeerNameBytes = 128;
inline constexpr uint32_t kMaxVolumeNameBytes = 255;
inline constexpr uint32_t kMaxMessageTextBytes = 4096;

/// Sample counts and indices: the same cap as a cloud header's sampleCount.
inline constexpr uint64_t kMaxSamples = uint64_t(1) << 48;

/// The frame interval a client may ask for, in milliseconds: shorter than
/// 10 ms is below what a round trip allows; longer than 60 s is no stream.
inline constexpr double kMinTargetIntervalMs = 10.0;
inline constexpr double kMaxTargetIntervalMs = 60000.0;
inline constexpr double kDefaultTargetIntervalMs = 250.0;

/// Image sides in a target-error stopping rule (the renderer's own cap).
inline constexpr int kMaxStopImageSide = kMaxImageSide;
/// Target RMS error in gray levels: below 1/1000 the Eq. 17 budget exceeds
/// any cloud; above 256 every image meets it.
inline constexpr double kMinTargetErrorGray = 1e-3;
inline constexpr double kMaxTargetErrorGray = 256.0;
/// Brightness B of Eq. 15 in a stopping rule. B = 256 already maps the
/// average pixel far past white, and keeps Eq. 17's budget, (WH - 1) B^2 L^2,
/// under 2^60 at the largest image.
inline constexpr double kMinBrightness = 1e-6;
inline constexpr double kMaxBrightness = 256.0;

/// Largest frame payload any decoder accepts, whatever its configuration,
/// and the default a decoder uses. A frame holds whole chunks, so the cap
/// exceeds the largest chunk a cloud may have (2^24 samples of float32
/// positions and every attribute, 20 bytes a sample: 320 MiB); the default
/// holds 64 K-sample chunks by the hundred.
inline constexpr uint32_t kMaxFramePayloadBytes = 1u << 30;
inline constexpr uint32_t kDefaultFramePayloadBytes = 64u << 20;
/// Smallest payload limit a client may ask for in `stream`.
inline constexpr uint32_t kMinFramePayloadBytes = 4u << 10;
/// Chunks in one frame.
inline constexpr uint32_t kMaxChunksPerFrame = 1u << 16;
/// Frames a server keeps unacknowledged per connection (DESIGN.md's rate control).
inline constexpr uint32_t kDefaultMaxUnackedFrames = 2;
inline constexpr uint32_t kMaxUnackedFramesCap = 64;

}  // namespace mcvr::protocol

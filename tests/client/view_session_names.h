#pragma once
// The names the client's end-to-end tests speak in: the protocol's messages,
// the view session's types, and the size of the cloud their servers stream.

#include <cstdint>

#include "client/view_session.h"

namespace mcvr::test {

using namespace protocol;
using client::ProgressiveView;
using client::SessionResult;
using client::StreamRequest;
using client::ViewSession;
using client::ViewSettings;

/// The test cloud's samples: enough chunks for several frames.
inline constexpr uint64_t kCloudSamples = uint64_t(1) << 20;

}  // namespace mcvr::test

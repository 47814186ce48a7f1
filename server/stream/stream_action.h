#pragma once
// What a stream's protocol machine asks its connection to do: write one
// message (a JSON text or a chunk frame), begin the WebSocket close
// handshake, or drop the connection. The adapter performs them in order.

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <variant>
#include <vector>

#include "protocol/chunk_frame.h"

namespace mcvr::server {

/// One message for the client: a control message's text, or a frame's
/// header and the whole chunks of the cloud file it carries.
struct OutgoingMessage {
    bool frame = false;
    std::string text;
    std::array<uint8_t, protocol::kFrameHeaderBytes> head{};
    std::vector<uint8_t> payload;
    uint64_t chunks = 0, samples = 0;  ///< in the frame

    /// Header and payload bytes of a frame; 0 for a text.
    uint64_t frameBytes() const { return frame ? head.size() + payload.size() : 0; }
};

/// Write `message` (a text when it is no frame). One write is asked for at
/// a time; its end is reported with StreamMachine::onWritten. The message
/// is shared so that its buffers outlive the write, whatever the machine
/// drops meanwhile.
struct WriteMessage {
    std::shared_ptr<const OutgoingMessage> message;
};

/// Begin the close handshake (close code 1000, normal); its end, clean or
/// not, is reported with StreamMachine::onCloseDone.
struct CloseHandshake {};

/// Shut the connection now, for `reason` (HttpMetrics' close reasons): the
/// machine has counted and logged it and wants no more events.
struct Disconnect {
    std::string reason;
    std::string detail;
};

using StreamAction = std::variant<WriteMessage, CloseHandshake, Disconnect>;
using StreamActions = std::vector<StreamAction>;

}  // namespace mcvr::server

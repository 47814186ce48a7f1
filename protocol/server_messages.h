#pragma once
// The JSON control messages a server sends (WebSocket text messages), the
// counterpart of client_messages.h, parsed by the client just as strictly.

#include <cstdint>
#include <string>
#include <string_view>
#include <variant>

#include <nlohmann/json_fwd.hpp>

#include "core/cloud/cloud_header.h"
#include "protocol/limits.h"
#include "protocol/protocol_error.h"
#include "protocol/version.h"

namespace mcvr::protocol {

/// What the server accepts and does on this connection, so that a client
/// can size its buffers and requests.
struct ServerLimits {
    uint32_t maxFrameBytes = kDefaultFramePayloadBytes;  ///< largest payload it sends
    uint32_t maxMessageBytes = kMaxClientMessageBytes;   ///< largest control message it reads
    uint32_t maxUnackedFrames = kDefaultMaxUnackedFrames;
    double minIntervalMs = kMinTargetIntervalMs;
    double maxIntervalMs = kMaxTargetIntervalMs;
    double idleTimeoutS = 30.0;  ///< a connection silent this long is closed
    bool operator==(const ServerLimits&) const = default;
};

/// "welcome": the answer to a "hello" in a version the server speaks.
struct Welcome {
    int64_t protocol = kProtocolVersion;  ///< the client's version, which the connection speaks
    std::string server;                   ///< name and version, printable ASCII
    ServerLimits limits;
    bool operator==(const Welcome&) const = default;
};

/// "version_mismatch": the answer to a "hello" in a version the server
/// does not speak; the server closes the connection after it. Its shape is
/// frozen (see version.h).
struct VersionMismatch {
    int64_t clientProtocol = 0;
    int64_t minProtocol = kMinProtocolVersion;
    int64_t maxProtocol = kProtocolVersion;
    std::string message;  ///< what to upgrade, for the user

    /// The reply of this build to a client speaking `clientProtocol`.
    static VersionMismatch forClient(int64_t clientProtocol);
    bool operator==(const VersionMismatch&) const = default;
};

/// "cloud": the cloud a "stream" request resolved to, sent before its
/// first frame. The chunk fields ("chunks": count, samples) repeat what the
/// header implies, so that a client checks both agree before it decodes.
struct CloudDescription {
    CloudHeader header;        ///< as core/cloud's to_json writes it
    uint64_t firstSample = 0;  ///< where the stream starts (a chunk boundary)
    /// Where it ends under the current stopping rule: samples
    /// [firstSample, endSample) follow, in whole chunks, unless the rule
    /// changes or the client stops.
    uint64_t endSample = 0;
};

/// What a cloud job is doing while the client waits for its cloud.
enum class ProgressPhase {
    Queued,  ///< "queued": waiting for a preprocessing slot
    Scan,    ///< "scan": first pass over the volume (slice masses, hash)
    Sample,  ///< "sample": placing the samples
    Write,   ///< "write": storing the cloud in the cache
};
std::string_view phaseName(ProgressPhase phase);
ProgressPhase parsePhase(std::string_view name);

/// "progress": preprocessing progress; any number of them precede "cloud".
struct Progress {
    ProgressPhase phase = ProgressPhase::Queued;
    double fraction = 0.0;  ///< of the phase, in [0, 1]
    bool operator==(const Progress&) const = default;
};

/// Why a stream ended.
enum class DoneReason {
    StopRuleMet,  ///< "stop_rule": the stopping rule's budget was sent
    EndOfCloud,   ///< "end_of_cloud": every sample of the cloud was sent
    Stopped,      ///< "stopped": the client sent "stop"
};
std::string_view reasonName(DoneReason reason);
DoneReason parseReason(std::string_view name);

/// "done": the stream has ended; no frame follows. The client may send a
/// new "stream" (for instance from `samples` on) or close.
struct Done {
    DoneReason reason = DoneReason::EndOfCloud;
    uint64_t samples = 0;  ///< one past the last sample sent
    bool operator==(const Done&) const = default;
};

/// "error": a request failed; the text is for the user. After an error
/// about the connection itself (bad_message, limit_exceeded, timeout,
/// shutting_down) the server closes it.
struct ErrorMessage {
    ErrorCode code = ErrorCode::Internal;
    std::string message;  ///< cut to kMaxMessageTextBytes when sent
    bool operator==(const ErrorMessage&) const = default;
};

using ServerMessage =
    std::variant<Welcome, VersionMismatch, CloudDescription, Progress, Done, ErrorMessage>;

/// The message's "type" ("welcome", "version_mismatch", "cloud", ...).
std::string_view messageType(const ServerMessage& message);

/// Parses one server message of at most kMaxServerMessageBytes. Throws
/// ProtocolError naming the message type, the field and what was expected.
ServerMessage parseServerMessage(std::string_view text);

/// The message's JSON text.
std::string serialize(const ServerMessage& message);

void to_json(nlohmann::json& j, const ServerLimits& m);
void to_json(nlohmann::json& j, const Welcome& m);
void to_json(nlohmann::json& j, const VersionMismatch& m);
void to_json(nlohmann::json& j, const CloudDescription& m);
void to_json(nlohmann::json& j, const Progress& m);
void to_json(nlohmann::json& j, const Done& m);
void to_json(nlohmann::json& j, const ErrorMessage& m);

void from_json(const nlohmann::json& j, ServerLimits& m);
void from_json(const nlohmann::json& j, Welcome& m);
void from_json(const nlohmann::json& j, VersionMismatch& m);
void from_json(const nlohmann::json& j, CloudDescription& m);
void from_json(const nlohmann::json& j, Progress& m);
void from_json(const nlohmann::json& j, Done& m);
void from_json(const nlohmann::json& j, ErrorMessage& m);

}  // namespace mcvr::protocol

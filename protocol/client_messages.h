#pragma once
// The JSON control messages a client sends (WebSocket text messages). Each
// is an object whose "type" names it; the field tables are in README.md.
// parseClientMessage is strict: a missing field, a wrong type, a value out
// of range or a field it does not know is a ProtocolError naming the field.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <variant>

#include <nlohmann/json_fwd.hpp>

#include "protocol/cloud_id.h"
#include "protocol/cloud_params.h"
#include "protocol/limits.h"
#include "protocol/stop_rule.h"
#include "protocol/version.h"

namespace mcvr::protocol {

/// "hello": the first message on a connection.
struct Hello {
    int64_t protocol = kProtocolVersion;
    std::string client;  ///< name and version, printable ASCII ("mcvr-client/0.1.0")
    bool operator==(const Hello&) const = default;
};

/// Which cloud to stream: by content hash, by volume and parameters, or by
/// both (a resuming client sends both, so that a volume changed on the
/// server since is an error rather than a mix of two clouds).
struct CloudRequest {
    std::optional<CloudId> id;
    std::optional<CloudParams> params;
    bool operator==(const CloudRequest&) const = default;
};

/// "stream": send the cloud from `firstSample` (0, or where a dropped
/// connection left off; a chunk boundary) until the stopping rule is met.
struct Stream {
    CloudRequest cloud;
    uint64_t firstSample = 0;
    double targetIntervalMs = kDefaultTargetIntervalMs;  ///< aim for a frame this often
    StopRule stop = SampleCountStop{kMaxSamples};
    uint32_t maxFrameBytes = kDefaultFramePayloadBytes;  ///< the client's frame payload cap
    bool operator==(const Stream&) const = default;
};

/// "ack": the frame with sequence number `sequence` has been accumulated.
struct Ack {
    uint64_t sequence = 0;  ///< of the frame acknowledged
    uint64_t samples = 0;   ///< samples accumulated in all: the first one still needed
    uint64_t bytes = 0;     ///< binary frame bytes received on this connection
    bool operator==(const Ack&) const = default;
};

/// "pause": send no more frames until "resume".
struct Pause {
    bool operator==(const Pause&) const = default;
};
/// "resume": continue after "pause".
struct Resume {
    bool operator==(const Resume&) const = default;
};
/// "set_stop": replace the stopping rule of the current stream.
struct SetStop {
    StopRule stop;
    bool operator==(const SetStop&) const = default;
};
/// "stop": end the stream now; the server answers "done" with reason "stopped".
struct Stop {
    bool operator==(const Stop&) const = default;
};

using ClientMessage = std::variant<Hello, Stream, Ack, Pause, Resume, SetStop, Stop>;

/// The message's "type" ("hello", "stream", ...).
std::string_view messageType(const ClientMessage& message);

/// Parses one client message of at most kMaxClientMessageBytes. A "hello"
/// naming a version this build does not speak is returned with only
/// `protocol` (and `client` when it is valid) read, whatever its other
/// fields: its answer is "version_mismatch", not an error about fields a
/// newer version added. Throws ProtocolError naming the message type, the
/// field and what was expected.
ClientMessage parseClientMessage(std::string_view text);

/// The message's JSON text.
std::string serialize(const ClientMessage& message);

/// Whether `name` can name a volume: 1 to kMaxVolumeNameBytes bytes, no
/// '/', '\\' or control characters, not starting with '.', so that it never
/// reaches outside the server's data folder.
bool isValidVolumeName(std::string_view name);

void to_json(nlohmann::json& j, const Hello& m);
void to_json(nlohmann::json& j, const CloudRequest& m);
void to_json(nlohmann::json& j, const Stream& m);
void to_json(nlohmann::json& j, const Ack& m);
void to_json(nlohmann::json& j, const Pause& m);
void to_json(nlohmann::json& j, const Resume& m);
void to_json(nlohmann::json& j, const SetStop& m);
void to_json(nlohmann::json& j, const Stop& m);

void from_json(const nlohmann::json& j, Hello& m);
void from_json(const nlohmann::json& j, CloudRequest& m);
void from_json(const nlohmann::json& j, Stream& m);
void from_json(const nlohmann::json& j, Ack& m);
void from_json(const nlohmann::json& j, Pause& m);
void from_json(const nlohmann::json& j, Resume& m);
void from_json(const nlohmann::json& j, SetStop& m);
void from_json(const nlohmann::json& j, Stop& m);

}  // namespace mcvr::protocol

#include "protocol/server_messages.h"

#include <nlohmann/json.hpp>

#include "core/cloud/chunk_schedule.h"
#include "protocol/chunk_layout.h"
#include "protocol/cloud_id.h"
#include "protocol/message_dispatch.h"

namespace mcvr::protocol {

template <>
struct MessageName<Welcome> {
    static constexpr std::string_view value = "welcome";
};
template <>
struct MessageName<VersionMismatch> {
    static constexpr std::string_view value = "version_mismatch";
};
template <>
struct MessageName<CloudDescription> {
    static constexpr std::string_view value = "cloud";
};
template <>
struct MessageName<Progress> {
    static constexpr std::string_view value = "progress";
};
template <>
struct MessageName<Done> {
    static constexpr std::string_view value = "done";
};
template <>
struct MessageName<ErrorMessage> {
    static constexpr std::string_view value = "error";
};

namespace {

constexpr NameTable<ProgressPhase, 4> kPhases = {{
    {ProgressPhase::Queued, "queued"},
    {ProgressPhase::Scan, "scan"},
    {ProgressPhase::Sample, "sample"},
    {ProgressPhase::Write, "write"},
}};

constexpr NameTable<DoneReason, 3> kReasons = {{
    {DoneReason::StopRuleMet, "stop_rule"},
    {DoneReason::EndOfCloud, "end_of_cloud"},
    {DoneReason::Stopped, "stopped"},
}};

// The first `maxBytes` bytes of `text`, never cutting a UTF-8 sequence.
std::string cutText(const std::string& text, size_t maxBytes) {
    if (text.size() <= maxBytes) return text;
    size_t n = maxBytes;
    while (n > 0 && (static_cast<unsigned char>(text[n]) & 0xC0) == 0x80) --n;
    return text.substr(0, n);
}

void checkMagic(ObjectReader& r) {
    const json& magic = r.required("magic");
    if (!magic.is_string() || magic.get_ref<const std::string&>() != kHelloMagic)
        r.bad("magic", magic, inQuotes(kHelloMagic) + ": the peer is no mcvr server");
}

// The header as the core reads it; its errors become this message's.
CloudHeader readHeader(ObjectReader& r) {
    const json& j = r.required("header");
    try {
        return j.get<CloudHeader>();
    } catch (const CloudError& e) {
        r.fail("field \"header\" is not a valid cloud header: " + shownText(e.what(), 400));
    } catch (const json::exception& e) {
        r.fail("field \"header\" is not a valid cloud header: " + shownText(e.what(), 400));
    }
}

void expectEqual(ObjectReader& r, std::string_view field, uint64_t found, uint64_t implied) {
    if (found != implied)
        r.fail("field \"" + std::string(field) + "\" is " + std::to_string(found) +
               " but the header implies " + std::to_string(implied));
}

void readChunkLayout(ObjectReader chunks, const CloudHeader& h) {
    expectEqual(chunks, "chunks.count", chunks.count("count", 0, UINT64_MAX), chunkCount(h));
    expectEqual(chunks, "chunks.samples", chunks.count("samples", 1, kMaxChunkSamples),
                h.chunkSamples);
    chunks.finish();
}

}  // namespace

std::string_view phaseName(ProgressPhase phase) {
    return nameIn(kPhases, phase);
}
ProgressPhase parsePhase(std::string_view name) {
    return valueIn(kPhases, name, "phase");
}
std::string_view reasonName(DoneReason reason) {
    return nameIn(kReasons, reason);
}
DoneReason parseReason(std::string_view name) {
    return valueIn(kReasons, name, "reason");
}

VersionMismatch VersionMismatch::forClient(int64_t clientProtocol) {
    VersionMismatch m;
    m.clientProtocol = clientProtocol;
    m.message = versionMismatchText(clientProtocol);
    return m;
}

std::string_view messageType(const ServerMessage& message) {
    return variantMessageType(message);
}

ServerMessage parseServerMessage(std::string_view text) {
    return parseMessage<ServerMessage>(text, kMaxServerMessageBytes, "server message");
}

std::string serialize(const ServerMessage& message) {
    return serializeMessage(message);
}

void to_json(json& j, const ServerLimits& m) {
    j = {{"max_frame_bytes", m.maxFrameBytes},       {"max_message_bytes", m.maxMessageBytes},
         {"max_unacked_frames", m.maxUnackedFrames}, {"min_interval_ms", m.minIntervalMs},
         {"max_interval_ms", m.maxIntervalMs},       {"idle_timeout_s", m.idleTimeoutS}};
}

void to_json(json& j, const Welcome& m) {
    j = typedObject<Welcome>();
    j["magic"] = kHelloMagic;
    j["protocol"] = m.protocol;
    j["server"] = m.server;
    j["limits"] = m.limits;
}

void to_json(json& j, const VersionMismatch& m) {
    j = typedObject<VersionMismatch>();
    j["magic"] = kHelloMagic;
    j["client_protocol"] = m.clientProtocol;
    j["min_protocol"] = m.minProtocol;
    j["max_protocol"] = m.maxProtocol;
    j["message"] = cutText(m.message, kMaxMessageTextBytes);
}

void to_json(json& j, const CloudDescription& m) {
    j = typedObject<CloudDescription>();
    j["id"] = m.header.contentHash();
    j["header"] = m.header;
    j["total_samples"] = m.header.sampleCount;
    j["chunks"] = {{"count", chunkCount(m.header)}, {"samples", m.header.chunkSamples}};
    j["first_sample"] = m.firstSample;
    j["end_sample"] = m.endSample;
}

void to_json(json& j, const Progress& m) {
    j = typedObject<Progress>();
    j["phase"] = phaseName(m.phase);
    j["fraction"] = m.fraction;
}

void to_json(json& j, const Done& m) {
    j = typedObject<Done>();
    j["reason"] = reasonName(m.reason);
    j["samples"] = m.samples;
}

void to_json(json& j, const ErrorMessage& m) {
    j = typedObject<ErrorMessage>();
    j["code"] = errorCodeName(m.code);
    j["message"] = cutText(m.message, kMaxMessageTextBytes);
}

void from_json(const json& j, ServerLimits& m) {
    ObjectReader r(j, "welcome message", "limits.");
    m.maxFrameBytes =
        uint32_t(r.count("max_frame_bytes", kMinFramePayloadBytes, kMaxFramePayloadBytes));
    m.maxMessageBytes = uint32_t(r.count("max_message_bytes", 256, 1u << 24));
    m.maxUnackedFrames = uint32_t(r.count("max_unacked_frames", 1, kMaxUnackedFramesCap));
    m.minIntervalMs = r.number("min_interval_ms", kMinTargetIntervalMs, kMaxTargetIntervalMs);
    m.maxIntervalMs = r.number("max_interval_ms", m.minIntervalMs, kMaxTargetIntervalMs);
    m.idleTimeoutS = r.number("idle_timeout_s", 0.1, 86400.0);
    r.finish();
}

void from_json(const json& j, Welcome& m) {
    ObjectReader r = messageReader<Welcome>(j);
    checkMagic(r);
    Welcome w;
    w.protocol = int64_t(r.count("protocol", 0, 65535));
    if (!isSupportedVersion(w.protocol))
        r.fail("the server chose protocol " + std::to_string(w.protocol) + ", which this build (" +
               supportedVersionsText() + ") does not speak");
    w.server = r.asciiText("server", kMaxPeerNameBytes);
    w.limits = r.required("limits").get<ServerLimits>();
    r.finish();
    m = std::move(w);
}

void from_json(const json& j, VersionMismatch& m) {
    ObjectReader r = messageReader<VersionMismatch>(j);
    checkMagic(r);
    m.clientProtocol = int64_t(r.count("client_protocol", 0, 65535));
    m.minProtocol = int64_t(r.count("min_protocol", 1, 65535));
    m.maxProtocol = int64_t(r.count("max_protocol", uint64_t(m.minProtocol), 65535));
    m.message = r.text("message", kMaxMessageTextBytes);
    r.finish();
}

void from_json(const json& j, CloudDescription& m) {
    ObjectReader r = messageReader<CloudDescription>(j);
    CloudDescription d;
    d.header = readHeader(r);
    const std::string id = d.header.contentHash();
    const json& idField = r.required("id");
    if (!idField.is_string() || idField.get_ref<const std::string&>() != id)
        r.bad("id", idField, inQuotes(id) + ", the header's content hash");
    expectEqual(r, "total_samples", r.count("total_samples", 0, kMaxSamples), d.header.sampleCount);
    readChunkLayout(r.object("chunks"), d.header);
    d.firstSample = r.count("first_sample", 0, d.header.sampleCount);
    d.endSample = r.count("end_sample", d.firstSample, d.header.sampleCount);
    for (const auto& [field, sample] :
         {std::pair{"first_sample", d.firstSample}, std::pair{"end_sample", d.endSample}})
        if (!isChunkBoundary(d.header, sample))
            r.fail("field \"" + std::string(field) + "\" is " + std::to_string(sample) +
                   ", which is not a chunk boundary (the first sample of a chunk or the "
                   "cloud's end)");
    r.finish();
    m = std::move(d);
}

void from_json(const json& j, Progress& m) {
    ObjectReader r = messageReader<Progress>(j);
    m.phase = r.name("phase", parsePhase, namesIn(kPhases));
    m.fraction = r.number("fraction", 0.0, 1.0);
    r.finish();
}

void from_json(const json& j, Done& m) {
    ObjectReader r = messageReader<Done>(j);
    m.reason = r.name("reason", parseReason, namesIn(kReasons));
    m.samples = r.count("samples", 0, kMaxSamples);
    r.finish();
}

void from_json(const json& j, ErrorMessage& m) {
    ObjectReader r = messageReader<ErrorMessage>(j);
    m.code = r.name("code", parseErrorCode, "one of " + errorCodeNames());
    m.message = r.text("message", kMaxMessageTextBytes);
    r.finish();
}

}  // namespace mcvr::protocol

#include "protocol/client_messages.h"

#include <nlohmann/json.hpp>

#include "protocol/message_dispatch.h"

namespace mcvr::protocol {

template <>
struct MessageName<Hello> {
    static constexpr std::string_view value = "hello";
};
template <>
struct MessageName<Stream> {
    static constexpr std::string_view value = "stream";
};
template <>
struct MessageName<Ack> {
    static constexpr std::string_view value = "ack";
};
template <>
struct MessageName<Pause> {
    static constexpr std::string_view value = "pause";
};
template <>
struct MessageName<Resume> {
    static constexpr std::string_view value = "resume";
};
template <>
struct MessageName<SetStop> {
    static constexpr std::string_view value = "set_stop";
};
template <>
struct MessageName<Stop> {
    static constexpr std::string_view value = "stop";
};

namespace {

// The command line's aliases ("cubic", "trilinear") are not wire names: a
// message spells a kernel the one way a cloud header does.
KernelType wireKernel(const std::string& name) {
    const KernelType k = parseKernel(name);
    if (kernelName(k) != name) throw ProtocolError("not a wire name");
    return k;
}

std::string checkedVolumeName(const std::string& name) {
    if (!isValidVolumeName(name)) throw ProtocolError("not a volume name");
    return name;
}

CloudParams readCloudParams(ObjectReader& r) {
    CloudParams p;
    p.volume = r.name("volume", checkedVolumeName,
                      "a volume name (1 to 255 bytes, no '/', '\\' or control characters, "
                      "not starting with '.')");
    p.samples = r.count("samples", 1, kMaxSamples);
    p.method = r.name("method", parseMethod, "\"mc\", \"qmc\" or \"hybrid\"");
    p.kernel = r.name("kernel", wireKernel, "\"box\", \"tent\" or \"bspline\"");
    p.seed = r.count("seed", 0, UINT64_MAX);
    if (const json* normals = r.optional("normals")) {
        if (!normals->is_boolean()) r.bad("normals", *normals, "true or false");
        p.normals = normals->get<bool>();
    }
    if (r.optional("image")) {
        ObjectReader image = r.object("image");
        ImageTarget t;
        t.width = int(image.count("width", 1, kMaxImageSide));
        t.height = int(image.count("height", 1, kMaxImageSide));
        t.maxZoom = image.number("max_zoom", 1.0, 65536.0, 1.0);
        image.finish();
        p.image = t;
    }
    if (const json* density = r.optional("density")) {
        try {
            p.density = densityFromJson(*density, "field \"density\"");
        } catch (const Error& e) {
            r.fail(e.what());
        }
    }
    if (const json* residual = r.optional("residual")) {
        if (residual->is_string())
            p.residual = r.name(
                "residual",
                [](const std::string& s) {
                    if (s != "auto") throw ArgumentError(s);
                    return CloudParams::kAutoResidual;
                },
                "2, 4, 8 or \"auto\"");
        else
            p.residual = int(r.count("residual", 2, 8));
        if (const std::string problem = residualParamsProblem(p); !problem.empty())
            r.fail("\"residual\": " + problem);
    }
    return p;
}

CloudRequest readCloudRequest(ObjectReader r) {
    const json& j = r.value();
    CloudRequest c;
    if (j.contains("id"))
        c.id = r.name(
            "id", [](const std::string& s) { return CloudId::fromHex(s); },
            "32 lower-case hex digits (a cloud's content hash)");
    bool named = false;
    for (const char* key : {"volume", "samples", "method", "kernel", "seed"})
        named = named || j.contains(key);
    if (named) c.params = readCloudParams(r);
    if (!c.id && !c.params)
        r.fail(
            "the cloud is named neither by \"id\" (its content hash) nor by \"volume\", "
            "\"samples\", \"method\", \"kernel\" and \"seed\"");
    r.finish();
    return c;
}

void hello(ObjectReader& r, Hello& m) {
    const json& magic = r.required("magic");
    if (!magic.is_string() || magic.get_ref<const std::string&>() != kHelloMagic)
        r.bad("magic", magic, inQuotes(kHelloMagic) + ": the peer is no mcvr client");
    m.protocol = int64_t(r.count("protocol", 0, 65535));
    if (!isSupportedVersion(m.protocol)) {
        // Another version may shape the rest differently: only the frozen
        // fields are read, and a client name only if it is a valid one.
        const json* client = r.optional("client");
        const bool valid = client && client->is_string() &&
                           client->get_ref<const std::string&>().size() <= kMaxPeerNameBytes &&
                           isPrintableAscii(client->get_ref<const std::string&>());
        m.client = valid ? client->get<std::string>() : "";
        return;
    }
    m.client = r.asciiText("client", kMaxPeerNameBytes);
    r.finish();
}

}  // namespace

std::string_view messageType(const ClientMessage& message) {
    return variantMessageType(message);
}

ClientMessage parseClientMessage(std::string_view text) {
    return parseMessage<ClientMessage>(text, kMaxClientMessageBytes, "client message");
}

std::string serialize(const ClientMessage& message) {
    return serializeMessage(message);
}

bool isValidVolumeName(std::string_view name) {
    if (name.empty() || name.size() > kMaxVolumeNameBytes || name[0] == '.') return false;
    for (char c : name) {
        const auto u = static_cast<unsigned char>(c);
        if (u < 0x20 || u == 0x7f || c == '/' || c == '\\') return false;
    }
    return true;
}

void to_json(json& j, const Hello& m) {
    j = typedObject<Hello>();
    j["magic"] = kHelloMagic;
    j["protocol"] = m.protocol;
    j["client"] = m.client;
}

void to_json(json& j, const CloudRequest& m) {
    j = json::object();
    if (m.id) j["id"] = m.id->hex();
    if (m.params) {
        j["volume"] = m.params->volume;
        j["samples"] = m.params->samples;
        j["method"] = methodName(m.params->method);
        j["kernel"] = kernelName(m.params->kernel);
        j["seed"] = m.params->seed;
        if (m.params->normals) j["normals"] = true;
        if (const auto& t = m.params->image)
            j["image"] = {{"width", t->width}, {"height", t->height}, {"max_zoom", t->maxZoom}};
        if (!m.params->density.isIdentity()) toJson(j["density"], m.params->density, true);
        if (m.params->residual == CloudParams::kAutoResidual)
            j["residual"] = "auto";
        else if (m.params->residual)
            j["residual"] = m.params->residual;
    }
}

void to_json(json& j, const Stream& m) {
    j = typedObject<Stream>();
    j["cloud"] = m.cloud;
    j["first_sample"] = m.firstSample;
    j["target_interval_ms"] = m.targetIntervalMs;
    j["stop"] = m.stop;
    j["max_frame_bytes"] = m.maxFrameBytes;
}

void to_json(json& j, const Ack& m) {
    j = typedObject<Ack>();
    j["sequence"] = m.sequence;
    j["samples"] = m.samples;
    j["bytes"] = m.bytes;
}

void to_json(json& j, const Pause&) {
    j = typedObject<Pause>();
}
void to_json(json& j, const Resume&) {
    j = typedObject<Resume>();
}
void to_json(json& j, const Stop&) {
    j = typedObject<Stop>();
}

void to_json(json& j, const SetStop& m) {
    j = typedObject<SetStop>();
    j["stop"] = m.stop;
}

void from_json(const json& j, Hello& m) {
    ObjectReader r = messageReader<Hello>(j);
    hello(r, m);
}

void from_json(const json& j, CloudRequest& m) {
    m = readCloudRequest(ObjectReader(j, "cloud request"));
}

void from_json(const json& j, Stream& m) {
    ObjectReader r = messageReader<Stream>(j);
    Stream s;
    s.cloud = readCloudRequest(r.object("cloud"));
    s.firstSample = r.count("first_sample", 0, kMaxSamples);
    s.targetIntervalMs = r.number("target_interval_ms", kMinTargetIntervalMs, kMaxTargetIntervalMs,
                                  kDefaultTargetIntervalMs);
    ObjectReader stop = r.object("stop");
    s.stop = readStopRule(stop);
    s.maxFrameBytes = uint32_t(r.count("max_frame_bytes", kMinFramePayloadBytes,
                                       kMaxFramePayloadBytes, kDefaultFramePayloadBytes));
    r.finish();
    m = std::move(s);
}

void from_json(const json& j, Ack& m) {
    ObjectReader r = messageReader<Ack>(j);
    m.sequence = r.count("sequence", 0, UINT64_MAX);
    m.samples = r.count("samples", 0, kMaxSamples);
    m.bytes = r.count("bytes", 0, UINT64_MAX);
    r.finish();
}

void from_json(const json& j, Pause&) {
    messageReader<Pause>(j).finish();
}
void from_json(const json& j, Resume&) {
    messageReader<Resume>(j).finish();
}
void from_json(const json& j, Stop&) {
    messageReader<Stop>(j).finish();
}

void from_json(const json& j, SetStop& m) {
    ObjectReader r = messageReader<SetStop>(j);
    ObjectReader stop = r.object("stop");
    m.stop = readStopRule(stop);
    r.finish();
}

}  // namespace mcvr::protocol

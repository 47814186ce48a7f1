#include "client/view_session.h"

#include <sstream>
#include <thread>

#include "core/cloud/coarse_preview.h"
#include "core/cloud/coarse_section.h"

namespace mcvr::client {
using namespace protocol;

namespace {

const std::string kClientName = "mcvr-client/" MCVR_VERSION_STRING;

// The connection's first message from the server, or an error saying what
// came instead.
[[noreturn]] void unexpected(const ServerMessage& m, const char* expected) {
    throw ProtocolError("the server sent \"" + std::string(messageType(m)) + "\" where " +
                        expected + " was expected");
}

// The server's own words for a failure it reports, as the client's error.
[[noreturn]] void serverError(const ErrorMessage& e) {
    throw ProtocolError(
        "the server reports " + std::string(errorCodeName(e.code)) + ": " + e.message, e.code);
}

}  // namespace

ViewSession::ViewSession(StreamRequest request, ProgressiveView& view, OnStatus onStatus,
                         OnNote onNote)
    : request_(std::move(request)),
      view_(view),
      onStatus_(std::move(onStatus)),
      onNote_(std::move(onNote)) {}

SessionResult ViewSession::run() {
    start_ = Clock::now();
    bool connectedOnce = false;
    for (;;) {
        try {
            status("connecting");
            StreamConnection connection(request_.url,
                                        uint64_t(request_.maxFrameBytes) + kFrameHeaderBytes,
                                        request_.timeout, request_.token, request_.caFile);
            connectedOnce = true;
            if (streamOnce(connection)) {
                connection.close();
                break;
            }
        } catch (const ConnectFailed& e) {
            if (!connectedOnce) throw;  // nothing to resume: the server is not there
            retryAfter(e.what());
        } catch (const ConnectionLost& e) {
            retryAfter(e.what());
        }
    }
    result_.samples = view_.samples();
    result_.seconds = std::chrono::duration<double>(Clock::now() - start_).count();
    return result_;
}

void ViewSession::retryAfter(const std::string& why) {
    if (view_.samples() > samplesAtConnect_) failuresInARow_ = 0;
    if (++failuresInARow_ > request_.maxReconnects)
        throw Error(why + "; gave up after " + std::to_string(request_.maxReconnects) +
                    " attempts to resume without a new sample");
    ++result_.reconnects;
    if (onNote_) onNote_(why + "; resuming from sample " + std::to_string(view_.samples()));
    // 100 ms, 200 ms, ... up to 3.2 s: a restarting server has time to come back.
    std::this_thread::sleep_for(std::chrono::milliseconds(100 << std::min(failuresInARow_ - 1, 5)));
}

void ViewSession::greet(StreamConnection& connection) {
    connection.send(serialize(ClientMessage{Hello{kProtocolVersion, kClientName}}));
    const ServerMessage m = parseServerMessage(connection.read().text());
    if (const auto* mismatch = std::get_if<VersionMismatch>(&m))
        throw ProtocolError("the server speaks stream protocol " +
                            std::to_string(mismatch->minProtocol) + ".." +
                            std::to_string(mismatch->maxProtocol) + ", this client " +
                            supportedVersionsText() + ": " + mismatch->message);
    if (const auto* e = std::get_if<ErrorMessage>(&m)) serverError(*e);
    const auto* welcome = std::get_if<Welcome>(&m);
    if (!welcome) unexpected(m, "\"welcome\"");
    if (welcome->protocol != kProtocolVersion)
        throw ProtocolError("the server's welcome names protocol " +
                            std::to_string(welcome->protocol) + ", not the " +
                            std::to_string(kProtocolVersion) + " this client asked for");
}

// One connection: returns true at `done`, throws ConnectionLost when the
// connection drops first.
bool ViewSession::streamOnce(StreamConnection& connection) {
    greet(connection);
    Stream s;
    s.cloud.params = request_.cloud;
    if (view_.cloud()) s.cloud.id = CloudId::fromHex(view_.cloud()->contentHash());
    s.firstSample = view_.samples();
    s.targetIntervalMs = request_.targetIntervalMs;
    s.stop = request_.stop;
    s.maxFrameBytes = request_.maxFrameBytes;
    connectionBytes_ = 0;
    samplesAtConnect_ = view_.samples();
    stopSent_ = false;
    connection.send(serialize(ClientMessage{s}));
    if (!firstStreamSent_) firstStreamSent_ = Clock::now();
    for (;;) {
        const StreamConnection::Message m = connection.read();
        if (m.binary)
            onFrame(connection, m.bytes);
        else if (onText(m.text()))
            return true;
    }
}

bool ViewSession::onText(const std::string& text) {
    const ServerMessage m = parseServerMessage(text);
    if (const auto* p = std::get_if<Progress>(&m)) {
        status(std::string(phaseName(p->phase)), p->fraction);
    } else if (const auto* c = std::get_if<CloudDescription>(&m)) {
        onCloud(*c);
    } else if (const auto* d = std::get_if<Done>(&m)) {
        result_.reason = d->reason;
        return true;
    } else if (const auto* e = std::get_if<ErrorMessage>(&m)) {
        if (e->code != ErrorCode::Busy && e->code != ErrorCode::ShuttingDown) serverError(*e);
        throw ConnectionLost("the server is " + std::string(errorCodeName(e->code)) + ": " +
                             e->message);
    } else {
        unexpected(m, "a stream message");
    }
    return false;
}

void ViewSession::onCloud(const CloudDescription& cloud) {
    view_.setCloud(cloud.header);
    if (received_) received_->setCloud(cloud.header);
    if (!decoder_) decoder_.emplace(cloud.header);
    if (cloud.firstSample != view_.samples())
        throw ProtocolError("the server starts the stream at sample " +
                            std::to_string(cloud.firstSample) + ", but the client holds " +
                            std::to_string(view_.samples()));
    result_.cloud = cloud.header.contentHash();
    result_.header = cloud.header;
    endSample_ = cloud.endSample;
    status("streaming");
}

void ViewSession::onFrame(StreamConnection& connection, const std::vector<uint8_t>& bytes) {
    if (!decoder_) throw ProtocolError("a frame before the \"cloud\" message");
    DecodeLimits limits;
    limits.maxPayloadBytes = request_.maxFrameBytes;
    const FrameView frame = decodeFrame(bytes, limits);
    std::optional<CoarseGrid> coarse, preview;
    if (frame.header.type == FrameType::Coarse) {
        coarse = readCoarse(frame);
        result_.coarseBytes += bytes.size();
    } else if (frame.header.type == FrameType::Preview) {
        preview = readPreview(frame);
        result_.previewBytes += bytes.size();
    } else {
        onChunks(frame);
    }
    connectionBytes_ += bytes.size();
    result_.bytes += bytes.size();
    const auto now = Clock::now();
    if (result_.frames++ == 0)
        result_.firstFrameSeconds = std::chrono::duration<double>(now - *firstStreamSent_).count();
    result_.arrivals.push_back(
        {std::chrono::duration<double>(now - start_).count(), view_.samples(), result_.bytes});
    connection.send(
        serialize(ClientMessage{Ack{frame.header.sequence, view_.samples(), connectionBytes_}}));
    // Projected after the ack, so that the server's rate control times the
    // link rather than the client's projection of the coarse grid.
    if (coarse) {
        view_.setCoarse(*coarse);
        if (received_) received_->setCoarse(*coarse);
    }
    if (preview) {
        view_.setPreview(*preview);
        if (received_) received_->setPreview(*preview);
    }
    status("streaming");
    checkTarget(connection);
}

// The coarse section is checked twice: the frame's claim to belong to the
// cloud (protocol), then the section's own framing, CRC and size (core).
CoarseGrid ViewSession::readCoarse(const FrameView& frame) const {
    const std::span<const uint8_t> section = coarseSection(*view_.cloud(), frame);
    std::istringstream in(std::string(section.begin(), section.end()));
    return readCoarseSection(in, *view_.cloud(), "the coarse frame");
}

CoarseGrid ViewSession::readPreview(const FrameView& frame) const {
    return decodePreviewSection(previewSection(*view_.cloud(), frame), *view_.cloud(),
                                "the preview frame");
}

void ViewSession::onChunks(const FrameView& frame) {
    if (view_.cloud()->residual && !view_.hasCoarse())
        throw ProtocolError("frame " + std::to_string(frame.header.sequence) +
                            " carries chunks of residual cloud " + view_.cloud()->contentHash() +
                            " before its coarse frame");
    if (frame.header.firstSample != view_.samples())
        throw ProtocolError("frame " + std::to_string(frame.header.sequence) +
                            " starts at sample " + std::to_string(frame.header.firstSample) +
                            ", but the client holds " + std::to_string(view_.samples()));
    // Every chunk is decoded before any is added, so that a frame counts
    // whole or not at all.
    const std::vector<FrameChunk> chunks = frameChunks(*view_.cloud(), frame);
    std::vector<DecodedChunk> decoded(chunks.size());
    for (size_t i = 0; i < chunks.size(); ++i)
        decoder_->decode(chunks[i].bytes, chunks[i].index, decoded[i]);
    view_.add(decoded, chunks.empty() ? 0 : chunks.front().index);
    if (received_) received_->add(chunks);
}

void ViewSession::checkTarget(StreamConnection& connection) {
    if (!request_.targetErrorGray || stopSent_ || view_.samples() >= endSample_ ||
        !(view_.estimatedRmsGray() <= *request_.targetErrorGray))
        return;
    stopSent_ = true;
    connection.send(serialize(ClientMessage{protocol::Stop{}}));
    if (onNote_)
        onNote_("the image's estimated error is within the target at " +
                std::to_string(view_.samples()) + " samples: stopping");
}

void ViewSession::status(const std::string& phase, double fraction) {
    if (!onStatus_) return;
    StreamStatus s;
    s.samples = view_.samples();
    s.endSample = endSample_;
    s.bytes = result_.bytes;
    s.seconds = std::chrono::duration<double>(Clock::now() - start_).count();
    s.rmsGray = view_.samples() ? view_.estimatedRmsGray() : 0.0;
    s.phase = phase;
    s.phaseFraction = fraction;
    onStatus_(s);
}

}  // namespace mcvr::client

#include "server/stream/stream_machine.h"

#include <algorithm>

#include "core/util/error.h"
#include "protocol/canonical_text.h"
#include "server/net/metrics_text.h"
#include "server/stream/progress_throttle.h"

namespace mcvr::server {
using namespace protocol;

namespace {

constexpr auto kTick = std::chrono::milliseconds(100);
constexpr auto kAdmissionInterval = std::chrono::seconds(1);
// Queued messages beyond the unacknowledged frames: a client whose own
// messages keep more than this many answers waiting is not reading them.
constexpr size_t kMaxQueuedMessages = 64;
// Messages up to this size are read whole and then refused with an `error`
// (limit_exceeded) when over the protocol's cap; beyond it the WebSocket
// layer itself closes the connection (close code 1009, "too big").
constexpr size_t kReadCap = size_t(kMaxClientMessageBytes) * 16;

const std::string kServerName = "mcvr-server/" MCVR_VERSION_STRING;

bool closesConnection(ErrorCode code) {
    return code == ErrorCode::BadMessage || code == ErrorCode::LimitExceeded ||
           code == ErrorCode::Timeout || code == ErrorCode::ShuttingDown;
}

std::string closeReasonOf(ErrorCode code) {
    switch (code) {
        case ErrorCode::LimitExceeded:
            return "limit";
        case ErrorCode::Timeout:
            return "timeout";
        case ErrorCode::ShuttingDown:
            return "shutdown";
        default:
            return "bad_request";
    }
}

double seconds(std::chrono::steady_clock::duration d) {
    return std::chrono::duration<double>(d).count();
}

}  // namespace

struct StreamMachine::ActiveStream {
    Stream request;
    std::optional<protocol::CloudParams> params;  ///< request.cloud.params, the samples rounded
    std::string hash;                             ///< once resolved
    bool coarsePending = false;                   ///< a residual cloud's coarse frame, not sent yet
    bool previewPending = false;                  ///< its preview frame (version 4), not sent yet
    ProgressThrottle progress;
    Clock::time_point start;
    uint64_t frames = 0, bytes = 0;
};

StreamMachine::StreamMachine(const Shared& shared, std::unique_ptr<StreamClouds> clouds,
                             std::string volume, std::string remote, Clock::time_point now,
                             Admission admitted)
    : shared_(shared),
      clouds_(std::move(clouds)),
      volume_(std::move(volume)),
      remote_(std::move(remote)),
      opened_(now),
      admitted_(std::move(admitted)),
      admissionChecked_(now),
      now_(now),
      queue_(shared.metrics) {
    ++shared_.connections.connectionsOpen;
    ++shared_.metrics.sessionsOpen;
}

StreamMachine::~StreamMachine() {
    --shared_.metrics.sessionsOpen;
    --shared_.connections.connectionsOpen;
}

StreamMachine::Transport StreamMachine::transport() const {
    return {shared_.writeTimeout, shared_.limits.streamIdleTimeout, kReadCap, kTick, kServerName};
}

StreamActions StreamMachine::take() {
    StreamActions out;
    out.swap(actions_);
    return out;
}

// ---- events ---------------------------------------------------------------

StreamActions StreamMachine::onAccepted(Clock::time_point now) {
    now_ = now;
    accepted_ = true;
    checkDeadlines();
    if (stopAfterAccept_) sayShuttingDown();
    return take();
}

StreamActions StreamMachine::onMessage(bool text, std::string_view message, Clock::time_point now) {
    now_ = now;
    if (closing_) return take();  // what a closing peer says changes nothing
    if (!text)
        sendError(ErrorCode::BadMessage,
                  "a binary message of " + std::to_string(message.size()) +
                      " bytes from a client; clients send JSON text messages only");
    else if (message.size() > kMaxClientMessageBytes)
        sendError(ErrorCode::LimitExceeded, "a message of " + std::to_string(message.size()) +
                                                " bytes; the limit is " +
                                                std::to_string(kMaxClientMessageBytes));
    else
        handle(message);
    return take();
}

StreamActions StreamMachine::onWritten(uint64_t bytes, Clock::time_point now) {
    now_ = now;
    const auto out = queue_.endWrite();
    if (!out) return take();
    shared_.connections.bytesSent += bytes;
    if (out->frame) {
        countFrame(*out, bytes);
        const uint64_t drop = shared_.limits.dropStreamAfterFrames;
        if (drop > 0 && ++framesWritten_ >= drop)
            finish("fault",
                   "dropped after " + std::to_string(drop) + " frames (dropStreamAfterFrames)");
    }
    if (closed_) return take();  // finished while this write was in flight
    if (!queue_.empty())
        write();
    else if (closing_)
        actions_.push_back(CloseHandshake{});
    return take();
}

// The connection closes for its reason even when the peer does not answer
// the close cleanly (it may drop the connection first).
StreamActions StreamMachine::onCloseDone(Clock::time_point now) {
    now_ = now;
    finish(closeReason_, closeDetail_);
    return take();
}

StreamActions StreamMachine::onFailed(const TransportFailure& failure, Clock::time_point now) {
    now_ = now;
    if (failure.operation == TransportFailure::Operation::Write) queue_.writeFailed();
    if (!closed_) fail(failure);
    return take();
}

StreamActions StreamMachine::onTick(Clock::time_point now) {
    now_ = now;
    if (closed_) return take();
    checkDeadlines();
    checkAdmission();
    if (phase_ == Phase::Building) pollCloud();
    return take();
}

StreamActions StreamMachine::onStop(Clock::time_point now) {
    now_ = now;
    if (closed_ || closing_) return take();
    if (!accepted_)
        stopAfterAccept_ = true;
    else
        sayShuttingDown();
    return take();
}

// ---- client messages ------------------------------------------------------

void StreamMachine::handle(std::string_view text) {
    try {
        const ClientMessage m = parseClientMessage(text);
        if (phase_ == Phase::Hello && !std::holds_alternative<Hello>(m))
            throw ProtocolError("a \"" + std::string(messageType(m)) +
                                "\" message before \"hello\": the first message must be hello");
        std::visit([this](const auto& msg) { handle(msg); }, m);
    } catch (const ProtocolError& e) {
        sendError(e.code(), e.what());
    } catch (const std::exception& e) {
        sendError(ErrorCode::Internal, std::string("internal error: ") + e.what());
    }
}

void StreamMachine::handle(const Hello& m) {
    if (phase_ != Phase::Hello)
        throw ProtocolError("a second \"hello\": the connection already speaks protocol " +
                                std::to_string(protocol_),
                            ErrorCode::BadRequest);
    if (!isSupportedVersion(m.protocol)) {
        send(VersionMismatch::forClient(m.protocol));
        return closeAfterWrites("bad_request", "client speaks protocol " +
                                                   std::to_string(m.protocol) + ": " +
                                                   versionMismatchText(m.protocol));
    }
    const StreamLimits& l = shared_.limits;
    ServerLimits limits;
    limits.maxFrameBytes = l.streamMaxFrameBytes;
    limits.maxMessageBytes = kMaxClientMessageBytes;
    limits.maxUnackedFrames = l.streamMaxUnackedFrames;
    limits.idleTimeoutS = seconds(l.streamIdleTimeout);
    send(Welcome{m.protocol, kServerName, limits});
    protocol_ = m.protocol;
    becomeIdle();
    shared_.log.event("stream_hello",
                      {{"remote", remote_}, {"volume", volume_}, {"client", m.client}});
}

void StreamMachine::requireStream(std::string_view type) const {
    if (phase_ != Phase::Building && phase_ != Phase::Streaming)
        throw ProtocolError(
            "\"" + std::string(type) + "\" with no stream running: send \"stream\" first",
            ErrorCode::BadRequest);
}

void StreamMachine::handle(const Stream& m) {
    if (phase_ != Phase::Idle)
        throw ProtocolError(
            "\"stream\" while a stream is running: send \"stop\" and wait for "
            "\"done\" first",
            ErrorCode::BadRequest);
    auto active = std::make_unique<ActiveStream>();
    active->request = m;
    active->start = now_;
    if (const auto& p = m.cloud.params) {
        checkCloudParams(*p);
        active->params = cacheParams(*p);
    }
    active_ = std::move(active);
    paused_ = false;
    phase_ = Phase::Building;
    pollCloud();
}

void StreamMachine::checkCloudParams(const protocol::CloudParams& p) const {
    if (p.volume != volume_)
        throw ProtocolError("\"stream\" names volume '" + p.volume + "' on the stream of '" +
                                volume_ + "': connect to /api/v1/volumes/" + p.volume + "/stream",
                            ErrorCode::BadRequest);
    if (p.needsVersion2() && protocol_ < 2)
        throw ProtocolError(
            "\"normals\" and \"image\" are cloud fields of protocol version 2; this "
            "connection speaks " +
            std::to_string(protocol_));
    if (p.needsVersion3() && protocol_ < 3)
        throw ProtocolError(
            "\"density\" and \"residual\" are cloud fields of protocol version 3; this "
            "connection speaks " +
            std::to_string(protocol_));
}

// The cloud a `stream` names by parameters as the cache is asked for it:
// the sample count rounded for the method, and within the server's cap.
protocol::CloudParams StreamMachine::cacheParams(const protocol::CloudParams& p) const {
    const protocol::CloudParams c = protocol::rounded(p);
    if (c.samples > shared_.maxSamples)
        throw ProtocolError("a cloud of " + std::to_string(c.samples) +
                                " samples; this server builds at most " +
                                std::to_string(shared_.maxSamples) + " (--max-samples)",
                            ErrorCode::LimitExceeded);
    return c;
}

void StreamMachine::handle(const Ack& m) {
    if (m.sequence >= nextSequence_)
        throw ProtocolError("ack of frame " + std::to_string(m.sequence) + ", but " +
                                std::to_string(nextSequence_) + " frames were sent",
                            ErrorCode::BadRequest);
    if (m.sequence < ackedThrough_) return;  // an ack repeated or out of order changes nothing
    ackedThrough_ = m.sequence + 1;
    lastAck_ = now_;
    if (rate_) rate_->acked(m.sequence, lastAck_);
    pump();
}

void StreamMachine::handle(const Pause&) {
    requireStream("pause");
    if (!paused_) idleSince_ = now_;
    paused_ = true;
}

void StreamMachine::handle(const Resume&) {
    requireStream("resume");
    paused_ = false;
    pump();
}

void StreamMachine::handle(const SetStop& m) {
    requireStream("set_stop");
    active_->request.stop = m.stop;
    if (phase_ == Phase::Streaming) {
        setEnd();
        pump();
    }
}

void StreamMachine::handle(const Stop&) {
    // A stop that crossed the server's `done` on the wire is not an error:
    // the stream it meant has ended already.
    if (phase_ == Phase::Idle && active_) return;
    requireStream("stop");
    endStream(DoneReason::Stopped);
}

// The idle clock starts whenever no stream runs, and at a pause.
void StreamMachine::becomeIdle() {
    phase_ = Phase::Idle;
    idleSince_ = now_;
}

// ---- resolving the cloud --------------------------------------------------

void StreamMachine::pollCloud() {
    if (phase_ != Phase::Building) return;
    try {
        if (auto hash = readyHash()) {
            if (const auto path = clouds_->find(*hash, nullptr)) return openCloud(*path, *hash);
            if (!active_->params) {  // being checked
                if (auto p = active_->progress.next("queued", 0.0, now_)) send(*p);
            }
        }
    } catch (const ProtocolError& e) {
        becomeIdle();
        sendError(e.code(), e.what());
    } catch (const std::exception& e) {
        becomeIdle();
        sendError(ErrorCode::Internal, "cannot stream the cloud: " + std::string(e.what()));
    }
}

// The hash of the requested cloud once a checked file exists for it, after
// starting (or joining) its job when it is named by parameters.
std::optional<std::string> StreamMachine::readyHash() {
    const auto& id = active_->request.cloud.id;
    if (!active_->params) {
        bool checking = false;
        if (clouds_->find(id->hex(), &checking) || checking) return id->hex();
        throw ProtocolError("no cloud " + id->hex() +
                                " on this server: name it by volume and parameters to build it",
                            ErrorCode::NotFound);
    }
    const CloudStatus s = requestCloud(*active_->params);
    if (s.state == CloudStatus::State::Failed)
        throw ProtocolError("preprocessing " + volume_ + " (" + active_->params->canonical() +
                                ") failed: " + s.error,
                            ErrorCode::PreprocessFailed);
    if (s.state != CloudStatus::State::Ready) {
        if (auto p = active_->progress.next(s.phase, s.progress, now_)) send(*p);
        return std::nullopt;
    }
    if (id && id->hex() != s.hash)
        throw ProtocolError("cloud " + id->hex() + " is no longer what " + volume_ + " (" +
                                active_->params->canonical() + ") gives, " + s.hash +
                                ": the volume changed on the server; start again from sample 0",
                            ErrorCode::NotFound);
    return s.hash;
}

// The cache's status for `params`. Parameters that no cloud can meet (an
// image so large that its quarter pixels are finer than 16-bit positions
// resolve) are the client's to change, not a failure of the server.
CloudStatus StreamMachine::requestCloud(const protocol::CloudParams& params) {
    try {
        return clouds_->request(params);
    } catch (const ArgumentError& e) {
        if (const auto& image = params.image)
            throw ProtocolError("no cloud serves the image " + std::to_string(image->width) + "x" +
                                    std::to_string(image->height) + " at zoom " +
                                    canonicalNumber(image->maxZoom) + " of " + volume_ + ": " +
                                    e.what() + "; ask for a smaller image or a smaller max_zoom",
                                ErrorCode::LimitExceeded);
        throw ProtocolError("no cloud of " + volume_ + " has the parameters " + params.canonical() +
                                ": " + e.what(),
                            ErrorCode::BadRequest);
    }
}

void StreamMachine::openCloud(const std::filesystem::path& path, const std::string& hash) {
    auto chunks = clouds_->open(path);
    if (chunks->header().contentHash() != hash)
        throw ProtocolError("the cache file " + path.filename().string() + " holds cloud " +
                                chunks->header().contentHash() + ", not " + hash,
                            ErrorCode::Internal);
    if (chunks->header().residual && protocol_ < 3)
        throw ProtocolError("cloud " + hash +
                                " is a residual cloud, which protocol version 3 streams (its "
                                "coarse grid comes in a frame of its own); this connection "
                                "speaks " +
                                std::to_string(protocol_) + ": upgrade the client",
                            ErrorCode::BadRequest);
    const uint64_t first = active_->request.firstSample;
    // A resuming client holds the coarse grid that came before its samples.
    active_->coarsePending = chunks->header().residual && first == 0;
    active_->previewPending = active_->coarsePending && protocol_ >= 4;
    cursor_ = std::make_unique<CloudCursor>(std::move(chunks), hash, first);
    active_->hash = hash;
    rate_.emplace(active_->request.targetIntervalMs);
    setEnd();
    send(CloudDescription{cursor_->header(), first, cursor_->endSample()});
    ++shared_.metrics.started;
    shared_.log.event("stream_start", {{"remote", remote_},
                                       {"volume", volume_},
                                       {"cloud", hash},
                                       {"first_sample", first},
                                       {"end_sample", cursor_->endSample()}});
    phase_ = Phase::Streaming;
    pump();
}

void StreamMachine::setEnd() {
    cursor_->endAt(sampleBudget(active_->request.stop, cursor_->header()));
}

// ---- sending frames -------------------------------------------------------

void StreamMachine::pump() {
    if (phase_ != Phase::Streaming || closing_) return;
    const uint64_t window = shared_.limits.streamMaxUnackedFrames;
    while (!paused_ && (active_->coarsePending || !cursor_->atEnd()) &&
           nextSequence_ - ackedThrough_ < window && phase_ == Phase::Streaming) {
        if (active_->previewPending)
            sendPreviewFrame();
        else if (active_->coarsePending)
            sendCoarseFrame();
        else
            sendFrame();
    }
    if (phase_ != Phase::Streaming || active_->coarsePending || !cursor_->atEnd()) return;
    const bool wholeCloud =
        sampleBudget(active_->request.stop, cursor_->header()) >= cursor_->header().sampleCount;
    endStream(wholeCloud ? DoneReason::EndOfCloud : DoneReason::StopRuleMet);
}

/// The payload cap of a frame: the server's or the client's, the smaller.
uint64_t StreamMachine::frameCap() const {
    return std::min<uint64_t>(shared_.limits.streamMaxFrameBytes, active_->request.maxFrameBytes);
}

void StreamMachine::sendFrame() {
    const uint64_t cap = frameCap();
    const uint64_t n = cursor_->frameChunks(cap, rate_->frameBytes().value_or(0.0));
    if (cursor_->nextChunkBytes() > cap) {
        becomeIdle();
        return sendError(ErrorCode::LimitExceeded,
                         "chunk " + std::to_string(cursor_->nextChunk()) + " of cloud " +
                             active_->hash + " is " + std::to_string(cursor_->nextChunkBytes()) +
                             " bytes, more than the frame payload cap of " + std::to_string(cap));
    }
    queueFrame(std::make_shared<const OutgoingMessage>(cursor_->takeFrame(nextSequence_, n)));
}

void StreamMachine::sendCoarseFrame() {
    active_->coarsePending = false;
    queueSectionFrame(cursor_->takeCoarseFrame(nextSequence_, protocol_ < 4), "coarse section");
}

// Sent before the coarse frame, so that a slow link shows the preview's
// blurred image within a frame interval.
void StreamMachine::sendPreviewFrame() {
    active_->previewPending = false;
    queueSectionFrame(cursor_->takePreviewFrame(nextSequence_), "coarse preview");
}

void StreamMachine::queueSectionFrame(OutgoingMessage message, const char* what) {
    auto frame = std::make_shared<const OutgoingMessage>(std::move(message));
    if (frame->payload.size() > frameCap()) {
        becomeIdle();
        return sendError(ErrorCode::LimitExceeded,
                         std::string("the ") + what + " of cloud " + active_->hash + " is " +
                             std::to_string(frame->payload.size()) +
                             " bytes, more than the frame payload cap of " +
                             std::to_string(frameCap()));
    }
    queueFrame(std::move(frame));
}

void StreamMachine::queueFrame(std::shared_ptr<const OutgoingMessage> frame) {
    const uint64_t bytes = frame->frameBytes();
    if (nextSequence_ == ackedThrough_) lastAck_ = now_;  // the ack deadline starts here
    rate_->sent(nextSequence_, bytes, now_);
    ++nextSequence_;
    shared_.metrics.unacked(nextSequence_ - ackedThrough_);
    ++active_->frames;
    active_->bytes += bytes;
    queue_.push(std::move(frame));
    write();
}

void StreamMachine::endStream(DoneReason reason) {
    const uint64_t samples = cursor_ && phase_ == Phase::Streaming ? cursor_->nextSample()
                                                                   : active_->request.firstSample;
    send(Done{reason, samples});
    shared_.metrics.done(reasonName(reason));
    shared_.log.event("stream_done", {{"remote", remote_},
                                      {"volume", volume_},
                                      {"cloud", active_->hash},
                                      {"reason", reasonName(reason)},
                                      {"first_sample", active_->request.firstSample},
                                      {"samples", samples},
                                      {"frames", active_->frames},
                                      {"bytes", active_->bytes},
                                      {"seconds", seconds(now_ - active_->start)},
                                      {"goodput_mbit_s", rate_ ? rate_->goodput() * 8e-6 : 0.0}});
    becomeIdle();
    cursor_.reset();
}

// ---- writing --------------------------------------------------------------

void StreamMachine::send(const ServerMessage& message) {
    auto out = std::make_shared<OutgoingMessage>();
    out->text = serialize(message);
    queue_.push(std::move(out));
    if (queue_.size() > kMaxQueuedMessages + shared_.limits.streamMaxUnackedFrames) {
        queue_.dropUnwritten();
        return finish("limit", "the client does not read its messages (" +
                                   std::to_string(kMaxQueuedMessages) + " waiting)");
    }
    write();
}

void StreamMachine::sendError(ErrorCode code, const std::string& message) {
    shared_.metrics.error(errorCodeName(code));
    send(ErrorMessage{code, message});
    if (closesConnection(code)) closeAfterWrites(closeReasonOf(code), message);
}

void StreamMachine::sayShuttingDown() {
    sendError(ErrorCode::ShuttingDown, "the server is shutting down: reconnect later from sample " +
                                           std::to_string(cursor_ ? cursor_->nextSample() : 0));
}

// The answer a volume the credential no longer opens gets at the upgrade
// (not_found), then the close: a revoked token streams for at most about a
// second more.
void StreamMachine::checkAdmission() {
    if (!admitted_ || closing_ || now_ - admissionChecked_ < kAdmissionInterval) return;
    admissionChecked_ = now_;
    if (admitted_()) return;
    const std::string message = "volume " + volume_ +
                                " is no longer open to this stream's credential (its token was "
                                "revoked): ask for a new token";
    shared_.metrics.error(errorCodeName(ErrorCode::NotFound));
    send(ErrorMessage{ErrorCode::NotFound, message});
    closeAfterWrites("revoked", message);
}

void StreamMachine::write() {
    if (closed_) return;
    if (auto message = queue_.beginWrite(now_)) actions_.push_back(WriteMessage{message});
}

void StreamMachine::countFrame(const OutgoingMessage& frame, uint64_t bytes) {
    StreamMetrics& m = shared_.metrics;
    ++m.frames;
    m.chunks += frame.chunks;
    m.samples += frame.samples;
    m.bytes += bytes;
}

void StreamMachine::closeAfterWrites(const std::string& reason, const std::string& detail) {
    if (closing_) return;
    closing_ = true;
    closeReason_ = reason;
    closeDetail_ = detail;
    if (!queue_.writing() && queue_.empty()) actions_.push_back(CloseHandshake{});
}

void StreamMachine::finish(const std::string& reason, const std::string& detail) {
    if (closed_) return;
    closed_ = true;
    shared_.connections.connectionClosed(reason);
    if (!detail.empty())
        shared_.log.event("connection", {{"remote", remote_}, {"closed", reason}, {"why", detail}});
    actions_.push_back(Disconnect{reason, detail});
}

void StreamMachine::fail(const TransportFailure& f) {
    using Kind = TransportFailure::Kind;
    if (f.kind == Kind::Closed) return finish(closing_ ? closeReason_ : "done", "");
    // A close under way keeps its reason however its handshake ends: a slow
    // or vanished peer may abort it, reset it or let it time out.
    if (closing_) return finish(closeReason_, closeDetail_);
    const std::string what(operationName(f.operation));
    switch (f.kind) {
        case Kind::Timeout:
            return finish("timeout", "the client was silent past the idle timeout (" + what + ")");
        case Kind::TooBig:
            return finish("limit", "a message over " + std::to_string(kReadCap) + " bytes");
        case Kind::PeerGone:
            return finish("client", "");
        default:
            return finish("error", what + ": " + f.message);
    }
}

// ---- deadlines ------------------------------------------------------------

void StreamMachine::checkDeadlines() {
    const StreamLimits& l = shared_.limits;
    if (queue_.writing() && now_ - queue_.writeStart() > shared_.writeTimeout)
        return finish("timeout", "a write did not finish within the write timeout");
    if (closing_) return;
    if (phase_ == Phase::Hello && now_ - opened_ > l.streamIdleTimeout)
        return sendError(ErrorCode::Timeout, "no \"hello\" within " +
                                                 std::to_string(seconds(l.streamIdleTimeout)) +
                                                 " s of the upgrade");
    if (unacked() && now_ - lastAck_ > l.streamIdleTimeout)
        return sendError(ErrorCode::Timeout, "no \"ack\" for " +
                                                 std::to_string(seconds(l.streamIdleTimeout)) +
                                                 " s while frames were unacknowledged");
    checkIdle();
}

// A connection with nothing to do holds a place under the connection limits
// for nothing: no stream running (after hello, after done or an error that
// ended one) or its stream paused with every frame acknowledged, for the
// idle timeout, closes it. Pings and pongs keep only the transport alive,
// and messages that start no stream do not count.
void StreamMachine::checkIdle() {
    const auto limit = shared_.limits.streamIdleTimeout;
    const bool idle =
        phase_ == Phase::Idle || (phase_ == Phase::Streaming && paused_ && !unacked());
    if (!idle || queue_.writing() || !queue_.empty() || now_ - idleSince_ <= limit) return;
    const std::string what = phase_ == Phase::Idle ? "no stream running" : "the stream paused";
    sendError(ErrorCode::Timeout, what + " for " + metricNumber(seconds(limit)) +
                                      " s: the connection is closed; connect again to stream");
}

}  // namespace mcvr::server

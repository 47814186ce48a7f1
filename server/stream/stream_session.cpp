#include "server/stream/stream_session.h"

#include <algorithm>
#include <array>

#include <boost/asio/dispatch.hpp>
#include <boost/beast/core/buffers_to_string.hpp>
#include <boost/beast/websocket/rfc6455.hpp>

#include "core/cloud/chunk_schedule.h"
#include "server/net/json_error.h"

namespace mcvr::server {
namespace beast = boost::beast;
namespace net = boost::asio;
namespace websocket = beast::websocket;
using namespace protocol;

namespace {

constexpr auto kTick = std::chrono::milliseconds(100);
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

// The cache refuses with HttpErrors: 503 when its job queue is full.
ErrorCode codeOf(const HttpError& e) {
    return e.status() == beast_http::status::service_unavailable ? ErrorCode::Busy
                                                                 : ErrorCode::Internal;
}

// The cache's phases in the protocol's words: hashing and checking read the
// volume or the file like a scan; waiting for another replica's lock is
// waiting in a queue.
std::optional<ProgressPhase> protocolPhase(const std::string& phase) {
    if (phase == "queued" || phase == "lock") return ProgressPhase::Queued;
    if (phase == "hash" || phase == "verify" || phase == "scan") return ProgressPhase::Scan;
    if (phase == "sample") return ProgressPhase::Sample;
    if (phase == "write") return ProgressPhase::Write;
    return std::nullopt;
}

double seconds(std::chrono::steady_clock::duration d) {
    return std::chrono::duration<double>(d).count();
}

}  // namespace

/// One message waiting to be written: text, or a frame's header and the
/// file bytes it carries (shared, never copied again).
struct StreamSession::Outgoing {
    std::string text;
    std::array<uint8_t, kFrameHeaderBytes> head{};
    std::shared_ptr<const std::vector<uint8_t>> payload;
    uint64_t chunks = 0, samples = 0;
};

struct StreamSession::ActiveStream {
    Stream request;
    std::optional<protocol::CloudParams> params;  ///< request.cloud.params, the samples rounded
    std::string hash;                             ///< once resolved
    std::string lastPhase;
    double lastFraction = -1.0;
    Clock::time_point lastProgress{};
    Clock::time_point start = Clock::now();
    uint64_t endSample = 0;
    uint64_t frames = 0, bytes = 0;
};

StreamSession::StreamSession(beast::tcp_stream&& stream, StreamContext& context,
                             CatalogueVolume volume, std::string remote)
    : context_(context),
      volume_(std::move(volume)),
      remote_(std::move(remote)),
      ws_(std::move(stream)),
      timer_(ws_.get_executor()) {
    ++context_.http.metrics.connectionsOpen;
    ++context_.metrics.sessionsOpen;
}

StreamSession::~StreamSession() {
    context_.metrics.queued(-int64_t(queuedFrameBytes_));  // frames never written
    --context_.metrics.sessionsOpen;
    --context_.http.metrics.connectionsOpen;
}

void StreamSession::start(Request request) {
    const HttpLimits& http = context_.http.limits;
    const StreamLimits& l = context_.limits;
    // The WebSocket layer owns the timeouts from here on: the handshake and
    // the close must finish within the write timeout, and a peer that sends
    // nothing (it is pinged at half the idle time) is dropped.
    beast::get_lowest_layer(ws_).expires_never();
    ws_.set_option(websocket::stream_base::timeout{http.writeTimeout, l.streamIdleTimeout, true});
    ws_.set_option(websocket::stream_base::decorator(
        [](websocket::response_type& res) { res.set(beast_http::field::server, kServerName); }));
    ws_.read_message_max(kReadCap);
    ws_.async_accept(request,
                     beast::bind_front_handler(&StreamSession::onAccept, shared_from_this()));
}

void StreamSession::stop() {
    net::dispatch(ws_.get_executor(), [self = shared_from_this()] {
        if (self->closed_ || self->closing_) return;
        if (!self->accepted_) {
            self->stopAfterAccept_ = true;
            return;
        }
        self->sayShuttingDown();
    });
}

void StreamSession::sayShuttingDown() {
    sendError(ErrorCode::ShuttingDown,
              "the server is shutting down: reconnect later from sample " +
                  std::to_string(file_ ? firstSampleOfChunk(file_->header(), nextChunk_) : 0));
}

void StreamSession::onAccept(beast::error_code ec) {
    if (ec) return fail(ec, "upgrade");
    accepted_ = true;
    tick();
    read();
    if (stopAfterAccept_) sayShuttingDown();
}

// ---- reading --------------------------------------------------------------

void StreamSession::read() {
    ws_.async_read(buffer_, beast::bind_front_handler(&StreamSession::onRead, shared_from_this()));
}

void StreamSession::onRead(beast::error_code ec, size_t bytes) {
    if (ec) return fail(ec, "read");
    if (closing_) return read();  // what a closing peer says changes nothing
    const bool text = ws_.got_text();
    std::string message = beast::buffers_to_string(buffer_.data());
    buffer_.consume(buffer_.size());
    if (!text)
        sendError(ErrorCode::BadMessage,
                  "a binary message of " + std::to_string(bytes) +
                      " bytes from a client; clients send JSON text messages only");
    else if (bytes > kMaxClientMessageBytes)
        sendError(ErrorCode::LimitExceeded, "a message of " + std::to_string(bytes) +
                                                " bytes; the limit is " +
                                                std::to_string(kMaxClientMessageBytes));
    else
        handle(message);
    if (!closed_) read();
}

void StreamSession::handle(const std::string& text) {
    try {
        const ClientMessage m = parseClientMessage(text);
        if (phase_ == Phase::Hello && !std::holds_alternative<Hello>(m))
            throw ProtocolError("a \"" + std::string(messageType(m)) +
                                "\" message before \"hello\": the first message must be hello");
        std::visit([this](const auto& msg) { handle(msg); }, m);
    } catch (const ProtocolError& e) {
        sendError(e.code(), e.what());
    } catch (const HttpError& e) {
        sendError(codeOf(e), e.what());
    } catch (const std::exception& e) {
        sendError(ErrorCode::Internal, std::string("internal error: ") + e.what());
    }
}

void StreamSession::handle(const Hello& m) {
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
    const StreamLimits& l = context_.limits;
    protocol::ServerLimits limits;
    limits.maxFrameBytes = l.streamMaxFrameBytes;
    limits.maxMessageBytes = kMaxClientMessageBytes;
    limits.maxUnackedFrames = l.streamMaxUnackedFrames;
    limits.idleTimeoutS = seconds(l.streamIdleTimeout);
    send(Welcome{m.protocol, kServerName, limits});
    protocol_ = m.protocol;
    phase_ = Phase::Idle;
    context_.http.log.event("stream_hello",
                            {{"remote", remote_}, {"volume", volume_.name}, {"client", m.client}});
}

void StreamSession::requireStream(std::string_view type) const {
    if (phase_ != Phase::Building && phase_ != Phase::Streaming)
        throw ProtocolError(
            "\"" + std::string(type) + "\" with no stream running: send \"stream\" first",
            ErrorCode::BadRequest);
}

void StreamSession::handle(const Stream& m) {
    if (phase_ != Phase::Idle)
        throw ProtocolError(
            "\"stream\" while a stream is running: send \"stop\" and wait for "
            "\"done\" first",
            ErrorCode::BadRequest);
    auto active = std::make_unique<ActiveStream>();
    active->request = m;
    if (const auto& p = m.cloud.params) {
        if (p->volume != volume_.name)
            throw ProtocolError("\"stream\" names volume '" + p->volume + "' on the stream of '" +
                                    volume_.name + "': connect to /api/v1/volumes/" + p->volume +
                                    "/stream",
                                ErrorCode::BadRequest);
        if (p->needsVersion2() && protocol_ < 2)
            throw ProtocolError(
                "\"normals\" and \"image\" are cloud fields of protocol version 2; this "
                "connection speaks " +
                std::to_string(protocol_));
        const protocol::CloudParams c = protocol::rounded(*p);
        if (c.samples > context_.maxSamples)
            throw ProtocolError("a cloud of " + std::to_string(c.samples) +
                                    " samples; this server builds at most " +
                                    std::to_string(context_.maxSamples) + " (--max-samples)",
                                ErrorCode::LimitExceeded);
        active->params = c;
    }
    active_ = std::move(active);
    paused_ = false;
    phase_ = Phase::Building;
    pollCloud();
}

void StreamSession::handle(const Ack& m) {
    if (m.sequence >= nextSequence_)
        throw ProtocolError("ack of frame " + std::to_string(m.sequence) + ", but " +
                                std::to_string(nextSequence_) + " frames were sent",
                            ErrorCode::BadRequest);
    if (m.sequence < ackedThrough_) return;  // an ack repeated or out of order changes nothing
    ackedThrough_ = m.sequence + 1;
    lastAck_ = Clock::now();
    if (rate_) rate_->acked(m.sequence, lastAck_);
    pump();
}

void StreamSession::handle(const Pause&) {
    requireStream("pause");
    paused_ = true;
}

void StreamSession::handle(const Resume&) {
    requireStream("resume");
    paused_ = false;
    pump();
}

void StreamSession::handle(const SetStop& m) {
    requireStream("set_stop");
    active_->request.stop = m.stop;
    if (phase_ == Phase::Streaming) {
        setEnd();
        pump();
    }
}

void StreamSession::handle(const Stop&) {
    // A stop that crossed the server's `done` on the wire is not an error:
    // the stream it meant has ended already.
    if (phase_ == Phase::Idle && active_) return;
    requireStream("stop");
    endStream(DoneReason::Stopped);
}

// ---- resolving the cloud --------------------------------------------------

void StreamSession::pollCloud() {
    if (phase_ != Phase::Building) return;
    try {
        if (auto hash = readyHash()) {
            const auto file = context_.clouds.find(*hash);
            if (file) return openCloud(file->path, *hash);
            if (!active_->params) progress("queued", 0.0);  // being checked
        }
    } catch (const ProtocolError& e) {
        phase_ = Phase::Idle;
        sendError(e.code(), e.what());
    } catch (const HttpError& e) {
        phase_ = Phase::Idle;
        sendError(codeOf(e), e.what());
    } catch (const std::exception& e) {
        phase_ = Phase::Idle;
        sendError(ErrorCode::Internal, "cannot stream the cloud: " + std::string(e.what()));
    }
}

// The hash of the requested cloud once a checked file exists for it, after
// starting (or joining) its job when it is named by parameters.
std::optional<std::string> StreamSession::readyHash() {
    const auto& id = active_->request.cloud.id;
    if (!active_->params) {
        bool checking = false;
        if (context_.clouds.find(id->hex(), &checking) || checking) return id->hex();
        throw ProtocolError("no cloud " + id->hex() +
                                " on this server: name it by volume and parameters to build it",
                            ErrorCode::NotFound);
    }
    const CloudStatus s = context_.clouds.request(volume_, *active_->params, true);
    if (s.state == CloudStatus::State::Failed)
        throw ProtocolError("preprocessing " + volume_.name + " (" + active_->params->canonical() +
                                ") failed: " + s.error,
                            ErrorCode::PreprocessFailed);
    if (s.state != CloudStatus::State::Ready) {
        progress(s.phase, s.progress);
        return std::nullopt;
    }
    if (id && id->hex() != s.hash)
        throw ProtocolError("cloud " + id->hex() + " is no longer what " + volume_.name + " (" +
                                active_->params->canonical() + ") gives, " + s.hash +
                                ": the volume changed on the server; start again from sample 0",
                            ErrorCode::NotFound);
    return s.hash;
}

void StreamSession::progress(const std::string& phase, double fraction) {
    const auto p = protocolPhase(phase);
    ActiveStream& a = *active_;
    const auto now = Clock::now();
    // A new phase is told at once, the same phase at most every 200 ms.
    if (!p || (phase == a.lastPhase && (fraction == a.lastFraction ||
                                        now - a.lastProgress < std::chrono::milliseconds(200))))
        return;
    a.lastPhase = phase;
    a.lastFraction = fraction;
    a.lastProgress = now;
    send(Progress{*p, std::clamp(fraction, 0.0, 1.0)});
}

void StreamSession::openCloud(const std::filesystem::path& path, const std::string& hash) {
    auto file = std::make_unique<ChunkFile>(path);
    const CloudHeader& h = file->header();
    if (h.contentHash() != hash)
        throw ProtocolError("the cache file " + path.filename().string() + " holds cloud " +
                                h.contentHash() + ", not " + hash,
                            ErrorCode::Internal);
    const uint64_t first = active_->request.firstSample;
    if (first > h.sampleCount || !isChunkBoundary(h, first))
        throw ProtocolError("first_sample " + std::to_string(first) +
                                " is not a chunk boundary of cloud " + hash + " (" +
                                std::to_string(h.sampleCount) + " samples in chunks of " +
                                std::to_string(h.chunkSamples) + ")",
                            ErrorCode::BadRequest);
    file_ = std::move(file);
    active_->hash = hash;
    nextChunk_ = chunkOfSample(h, first);
    rate_.emplace(active_->request.targetIntervalMs);
    setEnd();
    send(CloudDescription{h, first, active_->endSample});
    ++context_.metrics.started;
    context_.http.log.event("stream_start", {{"remote", remote_},
                                             {"volume", volume_.name},
                                             {"cloud", hash},
                                             {"first_sample", first},
                                             {"end_sample", active_->endSample}});
    phase_ = Phase::Streaming;
    pump();
}

// The end of the stream under the current rule: the budget rounded up to a
// whole chunk, within the cloud, and never before what was already sent.
void StreamSession::setEnd() {
    const CloudHeader& h = file_->header();
    const uint64_t budget = std::min(sampleBudget(active_->request.stop), h.sampleCount);
    const uint64_t end = budget == 0 ? 0 : chunkOfSample(h, budget - 1) + 1;
    endChunk_ = std::max(end, nextChunk_);
    active_->endSample = firstSampleOfChunk(h, endChunk_);
}

// ---- sending frames -------------------------------------------------------

void StreamSession::pump() {
    if (phase_ != Phase::Streaming || closing_) return;
    const uint64_t window = context_.limits.streamMaxUnackedFrames;
    while (!paused_ && nextChunk_ < endChunk_ && nextSequence_ - ackedThrough_ < window &&
           phase_ == Phase::Streaming)
        sendFrame();
    if (phase_ != Phase::Streaming || nextChunk_ < endChunk_) return;
    const bool wholeCloud = sampleBudget(active_->request.stop) >= file_->header().sampleCount;
    endStream(wholeCloud ? DoneReason::EndOfCloud : DoneReason::StopRuleMet);
}

// Whole chunks from nextChunk_ whose bytes come nearest the rate
// controller's frame size (rounding down would shorten every interval by
// up to a chunk's time), within the caps: at least one.
uint64_t StreamSession::chunksForNextFrame() const {
    const uint64_t cap =
        std::min<uint64_t>(context_.limits.streamMaxFrameBytes, active_->request.maxFrameBytes);
    const double target = rate_->frameBytes().value_or(0.0);
    uint64_t n = 1;
    while (nextChunk_ + n < endChunk_ && n < kMaxChunksPerFrame) {
        const double now = double(file_->bytes(nextChunk_, n));
        const double more = double(file_->bytes(nextChunk_, n + 1));
        if (more > double(cap) || more - target >= target - now) break;
        ++n;
    }
    return n;
}

void StreamSession::sendFrame() {
    const CloudHeader& h = file_->header();
    const uint64_t n = chunksForNextFrame();
    const uint64_t cap =
        std::min<uint64_t>(context_.limits.streamMaxFrameBytes, active_->request.maxFrameBytes);
    if (file_->bytes(nextChunk_, 1) > cap) {
        phase_ = Phase::Idle;
        return sendError(ErrorCode::LimitExceeded,
                         "chunk " + std::to_string(nextChunk_) + " of cloud " + active_->hash +
                             " is " + std::to_string(file_->bytes(nextChunk_, 1)) +
                             " bytes, more than the frame payload cap of " + std::to_string(cap));
    }
    FrameHeader fh;
    fh.cloud = CloudId::fromHex(active_->hash);
    fh.sequence = nextSequence_;
    fh.firstChunk = nextChunk_;
    fh.firstSample = firstSampleOfChunk(h, nextChunk_);
    fh.sampleCount = uint32_t(firstSampleOfChunk(h, nextChunk_ + n) - fh.firstSample);
    fh.chunkCount = uint32_t(n);
    fh.layout = ChunkLayout::of(h);
    Outgoing out;
    auto payload = std::make_shared<const std::vector<uint8_t>>(file_->read(nextChunk_, n));
    out.head = encodeFrameHeader(fh, *payload);
    out.payload = std::move(payload);
    out.chunks = n;
    out.samples = fh.sampleCount;
    const auto now = Clock::now();
    if (nextSequence_ == ackedThrough_) lastAck_ = now;  // the ack deadline starts here
    rate_->sent(nextSequence_, kFrameHeaderBytes + out.payload->size(), now);
    ++nextSequence_;
    context_.metrics.unacked(nextSequence_ - ackedThrough_);
    nextChunk_ += n;
    ++active_->frames;
    active_->bytes += kFrameHeaderBytes + out.payload->size();
    queuedFrameBytes_ += kFrameHeaderBytes + out.payload->size();
    context_.metrics.queued(int64_t(kFrameHeaderBytes + out.payload->size()));
    queue_.push_back(std::move(out));
    write();
}

void StreamSession::endStream(DoneReason reason) {
    const uint64_t samples = file_ && phase_ == Phase::Streaming
                                 ? firstSampleOfChunk(file_->header(), nextChunk_)
                                 : active_->request.firstSample;
    send(Done{reason, samples});
    context_.metrics.done(reasonName(reason));
    const double s = seconds(Clock::now() - active_->start);
    context_.http.log.event("stream_done",
                            {{"remote", remote_},
                             {"volume", volume_.name},
                             {"cloud", active_->hash},
                             {"reason", reasonName(reason)},
                             {"first_sample", active_->request.firstSample},
                             {"samples", samples},
                             {"frames", active_->frames},
                             {"bytes", active_->bytes},
                             {"seconds", s},
                             {"goodput_mbit_s", rate_ ? rate_->goodput() * 8e-6 : 0.0}});
    phase_ = Phase::Idle;
    file_.reset();
}

// ---- writing --------------------------------------------------------------

void StreamSession::send(const ServerMessage& message) {
    Outgoing out;
    out.text = serialize(message);
    queue_.push_back(std::move(out));
    if (queue_.size() > kMaxQueuedMessages + context_.limits.streamMaxUnackedFrames) {
        dropUnwritten();
        return finish("limit", "the client does not read its messages (" +
                                   std::to_string(kMaxQueuedMessages) + " waiting)");
    }
    write();
}

// Empties the queue of what no write has begun on: the message being
// written stays, since the write in flight still reads its buffers and its
// completion pops it.
void StreamSession::dropUnwritten() {
    const auto first = queue_.begin() + (writing_ ? 1 : 0);
    for (auto it = first; it != queue_.end(); ++it) {
        if (!it->payload) continue;
        const uint64_t held = kFrameHeaderBytes + it->payload->size();
        queuedFrameBytes_ -= held;
        context_.metrics.queued(-int64_t(held));
    }
    queue_.erase(first, queue_.end());
}

void StreamSession::sendError(ErrorCode code, const std::string& message) {
    context_.metrics.error(errorCodeName(code));
    send(ErrorMessage{code, message});
    if (closesConnection(code)) closeAfterWrites(closeReasonOf(code), message);
}

void StreamSession::write() {
    if (writing_ || queue_.empty() || closed_) return;
    writing_ = true;
    writeStart_ = Clock::now();
    Outgoing& out = queue_.front();
    auto done = beast::bind_front_handler(&StreamSession::onWrite, shared_from_this());
    ws_.text(!out.payload);
    if (!out.payload) return ws_.async_write(net::buffer(out.text), std::move(done));
    const std::array<net::const_buffer, 2> frame = {net::buffer(out.head),
                                                    net::buffer(*out.payload)};
    ws_.async_write(frame, std::move(done));
}

void StreamSession::onWrite(beast::error_code ec, size_t bytes) {
    writing_ = false;
    if (ec) return fail(ec, "write");
    context_.http.metrics.bytesSent += bytes;
    const Outgoing out = std::move(queue_.front());
    queue_.pop_front();
    if (out.payload) {
        const uint64_t held = kFrameHeaderBytes + out.payload->size();
        queuedFrameBytes_ -= held;
        context_.metrics.queued(-int64_t(held));
        ++context_.metrics.frames;
        context_.metrics.chunks += out.chunks;
        context_.metrics.samples += out.samples;
        context_.metrics.bytes += bytes;
        const uint64_t drop = context_.limits.dropStreamAfterFrames;
        if (drop > 0 && ++framesWritten_ >= drop)
            return finish("fault", "dropped after " + std::to_string(drop) +
                                       " frames (dropStreamAfterFrames)");
    }
    if (closed_) return;  // finished while this write was in flight
    if (!queue_.empty()) return write();
    if (closing_) closeHandshake();
}

void StreamSession::closeHandshake() {
    // The connection closes for its reason even when the peer does not
    // answer the close cleanly (it may drop the connection first).
    ws_.async_close(websocket::close_code::normal, [self = shared_from_this()](beast::error_code) {
        self->finish(self->closeReason_, self->closeDetail_);
    });
}

void StreamSession::closeAfterWrites(const std::string& reason, const std::string& detail) {
    if (closing_) return;
    closing_ = true;
    closeReason_ = reason;
    closeDetail_ = detail;
    if (!writing_ && queue_.empty()) closeHandshake();
}

void StreamSession::fail(beast::error_code ec, const char* what) {
    if (closed_) return;
    if (ec == websocket::error::closed) return finish(closing_ ? closeReason_ : "done", "");
    // A close under way keeps its reason however its handshake ends: a slow
    // or vanished peer may abort it, reset it or let it time out.
    if (closing_) return finish(closeReason_, closeDetail_);
    if (ec == beast::error::timeout)
        return finish("timeout",
                      std::string("the client was silent past the idle timeout (") + what + ")");
    if (ec == websocket::error::message_too_big)
        return finish("limit", "a message over " + std::to_string(kReadCap) + " bytes");
    if (ec == net::error::eof || ec == net::error::connection_reset ||
        ec == net::error::broken_pipe)
        return finish("client", "");
    finish("error", std::string(what) + ": " + ec.message());
}

void StreamSession::finish(const std::string& reason, const std::string& detail) {
    if (closed_) return;
    closed_ = true;
    timer_.cancel();
    context_.http.metrics.connectionClosed(reason);
    beast::error_code ec;
    auto& socket = beast::get_lowest_layer(ws_).socket();
    socket.shutdown(net::ip::tcp::socket::shutdown_both, ec);
    socket.close(ec);
    if (!detail.empty())
        context_.http.log.event("connection",
                                {{"remote", remote_}, {"closed", reason}, {"why", detail}});
}

// ---- deadlines ------------------------------------------------------------

void StreamSession::tick() {
    if (closed_) return;
    checkDeadlines();
    if (phase_ == Phase::Building) pollCloud();
    timer_.expires_after(kTick);
    timer_.async_wait([self = shared_from_this()](beast::error_code ec) {
        if (!ec) self->tick();
    });
}

void StreamSession::checkDeadlines() {
    const StreamLimits& l = context_.limits;
    const auto now = Clock::now();
    if (writing_ && now - writeStart_ > context_.http.limits.writeTimeout)
        return finish("timeout", "a write did not finish within the write timeout");
    if (closing_) return;
    if (phase_ == Phase::Hello && now - opened_ > l.streamIdleTimeout)
        return sendError(ErrorCode::Timeout, "no \"hello\" within " +
                                                 std::to_string(seconds(l.streamIdleTimeout)) +
                                                 " s of the upgrade");
    if (nextSequence_ > ackedThrough_ && now - lastAck_ > l.streamIdleTimeout)
        sendError(ErrorCode::Timeout, "no \"ack\" for " +
                                          std::to_string(seconds(l.streamIdleTimeout)) +
                                          " s while frames were unacknowledged");
}

}  // namespace mcvr::server

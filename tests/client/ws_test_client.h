#pragma once
// A raw blocking WebSocket peer for the stream tests: it sends what a
// well-behaved client would not (text before hello, binary messages,
// oversized or malformed JSON) and reads the server's answers. Reads time
// out (SO_RCVTIMEO) so that a server that fails to answer fails the test
// instead of hanging it.

#include <sys/socket.h>
#include <sys/time.h>

#include <string>

#include <gtest/gtest.h>

#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core/buffers_to_string.hpp>
#include <boost/beast/core/flat_buffer.hpp>
#include <boost/beast/websocket.hpp>

#include "protocol/protocol.h"

namespace mcvr::test {

class RawStream {
  public:
    /// `receiveBufferBytes` > 0 shrinks the socket's receive buffer before
    /// connecting, so that a peer that does not read stalls the server's
    /// writes after a few kilobytes instead of megabytes.
    RawStream(uint16_t port, const std::string& volume, int receiveBufferBytes = 0) : ws_(io_) {
        auto& socket = ws_.next_layer();
        socket.open(boost::asio::ip::tcp::v4());
        if (receiveBufferBytes > 0)
            socket.set_option(boost::asio::socket_base::receive_buffer_size(receiveBufferBytes));
        socket.connect({boost::asio::ip::make_address("127.0.0.1"), port});
        timeval tv{10, 0};
        setsockopt(socket.native_handle(), SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
        ws_.handshake("127.0.0.1", "/api/v1/volumes/" + volume + "/stream");
    }

    void sendText(const std::string& text) {
        ws_.text(true);
        ws_.write(boost::asio::buffer(text));
    }
    /// Closes the socket with no WebSocket close, as a client that dies does.
    void abort() {
        boost::system::error_code ec;
        ws_.next_layer().close(ec);
    }
    void sendBinary(const std::string& bytes) {
        ws_.binary(true);
        ws_.write(boost::asio::buffer(bytes));
    }
    void hello(int64_t version = protocol::kProtocolVersion) {
        sendText(
            protocol::serialize(protocol::ClientMessage{protocol::Hello{version, "raw-test/1"}}));
    }

    /// hello, and the welcome that must answer it.
    void greet() {
        hello();
        const protocol::ServerMessage m = readMessage();
        EXPECT_TRUE(std::holds_alternative<protocol::Welcome>(m)) << protocol::messageType(m);
    }

    /// The next message, text or binary (then *binary is set).
    std::string readRaw(bool* binary) {
        boost::beast::flat_buffer buffer;
        ws_.read(buffer);
        *binary = ws_.got_binary();
        return boost::beast::buffers_to_string(buffer.data());
    }

    /// The next text message from the server, parsed.
    protocol::ServerMessage readMessage() {
        boost::beast::flat_buffer buffer;
        ws_.read(buffer);
        return protocol::parseServerMessage(boost::beast::buffers_to_string(buffer.data()));
    }
    /// Whether the server closes the connection (rather than sending more);
    /// a failure says what the read got instead.
    ::testing::AssertionResult closedByServer() {
        boost::beast::flat_buffer buffer;
        boost::beast::error_code ec;
        ws_.read(buffer, ec);
        // A socket the close handshake has already torn down reads as not connected.
        if (ec == boost::beast::websocket::error::closed || ec == boost::asio::error::eof ||
            ec == boost::asio::error::connection_reset || ec == boost::asio::error::not_connected)
            return ::testing::AssertionSuccess();
        if (!ec)
            return ::testing::AssertionFailure()
                   << "the server sent " << buffer.size() << " more bytes: "
                   << boost::beast::buffers_to_string(buffer.data()).substr(0, 200);
        return ::testing::AssertionFailure() << "the read ended with " << ec.message();
    }

  private:
    boost::asio::io_context io_;
    boost::beast::websocket::stream<boost::asio::ip::tcp::socket> ws_;
};

}  // namespace mcvr::test

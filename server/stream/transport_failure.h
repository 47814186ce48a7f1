#pragma once
// A transport operation of a stream connection that failed, in the terms
// the protocol machine decides on: the adapter sorts its error codes into
// these kinds, and the machine chooses the close reason.

#include <string>
#include <string_view>

namespace mcvr::server {

struct TransportFailure {
    enum class Operation { Upgrade, Read, Write };
    enum class Kind {
        Closed,    ///< the close handshake has ended the connection
        Timeout,   ///< the peer was silent past the idle timeout
        TooBig,    ///< a message over the read limit
        PeerGone,  ///< end of stream, reset, broken pipe
        Other,
    };

    Operation operation;
    Kind kind;
    std::string message;  ///< the transport's words, for Other
};

/// "upgrade", "read" or "write".
std::string_view operationName(TransportFailure::Operation operation);

}  // namespace mcvr::server

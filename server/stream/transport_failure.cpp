#include "server/stream/transport_failure.h"

namespace mcvr::server {

std::string_view operationName(TransportFailure::Operation operation) {
    switch (operation) {
        case TransportFailure::Operation::Upgrade:
            return "upgrade";
        case TransportFailure::Operation::Read:
            return "read";
        case TransportFailure::Operation::Write:
            return "write";
    }
    return "transport";
}

}  // namespace mcvr::server

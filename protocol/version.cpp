#include "protocol/version.h"

namespace mcvr::protocol {

std::string supportedVersionsText() {
    if (kMinProtocolVersion == kProtocolVersion) return std::to_string(kProtocolVersion);
    return std::to_string(kMinProtocolVersion) + ".." + std::to_string(kProtocolVersion);
}

std::string versionMismatchText(int64_t clientVersion) {
    const std::string upgrade =
        clientVersion > kProtocolVersion ? "upgrade the server" : "upgrade the client";
    return "the client speaks mcvr stream protocol " + std::to_string(clientVersion) +
           " and this server speaks " + supportedVersionsText() + ": " + upgrade;
}

}  // namespace mcvr::protocol

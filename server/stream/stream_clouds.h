#pragma once
// The clouds one stream may send, as its protocol machine asks for them:
// the server's cloud cache for the stream's volume (CacheClouds), or a fake
// in tests. Refusals come as ProtocolErrors with the code the client is to
// see, so that the machine tells them on as they are.

#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "protocol/cloud_params.h"
#include "server/cache/cloud_cache.h"
#include "server/stream/chunk_source.h"

namespace mcvr::server {

class StreamClouds {
  public:
    virtual ~StreamClouds() = default;

    /// Where the cloud of the stream's volume with `params` stands, after
    /// starting its build or joining the one running. Throws ProtocolError
    /// (busy) when no build can be queued.
    virtual CloudStatus request(const protocol::CloudParams& params) = 0;
    /// The checked file of cloud `hash`, if there is one. An unchecked file
    /// found for it starts a check and sets `*checking` (when given) where
    /// the stream may see that cloud once it is checked.
    virtual std::optional<std::filesystem::path> find(const std::string& hash, bool* checking) = 0;
    /// The chunks of a file find() gave. Throws Error when it cannot be read.
    virtual std::unique_ptr<ChunkSource> open(const std::filesystem::path& path) = 0;
};

}  // namespace mcvr::server

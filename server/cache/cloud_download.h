#pragma once
// The response that sends a cloud file (GET /api/v1/clouds/{hash}). Clouds
// are immutable and named by content, so the hash is a strong ETag and
// caches may keep them forever; any byte prefix of one is a coarser valid
// cloud, so ranges are served (one per request: 206 with Content-Range,
// 416 when no byte of it exists), and If-None-Match gives 304.

#include <string>
#include <string_view>

#include "server/cache/cloud_cache.h"
#include "server/net/http_message.h"

namespace mcvr::server {

// A year is the longest max-age HTTP caches are asked to honour;
// "immutable" tells browsers not to revalidate within it either.
inline constexpr std::string_view kPublicCloudCaching = "public, max-age=31536000, immutable";

/// The response to `request` for the checked cloud `file` with content
/// hash `hash`; a guarded cloud's says `cacheControl` (private). Throws
/// HttpError 503 when the file changed since it was checked (it is checked
/// again before it is served).
Response cloudDownload(const Request& request, const std::string& hash, const CloudFile& file,
                       std::string_view cacheControl = kPublicCloudCaching);

/// Whether an If-None-Match value matches the entity tag `etag` ("\"h\""):
/// "*", or a list holding the tag, weak (W/) or strong.
bool noneMatchHits(std::string_view ifNoneMatch, std::string_view etag);

}  // namespace mcvr::server

#pragma once
// How the image routes (render, its progressive stream, IIIF) share their
// answers with pages of other sites: an answer that shows a volume the
// tokens file names (to a request with its token or a signed URL) is
// guarded, every other answer public, refusals included; and a page's
// script may read the headers that describe the image (CorsPolicy has the
// rules).

#include <functional>
#include <string>

#include "server/catalogue/volume_access.h"
#include "server/net/router.h"

namespace mcvr::server {

/// The headers of an image answer a page may read: its samples and
/// estimated error, its tag, and when to retry a 503.
inline constexpr const char* kImageExposeHeaders = "X-Samples, X-Estimated-RMSE, ETag, Retry-After";

/// The CORS rule of an image route whose request names its volume as
/// `volumeOf` says ("" when it names none a guard could apply to).
CrossOriginRoute imageCrossOrigin(const CorsPolicy& policy, const VolumeAccess& access,
                                  std::function<std::string(const RouteRequest&)> volumeOf,
                                  CorsPolicy::Fallback fallback);

}  // namespace mcvr::server

#include "server/render/image_cross_origin.h"

namespace mcvr::server {

CrossOriginRoute imageCrossOrigin(const CorsPolicy& policy, const VolumeTokens& tokens,
                                  std::function<std::string(const RouteRequest&)> volumeOf,
                                  CorsPolicy::Fallback fallback) {
    // Only an answer that shows a guarded volume is guarded; a refused
    // request gets the absent volume's answer, public like it, so that what
    // a page may read of it tells nothing that the name is guarded.
    auto audience = [&tokens, volumeOf = std::move(volumeOf)](const RouteRequest& r) {
        const std::string volume = volumeOf(r);
        return tokens.guards(volume) && tokens.allows(volume, r.request)
                   ? CorsPolicy::Audience::Guarded
                   : CorsPolicy::Audience::Public;
    };
    return {&policy, std::move(audience), fallback, kImageExposeHeaders};
}

}  // namespace mcvr::server

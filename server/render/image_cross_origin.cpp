#include "server/render/image_cross_origin.h"

namespace mcvr::server {

CrossOriginRoute imageCrossOrigin(const CorsPolicy& policy, const VolumeTokens& tokens,
                                  std::function<std::string(const RouteRequest&)> volumeOf,
                                  CorsPolicy::Fallback fallback) {
    auto audience = [&tokens, volumeOf = std::move(volumeOf)](const RouteRequest& r) {
        return tokens.guards(volumeOf(r)) ? CorsPolicy::Audience::Guarded
                                          : CorsPolicy::Audience::Public;
    };
    return {&policy, std::move(audience), fallback, kImageExposeHeaders};
}

}  // namespace mcvr::server

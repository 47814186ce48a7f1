#include "server/render/image_cross_origin.h"

namespace mcvr::server {

CrossOriginRoute imageCrossOrigin(const CorsPolicy& policy, const VolumeAccess& access,
                                  std::function<std::string(const RouteRequest&)> volumeOf,
                                  CorsPolicy::Fallback fallback) {
    // Only an answer that shows a guarded volume (to its token or a signed
    // URL of it) is guarded; a refused request gets the absent volume's
    // answer, public like it, so that what a page may read of it tells
    // nothing that the name is guarded.
    auto audience = [&access, volumeOf = std::move(volumeOf)](const RouteRequest& r) {
        const std::string volume = volumeOf(r);
        if (!access.tokens().guards(volume)) return CorsPolicy::Audience::Public;
        try {
            access.openImages(volume, r.request, VolumeAccess::ticketOf(r.target.query));
            return CorsPolicy::Audience::Guarded;
        } catch (const std::exception&) {
            return CorsPolicy::Audience::Public;
        }
    };
    return {&policy, std::move(audience), fallback, kImageExposeHeaders};
}

}  // namespace mcvr::server

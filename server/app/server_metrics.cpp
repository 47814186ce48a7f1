#include "server/app/server_metrics.h"

namespace mcvr::server {

std::string ServerMetrics::text() const {
    std::string out;
    http.text(out);
    cache.text(out);
    render.text(out);
    stream.text(out);
    return out;
}

}  // namespace mcvr::server

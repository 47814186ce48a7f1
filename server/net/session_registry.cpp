#include "server/net/session_registry.h"

namespace mcvr::server {

void SessionRegistry::add(const std::shared_ptr<StoppableSession>& session) {
    std::lock_guard lock(mutex_);
    std::erase_if(sessions_, [](const auto& w) { return w.expired(); });
    sessions_.push_back(session);
}

void SessionRegistry::stopAll() {
    std::vector<std::shared_ptr<StoppableSession>> open;
    {
        std::lock_guard lock(mutex_);
        for (const auto& w : sessions_)
            if (auto s = w.lock()) open.push_back(std::move(s));
    }
    for (const auto& s : open) s->stop();
}

}  // namespace mcvr::server

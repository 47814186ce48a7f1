#pragma once
// The open connections of a server, HTTP and WebSocket alike, kept so that a
// graceful shutdown can tell each one to stop. Sessions own themselves
// (shared_ptr held by their pending handlers); the registry only holds weak
// references and forgets the ones that are gone.

#include <memory>
#include <mutex>
#include <vector>

namespace mcvr::server {

/// A connection that a shutdown can ask to finish what it is doing and close.
class StoppableSession {
  public:
    virtual ~StoppableSession() = default;
    /// Safe from any thread; returns at once.
    virtual void stop() = 0;
};

class SessionRegistry {
  public:
    void add(const std::shared_ptr<StoppableSession>& session);
    /// Calls stop() on every session still open.
    void stopAll();

  private:
    std::mutex mutex_;
    std::vector<std::weak_ptr<StoppableSession>> sessions_;
};

}  // namespace mcvr::server

#pragma once
// Temporary files removed when the process is interrupted. SIGINT, SIGTERM
// and SIGHUP end a process without running destructors, so a temporary
// file that its owner would remove on any failure stays behind unless the
// signal handler removes it. Programs install the handlers once; writers of
// temporary files register each file for as long as it exists.

#include <filesystem>

namespace mcvr {

/// Installs handlers for SIGINT, SIGTERM and SIGHUP that remove every file
/// registered at that moment, then end the process as the signal would
/// have. Signals the process ignores stay ignored.
void removeTemporariesOnInterrupt();

/// Registers a file for removal on interruption while this object lives.
/// At most kSlots files are registered at once; others are not (the owner
/// still removes them on any failure it survives).
class InterruptCleanup {
  public:
    static constexpr int kSlots = 64;

    explicit InterruptCleanup(const std::filesystem::path& path);
    ~InterruptCleanup();
    InterruptCleanup(const InterruptCleanup&) = delete;
    InterruptCleanup& operator=(const InterruptCleanup&) = delete;

  private:
    int slot_ = -1;
};

}  // namespace mcvr

#include "core/util/interrupt_cleanup.h"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <climits>
#include <cstring>

namespace mcvr {
namespace {

enum SlotState : int { kFree, kWriting, kRegistered };

// Fixed storage: the handler may read it at any moment, and may neither
// allocate nor take a lock.
struct Slot {
    std::atomic<int> state{kFree};
    char path[PATH_MAX];
};

Slot slots[InterruptCleanup::kSlots];

extern "C" void removeAndReraise(int signal) {
    for (Slot& s : slots)
        if (s.state.load(std::memory_order_acquire) == kRegistered) ::unlink(s.path);
    struct sigaction fallback {};
    fallback.sa_handler = SIG_DFL;
    sigemptyset(&fallback.sa_mask);
    ::sigaction(signal, &fallback, nullptr);
    ::raise(signal);
}

}  // namespace

void removeTemporariesOnInterrupt() {
    for (int signal : {SIGINT, SIGTERM, SIGHUP}) {
        struct sigaction old {};
        ::sigaction(signal, nullptr, &old);
        if (old.sa_handler == SIG_IGN) continue;  // nohup and the like keep their choice
        struct sigaction handler {};
        handler.sa_handler = removeAndReraise;
        sigemptyset(&handler.sa_mask);
        ::sigaction(signal, &handler, nullptr);
    }
}

InterruptCleanup::InterruptCleanup(const std::filesystem::path& path) {
    const std::string& text = path.native();
    if (text.size() >= PATH_MAX) return;
    for (int i = 0; i < kSlots; ++i) {
        int expected = kFree;
        if (!slots[i].state.compare_exchange_strong(expected, kWriting)) continue;
        std::memcpy(slots[i].path, text.c_str(), text.size() + 1);
        slots[i].state.store(kRegistered, std::memory_order_release);
        slot_ = i;
        return;
    }
}

InterruptCleanup::~InterruptCleanup() {
    if (slot_ >= 0) slots[slot_].state.store(kFree, std::memory_order_release);
}

}  // namespace mcvr

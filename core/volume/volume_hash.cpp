#include "core/volume/volume_hash.h"

#include <bit>
#include <cstring>

#include "core/volume/slab_walk.h"

namespace mcvr {
namespace {

// MurmurHash3's 64-bit finalizer: every input bit affects every output bit.
uint64_t avalanche(uint64_t h) {
    h ^= h >> 33;
    h *= 0xFF51AFD7ED558CCDull;
    h ^= h >> 33;
    h *= 0xC4CEB9FE1A85EC53ull;
    h ^= h >> 33;
    return h;
}

void appendHex(std::string& out, uint64_t v) {
    static const char digits[] = "0123456789abcdef";
    for (int shift = 60; shift >= 0; shift -= 4) out += digits[(v >> shift) & 0xF];
}

uint64_t pair(uint32_t lo, uint32_t hi) {
    return uint64_t(lo) | (uint64_t(hi) << 32);
}

}  // namespace

void VolumeHasher::updateWord(uint64_t word) {
    mix(word);
}

void VolumeHasher::update(std::span<const float> samples) {
    if (samples.empty()) return;
    samples_ += samples.size();
    const float* p = samples.data();
    size_t n = samples.size();
    if (hasPending_) {
        mix(pair(pending_, std::bit_cast<uint32_t>(p[0])));
        hasPending_ = false;
        ++p;
        --n;
    }
    // Locals let the compiler keep both lanes in registers; the two chains
    // are independent, so they run side by side.
    uint64_t a = a_, b = b_;
    for (size_t i = 0; i + 1 < n; i += 2) {
        uint64_t w;
        std::memcpy(&w, p + i, sizeof w);
        a = (a ^ w) * 0x9E3779B97F4A7C15ull;
        a ^= a >> 32;
        b = (b + w) * 0xC2B2AE3D27D4EB4Full;
        b ^= b >> 29;
    }
    a_ = a;
    b_ = b;
    if (n % 2 == 1) {
        pending_ = std::bit_cast<uint32_t>(p[n - 1]);
        hasPending_ = true;
    }
}

std::string VolumeHasher::hex() const {
    VolumeHasher h = *this;
    if (h.hasPending_) h.mix(pair(h.pending_, 1));  // the 1 marks the odd sample
    h.mix(h.samples_);
    const uint64_t hi = avalanche(h.a_ ^ (h.b_ << 1 | h.b_ >> 63));
    const uint64_t lo = avalanche(h.b_ + hi);
    std::string out;
    out.reserve(32);
    appendHex(out, hi);
    appendHex(out, lo);
    return out;
}

VolumeHasher VolumeHasher::forVolume(const VolumeInfo& info) {
    VolumeHasher hasher;
    for (int a = 0; a < 3; ++a) hasher.updateWord(static_cast<uint64_t>(info.dims[a]));
    for (int a = 0; a < 3; ++a) hasher.updateWord(std::bit_cast<uint64_t>(info.spacing[a]));
    return hasher;
}

std::string hashVolume(SlabSource& source) {
    VolumeHasher hasher = VolumeHasher::forVolume(source.info());
    forEachSlab(source, [&](std::span<const float> samples, int64_t) { hasher.update(samples); });
    return hasher.hex();
}

}  // namespace mcvr

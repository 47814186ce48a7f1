#include "core/volume/volume_hash.h"

#include <algorithm>
#include <bit>
#include <cstring>
#include <iterator>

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
    const float* const end = p + samples.size();
    const auto word = [](const float* q) {
        uint64_t w;
        std::memcpy(&w, q, sizeof w);
        return w;
    };
    if (hasPending_) {
        mix(pair(pending_, std::bit_cast<uint32_t>(*p++)));
        hasPending_ = false;
    }
    for (; words_ % kLanes != 0 && end - p >= 2; p += 2) mix(word(p));
    // A copy of the lanes lets the compiler keep all the chains in registers.
    Lane lanes[kLanes];
    std::copy(std::begin(lanes_), std::end(lanes_), lanes);
    for (; end - p >= 2 * kLanes; p += 2 * kLanes, words_ += kLanes)
        for (int l = 0; l < kLanes; ++l) lanes[l].mix(word(p + 2 * l));
    std::copy(std::begin(lanes), std::end(lanes), lanes_);
    for (; end - p >= 2; p += 2) mix(word(p));
    if (p < end) {
        pending_ = std::bit_cast<uint32_t>(*p);
        hasPending_ = true;
    }
}

std::string VolumeHasher::hex() const {
    VolumeHasher h = *this;
    if (h.hasPending_) h.mix(pair(h.pending_, 1));  // the 1 marks the odd sample
    h.mix(h.samples_);
    Lane folded = h.lanes_[0];
    for (int l = 1; l < kLanes; ++l) {
        folded.mix(h.lanes_[l].a);
        folded.mix(h.lanes_[l].b);
    }
    const uint64_t hi = avalanche(folded.a ^ (folded.b << 1 | folded.b >> 63));
    const uint64_t lo = avalanche(folded.b + hi);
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
    forEachSlab(source, [&](std::span<const float> samples, int64_t) {
        hasher.update(source.valuesBehind(samples));
    });
    return hasher.hex();
}

}  // namespace mcvr

#include "client/received_chunks.h"

#include <algorithm>

#include "core/util/error.h"

namespace mcvr::client {

void ReceivedChunks::setCloud(const CloudHeader& header) {
    std::lock_guard lock(mutex_);
    if (!cloud_) cloud_ = header;
}

std::optional<CloudHeader> ReceivedChunks::cloud() const {
    std::lock_guard lock(mutex_);
    return cloud_;
}

void ReceivedChunks::setCoarse(const CoarseGrid& grid) {
    std::lock_guard lock(mutex_);
    if (!coarse_) coarse_ = grid;
}

std::optional<CoarseGrid> ReceivedChunks::coarse() const {
    std::lock_guard lock(mutex_);
    return coarse_;
}

void ReceivedChunks::setPreview(const CoarseGrid& preview) {
    std::lock_guard lock(mutex_);
    if (!preview_) preview_ = preview;
}

std::optional<CoarseGrid> ReceivedChunks::preview() const {
    std::lock_guard lock(mutex_);
    return preview_;
}

void ReceivedChunks::add(std::span<const protocol::FrameChunk> chunks) {
    std::lock_guard lock(mutex_);
    for (const protocol::FrameChunk& c : chunks) {
        if (c.index != bytes_.size())
            throw ArgumentError("chunk " + std::to_string(c.index) + " received where chunk " +
                                std::to_string(bytes_.size()) + " was due");
        bytes_.emplace_back(c.bytes.begin(), c.bytes.end());
        ends_.push_back((ends_.empty() ? 0 : ends_.back()) + c.count);
    }
}

size_t ReceivedChunks::count() const {
    std::lock_guard lock(mutex_);
    return bytes_.size();
}

uint64_t ReceivedChunks::samples(size_t chunks) const {
    std::lock_guard lock(mutex_);
    chunks = std::min(chunks, ends_.size());
    return chunks == 0 ? 0 : ends_[chunks - 1];
}

size_t ReceivedChunks::chunksNear(uint64_t target) const {
    std::lock_guard lock(mutex_);
    if (ends_.empty()) return 0;
    // The first chunk count whose samples reach the target, or the one
    // before it when that is nearer.
    const size_t above =
        size_t(std::lower_bound(ends_.begin(), ends_.end(), target) - ends_.begin());
    if (above >= ends_.size()) return ends_.size();
    if (above == 0) return 1;
    return target - ends_[above - 1] < ends_[above] - target ? above : above + 1;
}

std::vector<ChunkBytes> ReceivedChunks::range(size_t first, size_t end) const {
    std::lock_guard lock(mutex_);
    end = std::min(end, bytes_.size());
    std::vector<ChunkBytes> out;
    for (size_t i = first; i < end; ++i) out.push_back({bytes_[i], uint64_t(i)});
    return out;
}

}  // namespace mcvr::client

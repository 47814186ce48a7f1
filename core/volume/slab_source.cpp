#include "core/volume/slab_source.h"

#include <algorithm>
#include <cassert>
#include <cstdio>
#include <new>
#include <string>

#include "core/util/error.h"
#include "core/util/parallel.h"

namespace mcvr {

InMemoryVolume::InMemoryVolume(VolumeInfo info, std::vector<float> samples)
    : InMemoryVolume(std::move(info),
                     std::make_shared<const std::vector<float>>(std::move(samples))) {}

InMemoryVolume::InMemoryVolume(VolumeInfo info, std::shared_ptr<const std::vector<float>> samples)
    : info_(std::move(info)), samples_(std::move(samples)) {
    if (static_cast<int64_t>(samples_->size()) != info_.voxelCount())
        throw ArgumentError("in-memory volume '" + info_.name + "' has " +
                            std::to_string(samples_->size()) + " samples but its dimensions need " +
                            std::to_string(info_.voxelCount()));
}

int64_t InMemoryVolume::read(int64_t slices, std::span<float> out) {
    const int64_t n = std::min(slices, info_.dims[2] - nextSlice_);
    if (n <= 0) return 0;
    const size_t count = static_cast<size_t>(n * info_.sliceVoxels());
    assert(out.size() >= count);
    const float* first = samples_->data() + nextSlice_ * info_.sliceVoxels();
    // A large read is split over the cores: one core copies at well under
    // the memory's rate, and preprocessing waits for the copy.
    constexpr int64_t kSplitCopy = int64_t(1) << 20;  // floats
    parallelFor(0, int64_t(count), kSplitCopy, [&](int, int64_t b, int64_t e) {
        std::copy(first + b, first + e, out.data() + b);
    });
    nextSlice_ += n;
    return n;
}

std::span<const float> InMemoryVolume::readInPlace(int64_t slices) {
    const int64_t n = std::clamp<int64_t>(slices, 0, info_.dims[2] - nextSlice_);
    const std::span<const float> out = std::span<const float>(*samples_).subspan(
        size_t(nextSlice_ * info_.sliceVoxels()), size_t(n * info_.sliceVoxels()));
    nextSlice_ += n;
    return out;
}

std::span<const float> readSlices(SlabSource& source, int64_t slices,
                                  UninitializedVector<float>& buffer) {
    if (const std::span<const float> held = source.readInPlace(slices); !held.empty()) return held;
    const int64_t sliceVoxels = source.info().sliceVoxels();
    if (buffer.size() < size_t(slices * sliceVoxels)) resizeSlab(buffer, slices, source.info());
    const int64_t got = source.read(slices, buffer);
    return std::span<const float>(buffer).first(size_t(got * sliceVoxels));
}

namespace {

[[noreturn]] void failAllocation(const VolumeInfo& info, int64_t slices) {
    const double mib = double(slices) * double(info.sliceVoxels()) * sizeof(float) / (1 << 20);
    char size[32];
    std::snprintf(size, sizeof size, "%.0f MiB", mib);
    throw VolumeError(info.path + ": " + std::to_string(slices) + " slices of " +
                      std::to_string(info.dims[0]) + "x" + std::to_string(info.dims[1]) +
                      " samples need " + size +
                      " of memory, which cannot be had: free memory, or check the sizes "
                      "the header gives");
}

}  // namespace

void resizeSlab(UninitializedVector<float>& buffer, int64_t slices, const VolumeInfo& info) {
    try {
        buffer.resize(static_cast<size_t>(slices * info.sliceVoxels()));
    } catch (const std::bad_alloc&) {
        failAllocation(info, slices);
    }
}

std::unique_ptr<InMemoryVolume> readAll(SlabSource& source, std::vector<float>* values) {
    const VolumeInfo& info = source.info();
    std::vector<float> samples;
    try {
        samples.resize(static_cast<size_t>(info.voxelCount()));
    } catch (const std::bad_alloc&) {
        failAllocation(info, info.dims[2]);
    }
    if (values) values->resize(samples.size());
    source.rewind();
    int64_t done = 0;
    while (done < info.dims[2]) {
        const size_t first = static_cast<size_t>(done * info.sliceVoxels());
        const int64_t got =
            source.read(info.dims[2] - done, std::span<float>(samples).subspan(first));
        if (got == 0) break;
        if (values) {
            const auto behind = source.valuesBehind(std::span<const float>(samples).subspan(
                first, static_cast<size_t>(got * info.sliceVoxels())));
            std::copy(behind.begin(), behind.end(), values->begin() + std::ptrdiff_t(first));
        }
        done += got;
    }
    if (done != info.dims[2])
        throw VolumeError(info.path + ": ended after " + std::to_string(done) + " of " +
                          std::to_string(info.dims[2]) + " slices");
    return std::make_unique<InMemoryVolume>(info, std::move(samples));
}

}  // namespace mcvr

#include "core/volume/slab_walk.h"

#include <algorithm>
#include <string>
#include <vector>

#include "core/util/error.h"

namespace mcvr {

void forEachSlab(SlabSource& source,
                 const std::function<void(std::span<const float>, int64_t)>& visit) {
    const VolumeInfo& info = source.info();
    const int64_t sliceVoxels = info.sliceVoxels();
    const int64_t slabSlices = std::clamp<int64_t>(
        kWalkSlabFloats / std::max<int64_t>(1, sliceVoxels), 1, std::max<int64_t>(1, info.dims[2]));
    UninitializedVector<float> slab;
    resizeSlab(slab, slabSlices, info);
    source.rewind();
    int64_t done = 0;
    while (done < info.dims[2]) {
        const int64_t got = source.read(slabSlices, slab);
        if (got <= 0)
            throw VolumeError(info.path + ": ended after " + std::to_string(done) + " of " +
                              std::to_string(info.dims[2]) + " slices");
        visit(std::span<const float>(slab).first(static_cast<size_t>(got * sliceVoxels)), done);
        done += got;
    }
    source.rewind();
}

}  // namespace mcvr

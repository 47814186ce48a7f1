#include "core/sampling/residual_preprocess.h"

#include <algorithm>
#include <cstring>

#include "core/cloud/chunk_schedule.h"
#include "core/cloud/set_chunk.h"
#include "core/sampling/residual_source.h"
#include "core/util/error.h"

namespace mcvr {

CoarseFit defaultCoarseFit(int factor) {
    return factor == 2 ? CoarseFit::TentMean : CoarseFit::BlockMean;
}

namespace {

// The negative part's samples come from a stream of their own, so that the
// two parts' counts in a pixel are independent.
constexpr uint64_t kNegativeSeedKey = 0x6e65676174697665ull;

void checkResidualOptions(const PreprocessOptions& options, int factor) {
    if (!isResidualFactor(factor))
        throw ArgumentError("--residual takes a coarse factor K of 2, 4 or 8, not " +
                            std::to_string(factor));
    if (options.kernel != KernelType::Tent)
        throw ArgumentError("a residual cloud needs the tent kernel (--kernel tent): the " +
                            kernelName(options.kernel) +
                            " kernel's reconstruction of the coarse prediction is not the "
                            "prediction itself, so coarse image and residuals would not add up");
}

// The samples a part is drawn with: its count, or for the methods that take
// 2^m - 1 samples the least such count that holds it (the prefix is kept).
uint64_t drawnSamples(SamplingMethod method, uint64_t wanted) {
    if (method == SamplingMethod::MonteCarlo) return wanted;
    uint64_t m = 1;
    while (m < wanted) m = 2 * m + 1;
    return m;
}

PointCloud drawPart(SlabSource& volume, const CoarseGrid& grid, const PreprocessOptions& options,
                    int sign, uint64_t samples) {
    ResidualSource part(volume, grid, sign);
    PreprocessOptions o = options;
    o.samples = drawnSamples(options.method, samples);
    o.seed = sign > 0 ? options.seed : options.seed ^ kNegativeSeedKey;
    o.coding = ChunkCoding::Plain;
    o.chunkSchedule.clear();
    o.chunkSamples = kMaxChunkSamples;
    PointCloud cloud = preprocess(part, o);
    cloud.resize(samples);
    return cloud;
}

// Samples [first, first + n) of a part to [at, at + n) of the cloud. The
// parts are drawn plain, in the frame of the volume's support; a set-coded
// cloud's frame is that widened to whole cells, so its positions are stored
// again in it (and snapped to their cells after).
void copySamples(const PointCloud& from, uint64_t first, PointCloud& to, uint64_t at, uint64_t n) {
    const bool sameFrame = from.header().frame.lo == to.header().frame.lo &&
                           from.header().frame.hi == to.header().frame.hi;
    if (to.header().positions == PositionEncoding::Float32)
        std::memcpy(to.float32().data() + 3 * at, from.float32().data() + 3 * first,
                    3 * n * sizeof(float));
    else if (sameFrame)
        std::memcpy(to.unorm16().data() + 3 * at, from.unorm16().data() + 3 * first,
                    3 * n * sizeof(uint16_t));
    else
        for (uint64_t s = 0; s < n; ++s) {
            const uint16_t* q = from.unorm16().data() + 3 * (first + s);
            to.set(at + s, from.header().frame.decode(glm::dvec3(q[0], q[1], q[2])));
        }
}

}  // namespace

ResidualCloud preprocessResidual(SlabSource& source, const PreprocessOptions& options, int factor) {
    return drawResidual(source, options, planResidual(source, options, factor));
}

ResidualPlan planResidual(SlabSource& source, const PreprocessOptions& options, int factor) {
    checkResidualOptions(options, factor);
    const VolumeInfo& info = source.info();
    CloudHeader header = cloudHeaderFor(info, options);
    const CoarseFit fit = defaultCoarseFit(factor);
    CoarseGrid grid = fitCoarseGrid(source, factor, fit, &header.volumeHash);
    const ResidualMasses masses = measureResiduals(source, grid);
    if (!(masses.density > 0.0))
        throw VolumeError(info.path + ": every sample is zero: there is nothing to sample " +
                          "(check the file, or its type and byte order)");
    header.totalMass = masses.density * info.spacing.x * info.spacing.y * info.spacing.z;
    header.residual = ResidualFields{factor, coarseFitName(fit), masses.density, masses.positive,
                                     masses.negative};
    if (masses.residual() == 0.0) header.sampleCount = 0;
    header.formatVersion = requiredFormatVersion(header);
    return {std::move(header), std::move(grid)};
}

ResidualCloud drawResidual(SlabSource& source, const PreprocessOptions& options,
                           ResidualPlan plan) {
    const CloudHeader& header = plan.header;
    const CoarseGrid& grid = plan.coarse;
    const std::vector<int> signs = residualChunkSigns(header);
    const SignedCounts counts = residualPrefixCounts(header, header.sampleCount);
    PointCloud cloud(header, PointCloud::Unwritten{});
    for (const int sign : {1, -1}) {
        const uint64_t n = sign > 0 ? counts.positive : counts.negative;
        if (n == 0) continue;
        const PointCloud part = drawPart(source, grid, options, sign, n);
        uint64_t next = 0;
        for (uint64_t c = 0; c < signs.size(); ++c) {
            if (signs[c] != sign) continue;
            const uint64_t first = firstSampleOfChunk(header, c);
            const uint64_t size = chunkSampleCount(header, c);
            copySamples(part, next, cloud, first, size);
            next += size;
        }
    }
    if (cloud.header().chunkCoding == ChunkCoding::Set) snapToCells(cloud);
    return {std::move(cloud), std::move(plan.coarse)};
}

}  // namespace mcvr

#include "core/sampling/residual_choice.h"

#include <cmath>
#include <cstdio>

#include "core/cloud/coarse_section.h"
#include "core/cloud/set_chunk.h"
#include "core/image/image_quantization.h"
#include "core/render/view_budget.h"
#include "core/util/parse.h"

namespace mcvr {

ResidualChoice chooseResidual(SlabSource& source, const PreprocessOptions& options,
                              uint64_t plainSamples, double bytesPerSample) {
    ResidualChoice choice;
    choice.candidates.push_back({0, 1.0, plainSamples, 0, double(plainSamples) * bytesPerSample});
    std::vector<ResidualPlan> plans;
    const std::vector<int> factors{2, 4, 8};
    for (const int factor : factors) {
        ResidualPlan plan = planResidual(source, options, factor);
        const ResidualFields& r = *plan.header.residual;
        ResidualCandidate c;
        c.factor = factor;
        c.share = r.residualMass() / r.densityMass;
        c.samples = uint64_t(std::ceil(double(plainSamples) * c.share * c.share));
        c.coarseBytes = encodeCoarseSection(plan.header, plan.coarse).size();
        c.bytes = double(c.samples) * bytesPerSample + double(c.coarseBytes);
        if (c.bytes < choice.best().bytes) choice.chosen = choice.candidates.size();
        choice.candidates.push_back(c);
        choice.volumeHash = plan.header.volumeHash;
        plans.push_back(std::move(plan));
        if (options.progress)
            options.progress("choose", double(plans.size()) / double(factors.size()));
    }
    if (choice.chosen > 0) choice.plan = std::move(plans[choice.chosen - 1]);
    return choice;
}

ResidualChoice chooseResidualFor(SlabSource& source, const PreprocessOptions& options,
                                 const std::optional<ImageTarget>& target) {
    const uint64_t plain =
        target ? samplesForZoomedImage({target->width, target->height}, target->maxZoom)
               : samplesForOneGrayLevel({512, 512});
    const CloudHeader header = cloudHeaderFor(source.info(), options);
    const double bytes = header.chunkCoding == ChunkCoding::Set
                             ? uniformSetBytesPerSample(header)
                             : double(positionBytes(header.positions));
    return chooseResidual(source, options, plain, bytes);
}

std::string describeCandidate(const ResidualCandidate& c) {
    const std::string name = c.factor == 0 ? "plain" : "K = " + std::to_string(c.factor);
    char line[160];
    std::snprintf(line, sizeof line, "%-6s D/F %.3f, %s samples, %.2f MB (coarse grid %.2f MB)",
                  name.c_str(), c.share, formatCount(c.samples).c_str(), c.bytes / 1e6,
                  double(c.coarseBytes) / 1e6);
    return line;
}

}  // namespace mcvr

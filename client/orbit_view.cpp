#include "client/orbit_view.h"

#include <algorithm>
#include <chrono>

#include "core/render/image_quantization.h"
#include "core/shading/normal_pass.h"
#include "core/util/error.h"

namespace mcvr::client {

OrbitView::OrbitView(const CloudHeader& cloud, const ReceivedChunks& chunks,
                     const ViewSettings& settings, double frameBudgetSeconds)
    : cloud_(cloud),
      chunks_(chunks),
      decoder_(cloud),
      settings_(settings),
      budget_(frameBudgetSeconds),
      counts_(settings.size) {
    if (settings_.mode == RenderMode::XRay) return;
    weighted_.emplace(settings_.size, channels());
    if (settings_.mode != RenderMode::Shaded) return;
    const auto& names = cloud_.attributes;
    const auto normal = std::find(names.begin(), names.end(), kNormalAttribute);
    if (normal == names.end())
        throw ArgumentError("cloud " + cloud_.contentHash() +
                            " has no normals, which a shaded view needs: ask the server for "
                            "the cloud with normals");
    normalIndex_ = size_t(normal - names.begin());
    table_ = std::make_unique<ShadingTable>(settings_.scene);
}

OrbitView::~OrbitView() = default;

void OrbitView::drag(double dx, double dy) {
    if (dx == 0 && dy == 0) return;
    ViewParams& v = settings_.view;
    v.azimuthDeg += kDegreesPerPixel * dx;
    v.elevationDeg = std::clamp(v.elevationDeg + kDegreesPerPixel * dy, -90.0, 90.0);
    moved_ = true;
}

void OrbitView::setOnePass(OnePassImage onePass) {
    if (weighted_) onePass_ = std::move(onePass);
}

uint64_t OrbitView::samples() const {
    return weighted_ ? weighted_->total() : counts_.total();
}

std::vector<uint8_t> OrbitView::pixels() const {
    if (weighted_) return quantize(*weighted_, settings_.brightness);
    return quantize(counts_, settings_.brightness);
}

double OrbitView::estimatedRmsGray() const {
    if (samples() == 0) return 0.0;
    if (weighted_) return mcvr::estimatedRmsGray(*weighted_, settings_.brightness);
    return mcvr::estimatedRmsGray(counts_, settings_.brightness);
}

// Chunks whose samples the last frames' rate draws within the budget; one
// chunk before any frame was timed.
size_t OrbitView::chunksForBudget() const {
    if (!rate_) return 1;
    return chunks_.chunksNear(uint64_t(*rate_ * budget_));
}

void OrbitView::reset() {
    counts_.reset();
    if (weighted_) weighted_->reset();
    drawn_ = 0;
    onePassShown_ = false;
}

// The weights of each chunk's samples, in the order the chunk holds them:
// a whole chunk is the same set of samples in any order.
void OrbitView::addWeighted(const std::vector<ChunkBytes>& chunks, const Camera& camera) {
    const SampleWeighting weighting{table_.get(), settings_.scene.depthCue};
    for (const ChunkBytes& c : chunks) {
        decoder_.decode(c.bytes, c.index, decoded_);
        const std::span<const uint8_t> normals =
            normalIndex_ ? std::span<const uint8_t>(decoded_.attributes[*normalIndex_])
                         : std::span<const uint8_t>();
        weighted_->add(cloud_, decoded_.positions(), normals, camera, weighting);
    }
}

void OrbitView::draw(size_t end) {
    const auto start = std::chrono::steady_clock::now();
    const uint64_t before = samples();
    const Camera camera(cloud_.volume, settings_.view, settings_.size);
    const std::vector<ChunkBytes> chunks = chunks_.range(drawn_, end);
    if (weighted_)
        addWeighted(chunks, camera);
    else
        counts_.addChunks(decoder_, chunks, camera);
    drawn_ = end;
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    // Frames of a few microseconds time the clock, not the drawing.
    if (seconds < 2e-5) return;
    const double rate = double(samples() - before) / seconds;
    rate_ = rate_ ? 0.5 * (*rate_ + rate) : rate;
}

bool OrbitView::update() {
    const size_t held = chunks_.count();
    if (moved_) {
        moved_ = false;
        const auto start = std::chrono::steady_clock::now();
        reset();
        draw(std::min(held, chunksForBudget()));
        const double seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        drags_.slowestSeconds = std::max(drags_.slowestSeconds, seconds);
        drags_.totalSeconds += seconds;
        const uint64_t heldSamples = chunks_.samples(held);
        if (drags_.frames++ == 0 || samples() < drags_.fewestSamples) {
            drags_.fewestSamples = samples();
            drags_.heldAtFewest = heldSamples;
        }
        return true;
    }
    if (drawn_ >= held) {
        if (!onePass_ || onePassShown_) return false;
        // The one-pass image holds every chunk received, as the image does now.
        weighted_ = onePass_(settings_.view);
        onePassShown_ = true;
        return true;
    }
    // The next slice: as many samples again as the budget allows.
    const uint64_t target = samples() + (rate_ ? uint64_t(*rate_ * budget_) : 0);
    draw(std::max(drawn_ + 1, std::min(held, chunks_.chunksNear(target))));
    return true;
}

}  // namespace mcvr::client

#pragma once
// What the client makes of the samples it receives: one accumulator for its
// view, added to chunk by chunk exactly as the offline renderer adds a
// cloud (Accumulator::add on decoded chunk positions), frames written at
// each doubling of the sample count, the final images, and the estimated
// error that tells when the image needs no more.

#include <filesystem>
#include <memory>
#include <optional>

#include "core/cloud/chunk_codec.h"
#include "core/cloud/cloud_header.h"
#include "core/render/accumulator.h"
#include "core/render/camera.h"
#include "core/render/progressive_frames.h"

namespace mcvr::client {

struct ViewSettings {
    ImageSize size{512, 512};
    ViewParams view;
    double brightness = 1.0 / 16.0;
    std::filesystem::path outDir = "view";
};

class ProgressiveView {
  public:
    explicit ProgressiveView(const ViewSettings& settings);

    const ViewSettings& settings() const { return settings_; }
    /// Sets up the camera for the cloud's volume. A resumed stream passes
    /// the same cloud again; another cloud is an ArgumentError (its samples
    /// cannot be mixed with those already held).
    void setCloud(const CloudHeader& header);
    const std::optional<CloudHeader>& cloud() const { return cloud_; }

    /// Adds decoded chunks (of the cloud given to setCloud), then writes a
    /// frame if a doubling of the sample count was crossed.
    void add(const std::vector<DecodedChunk>& chunks);

    const Accumulator& accumulator() const { return acc_; }
    uint64_t samples() const { return acc_.total(); }
    double estimatedRmsGray() const;

    /// DIR/final.png (Eq. 15) and DIR/final.exr (I, one float channel).
    void writeFinal() const;

  private:
    ViewSettings settings_;
    Accumulator acc_;
    ProgressiveFrames frames_;
    std::optional<CloudHeader> cloud_;
    std::unique_ptr<Camera> camera_;
};

}  // namespace mcvr::client

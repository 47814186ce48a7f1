#pragma once
// The frames of a progressive refinement, written to a folder at each
// doubling of the sample count: frame_NN_SAMPLES.png (Eq. 15) and a
// frames.csv listing each frame's samples and estimated error. The offline
// `render --progressive` and the streaming client write the same sequence.

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <vector>

#include "core/render/accumulator.h"
#include "core/render/film.h"
#include "core/render/weighted_accumulator.h"

namespace mcvr {

class ProgressiveFrames {
  public:
    /// The first frame once `firstFrame` samples are in; creates `dir`.
    ProgressiveFrames(const std::filesystem::path& dir, double brightness,
                      uint64_t firstFrame = 16384);

    /// The sample count at which the next frame is due.
    uint64_t next() const { return next_; }
    /// Writes a frame of `acc` if it holds next() samples or more; returns
    /// whether it did.
    bool offer(const Accumulator& acc);
    /// Writes a frame of `acc` now; the next one is due at the first
    /// doubling past its count. Returns the frame's estimated RMS error in
    /// gray levels.
    double write(const Accumulator& acc);
    /// The same for a shaded or depth-cued image (Eq. 15 on each channel).
    double write(const WeightedAccumulator& acc);
    /// Writes a frame of `film` if it holds next() samples or more; returns
    /// whether it did.
    bool offer(const Film& film);
    /// Writes a frame of `film` now, at the film's brightness (Eq. 15 on
    /// each channel); the next one is due at the first doubling past its
    /// count. Returns the frame's estimated RMS error in gray levels.
    double write(const Film& film);
    /// Whether a frame is due at `samples`.
    bool due(uint64_t samples) const { return samples >= next_; }
    int frames() const { return frame_; }

  private:
    double writeFrame(uint64_t samples, const std::vector<uint8_t>& pixels, ImageSize size,
                      int channels, double rms);

    std::filesystem::path dir_;
    double brightness_;
    std::ofstream csv_;
    uint64_t next_;
    int frame_ = 0;
};

}  // namespace mcvr

#pragma once
// The frames of a progressive refinement, written to a folder at each
// doubling of the sample count: frame_NN_SAMPLES.png (Eq. 15) and a
// frames.csv listing each frame's samples and estimated error. The offline
// `render --progressive` and the streaming client write the same sequence.

#include <cstdint>
#include <filesystem>
#include <fstream>

#include <functional>
#include <string>

#include "core/render/film.h"
#include "core/render/residual_film.h"

namespace mcvr {

class ProgressiveFrames {
  public:
    /// The first frame once `firstFrame` samples are in; creates `dir`.
    explicit ProgressiveFrames(const std::filesystem::path& dir, uint64_t firstFrame = 16384);

    /// The sample count at which the next frame is due.
    uint64_t next() const { return next_; }
    /// Writes a frame of `film` now (Eq. 15 on each channel, at the film's
    /// brightness); the next one is due at the first doubling past its
    /// count. Returns the frame's estimated RMS error in gray levels.
    double write(const Film& film);
    /// The same for a residual cloud's image: coarse image plus the
    /// residual estimate, its first frame the coarse image alone.
    double write(const ResidualFilm& film);
    /// Whether a frame is due at `samples`.
    bool due(uint64_t samples) const { return samples >= next_; }
    int frames() const { return frame_; }

  private:
    double record(uint64_t samples, double rms,
                  const std::function<void(const std::string&)>& writePng);

    std::filesystem::path dir_;
    std::ofstream csv_;
    uint64_t next_;
    int frame_ = 0;
};

}  // namespace mcvr

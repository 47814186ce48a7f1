#pragma once
// The X-ray image of a residual cloud: the exact projection of the coarse
// part h (coarseImage) plus the Monte Carlo estimate of the residual's,
// (D+/F) n+/m+ - (D-/F) n-/m- per pixel in the normalized intensity of
// CONVENTIONS.md, each sign's samples counted on an X-ray Film of its own.
// The estimate is unbiased once both signs that have mass have samples, and
// its variance per pixel is (D+/F)^2 I+(1 - I+)/m+ + (D-/F)^2 I-(1 - I-)/m-.

#include <cstdint>
#include <span>
#include <vector>

#include "core/reference/numerical_image.h"
#include "core/render/film.h"
#include "core/sampling/coarse_grid.h"

namespace mcvr {

/// The fine volume of the values g(x_i) (predictSlice), whose tent
/// reconstruction is h, for `info`'s geometry.
InMemoryVolume predictedVolume(const CoarseGrid& grid, const VolumeInfo& info);

/// I_h = (integral over the pixel of h) / F for every pixel, by the
/// numerical integrator of the reference (exact to its stated error).
/// `cloud` must be a residual cloud whose coarse grid is `grid`.
std::vector<double> coarseImage(const CoarseGrid& grid, const CloudHeader& cloud,
                                const Camera& camera, const NumericalImageOptions& options = {});

class ResidualFilm {
  public:
    /// Throws ArgumentError for a cloud that is not residual, a coarse image
    /// of another size, and any mode but X-ray: the shading and depth-cue
    /// weights would have to be applied to h exactly as well.
    ResidualFilm(const CloudHeader& cloud, const FilmSettings& settings,
                 std::vector<double> coarse);

    /// Samples [first, end) of `cloud` (the film's, in memory), each to the
    /// film of its chunk's sign.
    void addSamples(const PointCloud& cloud, uint64_t first, uint64_t end, const Camera& camera);
    /// Every sample of decoded chunk `index` of the film's cloud, to the
    /// film of its sign (a stream's chunks, as they arrive). Throws
    /// ArgumentError for an index past the cloud's chunks.
    void add(const DecodedChunk& chunk, uint64_t index, const Camera& camera);
    /// Every sample of whole chunks (framed bytes), each to the film of its
    /// sign. Throws as Film::addChunks does, and as add() for an index.
    void addChunks(std::span<const ChunkBytes> chunks, const Camera& camera);

    ImageSize size() const { return settings_.size; }
    uint64_t samples() const { return positive_.samples() + negative_.samples(); }
    std::vector<float> intensity() const;
    std::vector<double> standardErrors() const;
    /// Infinite while a sign that has mass has no samples.
    double estimatedRmsGray() const;
    std::vector<uint8_t> pixels() const;

  private:
    double weight(int sign) const;
    Film& filmOf(uint64_t chunk);

    CloudHeader cloud_;
    FilmSettings settings_;
    std::vector<double> coarse_;
    std::vector<int> signs_;
    Film positive_, negative_;
};

}  // namespace mcvr

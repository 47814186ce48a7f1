#pragma once
// The image of a cloud's samples, from the samples to its pixels, made the
// one way every tool makes it (pbrt calls this a film). Samples come in as
// decoded blocks, as chunk bytes (plain or set-coded, whole chunks or the
// first samples of one) or as a range of an in-memory cloud; out come the
// count M, the intensity I = M_uv / M (CONVENTIONS.md), its error, Eq. 15's
// 8-bit pixels, and image files and encoded images of both. X-ray films
// count samples in an Accumulator; shaded and depth-cued films sum weights
// in a WeightedAccumulator.
//
// Counts are integers, so an X-ray image is the same whichever way its
// samples were split into adds. Weighted sums are floats, whose last bits
// depend on the split: two shaded or depth-cued images are equal bit for
// bit when each added the same prefix in one addSamples(), which is how
// `render`, the server's images and the client's written images make them.

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/cloud/chunk_codec.h"
#include "core/cloud/cloud_header.h"
#include "core/cloud/point_cloud.h"
#include "core/image/image_format.h"
#include "core/image/image_quantization.h"
#include "core/render/accumulator.h"
#include "core/render/camera.h"
#include "core/render/weighted_accumulator.h"
#include "core/shading/render_mode.h"
#include "core/shading/shading_scene.h"
#include "core/shading/shading_table.h"

namespace mcvr {

/// What a film shows and how brightly it is displayed.
struct FilmSettings {
    ImageSize size{512, 512};
    RenderMode mode = RenderMode::XRay;
    ShadingScene scene;  ///< lights (shaded) and depth cue (shaded, depth); unused for X-ray
    double brightness = kDefaultBrightness;  ///< B of Eq. 15
};

/// What a shaded film of a cloud without normals tells the user to do,
/// unless its caller knows a better way to the normals.
inline constexpr std::string_view kNormalsRemedy = "preprocess with --normals";

class Film {
  public:
    /// An empty film of the samples of the cloud `cloud` describes. Throws
    /// ArgumentError for a size outside 1 .. kMaxImageSide, a brightness
    /// Eq. 15 cannot use, and for a shaded film of a cloud without normals:
    /// "cloud HASH has no normals, which a shaded image needs: " + remedy.
    Film(const CloudHeader& cloud, const FilmSettings& settings,
         std::string_view normalsRemedy = kNormalsRemedy);
    /// A film holding the weighted sums of a shaded or depth-cued image made
    /// elsewhere (the one-pass image of a view). Throws as above, and
    /// ArgumentError when `sums` is not of the settings' size and channels.
    Film(const CloudHeader& cloud, const FilmSettings& settings, WeightedAccumulator sums);

    const FilmSettings& settings() const { return settings_; }
    ImageSize size() const { return settings_.size; }
    /// 3 for shaded films, else 1.
    int channels() const { return renderModeChannels(settings_.mode); }
    /// Whether the image is the same bit for bit however its samples are
    /// split into adds (integer counts); false for weighted float sums.
    bool splitInvariant() const { return counts_.has_value(); }

    /// Projects every sample of `block` (positions of the film's cloud) with
    /// `camera` into its pixel; every sample, inside the image or not, counts
    /// in samples(). `normals` holds the samples' "normal_oct16" bytes (2 a
    /// sample), which shaded films need and the others ignore. Throws
    /// ArgumentError for a camera of another image size or normals of
    /// another length.
    void add(const PositionBlock& block, std::span<const uint8_t> normals, const Camera& camera);
    /// Every sample of a decoded chunk of the film's cloud, in its order.
    void add(const DecodedChunk& chunk, const Camera& camera);
    /// Every sample of whole chunks (framed bytes, plain or set-coded) of the
    /// film's cloud. Throws CloudError naming a bad chunk, as ChunkDecoder
    /// does; an X-ray film is then left as it was.
    void addChunks(std::span<const ChunkBytes> chunks, const Camera& camera);
    /// The first `samples` samples of one chunk in its prefix order:
    /// generation order for a plain chunk, the shuffle of cloud_format.h for
    /// a set-coded one, whose first m samples are a uniformly random
    /// m-subset of the chunk. Either way they are the samples a cloud read
    /// up to that point holds (readCloud). Throws CloudError as addChunks
    /// does and ArgumentError for more samples than the chunk holds.
    void addChunkPrefix(const ChunkBytes& chunk, uint32_t samples, const Camera& camera);
    /// Samples [first, end) of `cloud` (a cloud of the film's, in memory;
    /// `end` clamped to its size) in one add. Throws ArgumentError for a
    /// shaded film of a cloud without normals.
    void addSamples(const PointCloud& cloud, uint64_t first, uint64_t end, const Camera& camera);
    /// Back to an empty image.
    void reset();

    /// M: every sample added, including those outside the image.
    uint64_t samples() const;
    /// I per pixel and channel, channels interleaved; zeros while M = 0.
    std::vector<float> intensity() const;
    /// The estimated standard error of I per pixel and channel, channels
    /// interleaved, whose mean square is that of estimatedRmsGray(). X-ray:
    /// sqrt(I (1 - I) / M), Eq. 13. Weighted: sqrt((S2_uv / M - I^2) / M),
    /// S2_uv the pixel's sum of squared weights, which the accumulator keeps
    /// per channel only. A pixel's share of it is taken as sum^2 / count
    /// (what it is were the pixel's weights equal) plus, of what the
    /// channel's total holds beyond those shares (the weights' spread
    /// within pixels), a part in proportion to its count: exact when the
    /// weights spread alike in every pixel. Zeros while M = 0.
    std::vector<double> standardErrors() const;
    /// The image's estimated RMS error in gray levels at the settings'
    /// brightness (image_quantization.h, weighted_accumulator.h); infinite
    /// while M = 0.
    double estimatedRmsGray() const;
    /// Eq. 15 at the settings' brightness, W*H*channels() bytes.
    std::vector<uint8_t> pixels() const;

    /// pixels() as an 8-bit image file whose format follows the extension
    /// (film_files.cpp, through image_io.h's writers).
    void writePixels(const std::string& path) const;
    /// intensity() as a float image file, meant for .exr.
    void writeIntensity(const std::string& path) const;
    /// writePixels(image) and, when given, writeIntensity(intensity)
    /// together: both files appear, or neither (image_io.h's ImageFileSet).
    void writeFiles(const std::string& image, const std::optional<std::string>& intensity) const;
    /// The image in `format`: the float intensity for EXR, else pixels().
    std::string encode(ImageFormat format) const;

    /// The X-ray counts, or null for a weighted film.
    const Accumulator* counts() const { return counts_ ? &*counts_ : nullptr; }
    /// The weighted sums, or null for an X-ray film.
    const WeightedAccumulator* weights() const { return weights_ ? &*weights_ : nullptr; }
    /// The weighted sums, handed over (for callers that keep them, as
    /// weightedImage() does). Throws ArgumentError for an X-ray film.
    WeightedAccumulator takeWeights() &&;

  private:
    SampleWeighting weighting() const;
    std::span<const uint8_t> chunkNormals(const DecodedChunk& chunk, uint32_t samples) const;
    std::span<const uint8_t> cloudNormals(const PointCloud& cloud, uint64_t first,
                                          uint64_t end) const;
    const ChunkDecoder& decoder();

    FilmSettings settings_;
    CloudHeader cloud_;
    std::optional<size_t> normals_;  ///< the normals' attribute index, shaded films only
    std::optional<ShadingTable> table_;
    std::optional<Accumulator> counts_;
    std::optional<WeightedAccumulator> weights_;
    std::optional<ChunkDecoder> decoder_;  ///< made when chunk bytes first come
    DecodedChunk decoded_;
};

}  // namespace mcvr

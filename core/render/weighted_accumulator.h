#pragma once
// Per-pixel weighted sums of shaded and depth-cued images (CONVENTIONS.md):
// I_uv,c = (1/M) sum over the samples k in pixel (u, v) of w_c(x_k), with
// w_c = s_c d, an unbiased estimate of the integral over the pixel's prism
// of f s_c d divided by the integral of f. Counts stay integer beside the
// sums, and the image knows its own error from its second moments.
//
// Precision: the inner loop adds float weights into per-worker float
// partial sums, and a partial sum holds at most kFloatRun = 4096 samples of
// its pixel before it is added into the pixel's double total. A float sum
// of n non-negative terms is within (n - 1) 2^-24 of its exact value
// relative to it, so every pixel's sum stays within 4095 * 2^-24 = 2.4e-4
// (relative) of the exact sum of its float weights, however many samples it
// receives (tested at 2^26 samples into one pixel, where one float sum would
// be off by 75 %: above 2^24 a float stops growing by weights near 1).
// Results depend on how samples were split over threads and calls only
// through that rounding.

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "core/cloud/cloud_header.h"
#include "core/cloud/point_cloud.h"
#include "core/image/image_quantization.h"
#include "core/render/camera.h"
#include "core/shading/depth_cue.h"

namespace mcvr {

class BandSplatter;
class ShadingTable;

/// How each sample is weighted: the shading factors of its stored normal
/// (three channels) or none (one channel, s = 1), times the depth cue d(t).
struct SampleWeighting {
    const ShadingTable* shading = nullptr;
    DepthCue depthCue;
};

class WeightedAccumulator {
  public:
    /// Samples of one pixel that a float partial sum holds at most.
    static constexpr uint32_t kFloatRun = 4096;

    /// An empty image of 1 (depth-cued) or 3 (shaded) channels; throws
    /// ArgumentError for sides outside 1 .. kMaxImageSide or other channels.
    WeightedAccumulator(ImageSize size, int channels);
    WeightedAccumulator(WeightedAccumulator&&) noexcept;
    WeightedAccumulator& operator=(WeightedAccumulator&&) noexcept;
    ~WeightedAccumulator();

    /// Projects every sample of `block` (positions of the cloud `header`
    /// describes) with `camera` and adds its weights into its pixel; every
    /// sample, inside the image or not, adds one to total(). `normals` holds
    /// the samples' "normal_oct16" bytes (2 per sample) when the weighting
    /// shades, and may be empty otherwise. Multithreaded for large blocks.
    /// Throws ArgumentError when the camera's image size, the channels and
    /// the weighting, or the normals' length do not fit.
    void add(const CloudHeader& header, const PositionBlock& block,
             std::span<const uint8_t> normals, const Camera& camera,
             const SampleWeighting& weighting);

    ImageSize size() const { return size_; }
    int channels() const { return channels_; }
    /// M: all samples added, including those outside the image.
    uint64_t total() const { return total_; }
    /// W*H samples per pixel, row 0 at the top, x fastest.
    std::span<const uint64_t> counts() const { return counts_; }
    /// W*H*channels weighted sums, channels interleaved.
    std::span<const double> sums() const { return sums_; }
    /// The sum of w_c^2 over every sample that landed in the image.
    double sumOfSquares(int channel) const { return squares_[size_t(channel)]; }

    /// I = sum / M per pixel and channel, interleaved; zeros while M = 0.
    std::vector<float> intensity() const;

    /// Back to an empty image of the same size.
    void reset();

  private:
    struct Worker;  // a thread's partial image (weighted_accumulator.cpp)

    void addPiece(const CloudHeader& header, const PositionBlock& block,
                  std::span<const uint8_t> normals, const Camera& camera,
                  const SampleWeighting& weighting);
    void mergeWorkers();

    ImageSize size_;
    int channels_;
    std::vector<uint64_t> counts_;
    std::vector<double> sums_;
    std::array<double, 3> squares_{};
    uint64_t total_ = 0;
    std::vector<std::unique_ptr<Worker>> workers_;
    // For images whose worker images would not fit the caches.
    std::unique_ptr<BandSplatter> bands_;
};

/// The image's estimated RMS error in gray levels: the square root of the
/// mean over pixels and channels of the variance of a weighted Monte Carlo
/// mean, Var I_uv,c = (S2_uv,c / M - I_uv,c^2) / M with S2 the pixel's sum
/// of squared weights, times L W H B. The mean over pixels needs only the
/// total of S2, which the accumulator keeps. Infinite while M = 0.
double estimatedRmsGray(const WeightedAccumulator& acc, double brightness = kDefaultBrightness,
                        int levels = kDefaultLevels);

/// Eq. 15 on each channel, channels interleaved (W*H*channels bytes).
std::vector<uint8_t> quantize(const WeightedAccumulator& acc,
                              double brightness = kDefaultBrightness, int levels = kDefaultLevels);

}  // namespace mcvr

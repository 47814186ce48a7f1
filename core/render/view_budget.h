#pragma once
// What one requested image needs from a cloud, so that a renderer can say so
// and a preprocessor can store no more: the samples that land in the image,
// the Eq. 17 count for the view as it is (zoomed or not), and the position
// precision its pixels can resolve.

#include <cstdint>

#include "core/image/image_quantization.h"
#include "core/render/camera.h"
#include "core/volume/volume_info.h"

namespace mcvr {

class Accumulator;

/// Eq. 17 for a view into which only the share `fractionInImage` (phi, in
/// (0, 1]) of the samples falls, as with a zoom: the worst case is then a
/// uniform image p = phi / (W H), and sqrt(mean p (1 - p) / M) L W H B <= 1
/// asks M >= phi (W H - phi) B^2 L^2. phi = 1 gives samplesForOneGrayLevel.
/// Throws ArgumentError for phi outside (0, 1] and as samplesForOneGrayLevel.
uint64_t samplesForOneGrayLevelInView(ImageSize size, double fractionInImage,
                                      double brightness = kDefaultBrightness,
                                      int levels = kDefaultLevels);

/// Eq. 17 for a W x H image at zoom Z >= 1 shown at brightness B Z^2, the
/// brightness that keeps the gray levels of zoom 1: about 1 / Z^2 of the
/// samples land in it, and samplesForOneGrayLevelInView(size, 1 / Z^2, B Z^2)
/// = (Z^2 W H - 1) B^2 L^2, the count for the whole (Z W) x (Z H) image the
/// view is a part of. That bounds the RMS error over the whole larger
/// image; a window onto its densest part, holding a share phi > 1 / Z^2,
/// needs phi Z^2 times more (samplesForOneGrayLevelInView says how many).
/// Throws ArgumentError for Z < 1.
uint64_t samplesForZoomedImage(ImageSize size, double zoom, double brightness = kDefaultBrightness,
                               int levels = kDefaultLevels);

/// Bits per axis a stored position needs so that its rounding stays within a
/// quarter of the finest pixel the camera shows: ceil(log2(E / (p / 4))),
/// E the volume's largest world extent and p the pixel's world size. That
/// size is the camera's pixel in orthographic views and, in perspective, the
/// pixel at the nearest point of the bounding sphere (32 when the eye is
/// inside it: no finite precision suffices there). At least 1, at most 32.
int positionBitsForView(const VolumeInfo& volume, const Camera& camera);

/// What render reports for an image beside its own error estimate.
struct ViewBudget {
    uint64_t samples = 0;         ///< M, every sample projected
    uint64_t samplesInImage = 0;  ///< those that landed in a pixel
    double fractionInImage = 0;   ///< phi = samplesInImage / M (0 while M = 0)
    uint64_t samplesNeeded = 0;   ///< samplesForOneGrayLevelInView at phi (Eq. 17 when phi = 0)
    int positionBits = 0;         ///< positionBitsForView
};

ViewBudget viewBudget(const Accumulator& acc, const VolumeInfo& volume, const Camera& camera,
                      double brightness = kDefaultBrightness, int levels = kDefaultLevels);

}  // namespace mcvr

#pragma once
// `plastimatch drr` (Debian's plastimatch) as an external peer of the
// evaluation: the same volume and view rendered by a widely used DRR tool,
// its image brought to CONVENTIONS.md. Measured facts that make the images
// agree: the MetaImage offset puts the first voxel's centre at (s / 2 - c),
// a near-parallel beam (source 10^6 mm from the isocentre, detector 1.5 *
// 10^6 mm) with the detector 1.5 * 2R wide, the detector normal minus the
// view direction and its up vector the image's, no HU conversion (-P none);
// its columns then run right to left, and its values are line integrals in
// units 10 times ours. On the engine's front view `-i exact` then equals
// this project's Siddon traversal (siddon_projector.h) to float rounding.

#include <filesystem>
#include <string>
#include <vector>

#include "core/render/camera.h"
#include "core/volume/slab_source.h"

namespace mcvr {

class PlastimatchPeer {
  public:
    /// Whether a `plastimatch` executable is on PATH.
    static bool available();

    /// Writes the volume as a float MetaImage into `workDir` (created if
    /// needed); the file is removed again with the peer.
    PlastimatchPeer(const InMemoryVolume& volume, std::filesystem::path workDir);
    ~PlastimatchPeer();
    PlastimatchPeer(const PlastimatchPeer&) = delete;
    PlastimatchPeer& operator=(const PlastimatchPeer&) = delete;

    /// I_uv for an orthographic camera with `plastimatch drr -i algorithm`
    /// (exact or uniform). Throws ArgumentError for perspective and Error,
    /// naming plastimatch's log, when it fails or writes no image.
    std::vector<double> render(const Camera& camera, const std::string& algorithm) const;

  private:
    std::filesystem::path dir_, volumePath_;
    double mass_ = 0.0;
};

}  // namespace mcvr

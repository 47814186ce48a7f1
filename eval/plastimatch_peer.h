#pragma once
// `plastimatch drr` (Debian's plastimatch) as an external peer of the
// evaluation: the same volume and view rendered by a widely used DRR tool,
// its image brought to CONVENTIONS.md. Measured facts that make the images
// agree: the MetaImage offset puts the first voxel's centre at (s / 2 - c),
// a near-parallel beam (source 10^6 mm from the isocentre, detector 1.5 *
// 10^6 mm) with the detector 1.5 * 2R wide, the detector normal minus the
// view direction and its up vector the image's, no HU conversion (-P none)
// unless it is given the Hounsfield units behind the densities; its columns
// then run right to left, and its values are line integrals in units 10
// times ours. On the engine's front view `-i exact` then equals this
// project's Siddon traversal (siddon_projector.h) to float rounding.

#include <filesystem>
#include <string>
#include <vector>

#include "core/render/camera.h"
#include "core/volume/slab_source.h"

namespace mcvr {

/// Whether `m` is the mapping `plastimatch drr` applies to Hounsfield units
/// itself: --density hu with its water attenuation and floor, after any
/// rescale.
bool plastimatchMapsHu(const DensityMapping& m);

class PlastimatchPeer {
  public:
    /// Whether a `plastimatch` executable is on PATH.
    static bool available();

    /// Writes the volume as a float MetaImage into `workDir` (created if
    /// needed); it and plastimatch's files go again with the peer (but for a
    /// failed run's log, which an error names). With `hounsfield`,
    /// the Hounsfield units whose plastimatch mapping (plastimatchMapsHu)
    /// gave `volume`, it writes those instead and lets plastimatch convert
    /// them (-P preprocess), so that the peer checks the mapping as well.
    PlastimatchPeer(const InMemoryVolume& volume, std::filesystem::path workDir,
                    const InMemoryVolume* hounsfield = nullptr);
    ~PlastimatchPeer();
    PlastimatchPeer(const PlastimatchPeer&) = delete;
    PlastimatchPeer& operator=(const PlastimatchPeer&) = delete;

    /// I_uv for an orthographic camera with `plastimatch drr -i algorithm`
    /// (exact or uniform). Throws ArgumentError for perspective and Error,
    /// naming plastimatch's log, when it fails or writes no image.
    std::vector<double> render(const Camera& camera, const std::string& algorithm) const;

  private:
    std::filesystem::path dir_, volumePath_;
    mutable bool failed_ = false;  ///< a render failed: its log stays
    double mass_ = 0.0;
    bool convertsHu_ = false;
};

}  // namespace mcvr

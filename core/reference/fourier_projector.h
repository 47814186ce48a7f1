#pragma once
// Fourier volume rendering (Malzbender 1993; Totsuka and Levoy 1993): by the
// projection-slice theorem the 2-D Fourier transform of a parallel projection
// is the central slice of the volume's 3-D transform orthogonal to the view.
// The volume is transformed once; each view then costs a slice resampled from
// the 3-D spectrum and one inverse 2-D FFT, independent of the volume's depth.
//
// Done so that it estimates the same I_uv as every renderer here: the slice
// is multiplied by the reconstruction kernel's spectrum (sinc^order per axis)
// and by the pixel's box (sinc per image axis), and the frequencies past the
// image's Nyquist limit are folded back (`folds`) instead of dropped, which
// turns the point samples of the projection into the integrals over the pixels.
// What is left is the resampling filter's error: interpolating the spectrum
// with a filter w multiplies the volume by w's spatial response (darkening
// toward the edges) and lets the periodic copies of the zero-padded volume
// leak in as ghosts, the more the poorer w's stop band; zero padding pushes
// the copies away and flattens the response over the volume. The samples
// are not divided by the response beforehand (the "gridding" correction):
// that is exact only between grid frequencies, and axis views sample the
// spectrum on its grid along one axis.

#include <complex>
#include <memory>
#include <string>

#include "core/reference/baseline_image.h"
#include "core/render/camera.h"
#include "core/sampling/kernel.h"
#include "core/volume/slab_source.h"

namespace mcvr {

/// How the slice is resampled from the 3-D spectrum's grid.
enum class FourierFilter {
    Nearest,    ///< 1 tap per axis: the classical poor choice, strong ghosts
    Trilinear,  ///< 2 taps per axis
    Cubic,      ///< Keys' cubic convolution (a = -1/2), 4 taps per axis
    Lanczos,    ///< windowed sinc, sinc(t) sinc(t / 3), 6 taps per axis
};

/// nearest, trilinear, cubic, lanczos.
std::string fourierFilterName(FourierFilter f);
/// Throws ArgumentError listing the accepted names.
FourierFilter parseFourierFilter(const std::string& name);

struct FourierOptions {
    FourierFilter filter = FourierFilter::Lanczos;
    /// Zero padding of each axis before the 3-D transform (1 to 4).
    int padding = 2;
    /// Spectrum periods summed per image axis (odd, 1 to 9): 1 keeps only
    /// frequencies up to the image's Nyquist limit, as classical FVR does.
    int folds = 3;
};

/// A volume's 3-D spectrum, ready to project along any direction.
class FourierProjector {
  public:
    /// Transforms the volume (multithreaded FFTW). Throws VolumeError for a
    /// sample that is not a density or no mass, ArgumentError for options
    /// out of range. Memory: 8 bytes per voxel of the padded grid (padding^3
    /// times the volume's voxels), as complex doubles for half the spectrum.
    FourierProjector(const InMemoryVolume& volume, KernelType kernel,
                     const FourierOptions& options = {});
    ~FourierProjector();
    FourierProjector(const FourierProjector&) = delete;
    FourierProjector& operator=(const FourierProjector&) = delete;

    /// The parallel projection seen by `camera` (any azimuth, elevation, zoom
    /// and size); `samples` counts the slice points resampled. Throws
    /// ArgumentError for a perspective camera or one made for another volume.
    BaselineImage project(const Camera& camera) const;

    const FourierOptions& options() const { return options_; }

  private:
    struct Spectrum;
    struct Slice;
    std::complex<double> interpolate(const double q[3]) const;
    /// The grid of the central slice for `camera`'s image.
    Slice sliceFor(const Camera& camera) const;
    /// The slice's bin (qx, qy): every frequency that aliases into it,
    /// weighted by the pixel's and the kernel's transforms; adds the points
    /// resampled to `*points`.
    std::complex<double> bin(const Slice& slice, int64_t qx, int64_t qy, uint64_t* points) const;

    VolumeInfo info_;
    KernelType kernel_;
    FourierOptions options_;
    double mass_ = 0.0;  // sum of the samples
    std::unique_ptr<Spectrum> spectrum_;
};

}  // namespace mcvr

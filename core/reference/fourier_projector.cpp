#include "core/reference/fourier_projector.h"

#include <fftw3.h>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <numbers>
#include <vector>

#include <glm/geometric.hpp>

#include "core/util/error.h"
#include "core/util/parallel.h"

namespace mcvr {

namespace {

using Complex = std::complex<double>;
constexpr double kPi = std::numbers::pi;

double sinc(double x) {
    if (std::abs(x) < 1e-12) return 1.0;
    const double a = kPi * x;
    return std::sin(a) / a;
}

/// FFTW's planner is not thread-safe (execution is): plans are made under this lock.
std::mutex& plannerMutex() {
    static std::mutex m;
    return m;
}

/// Caller holds plannerMutex().
void useThreads(int count) {
    static const bool initialized = fftw_init_threads() != 0;
    if (initialized) fftw_plan_with_nthreads(count);
}

/// The smallest n >= target with no prime factor above 7, which FFTW transforms fastest.
int64_t fastSize(int64_t target) {
    for (int64_t n = std::max<int64_t>(target, 1);; ++n) {
        int64_t m = n;
        for (int64_t p : {2, 3, 5, 7})
            while (m % p == 0) m /= p;
        if (m == 1) return n;
    }
}

struct FftwFree {
    void operator()(void* p) const { fftw_free(p); }
};
template <class T>
using FftwBuffer = std::unique_ptr<T, FftwFree>;

int64_t wrap(int64_t i, int64_t n) {
    const int64_t r = i % n;
    return r < 0 ? r + n : r;
}

double keys(double x) {
    constexpr double a = -0.5;
    x = std::abs(x);
    if (x < 1.0) return ((a + 2.0) * x - (a + 3.0)) * x * x + 1.0;
    if (x < 2.0) return ((a * x - 5.0 * a) * x + 8.0 * a) * x - 4.0 * a;
    return 0.0;
}

double lanczos3(double x) {
    return std::abs(x) < 3.0 ? sinc(x) * sinc(x / 3.0) : 0.0;
}

/// Taps of the filter at fractional grid position q: the first index and
/// up to six weights; returns their number. Lanczos weights are normalized
/// to sum to 1 so that a constant spectrum stays constant.
int filterTaps(FourierFilter f, double q, int64_t* first, double w[6]) {
    const double base = std::floor(q), t = q - base;
    switch (f) {
        case FourierFilter::Nearest:
            *first = int64_t(std::floor(q + 0.5));
            w[0] = 1.0;
            return 1;
        case FourierFilter::Trilinear:
            *first = int64_t(base);
            w[0] = 1.0 - t;
            w[1] = t;
            return 2;
        case FourierFilter::Cubic:
            *first = int64_t(base) - 1;
            for (int j = 0; j < 4; ++j) w[j] = keys(t + 1.0 - j);
            return 4;
        case FourierFilter::Lanczos: {
            *first = int64_t(base) - 2;
            double sum = 0.0;
            for (int j = 0; j < 6; ++j) sum += (w[j] = lanczos3(t + 2.0 - j));
            for (int j = 0; j < 6; ++j) w[j] /= sum;
            return 6;
        }
    }
    return 0;
}

/// The integers k = q + m * period with |k| <= limit: the frequencies that
/// alias into bin q.
struct Aliases {
    int64_t first, count;
};
Aliases aliasesOf(int64_t q, int64_t period, int64_t limit) {
    const auto lo = int64_t(std::ceil(double(-limit - q) / double(period)));
    const auto hi = int64_t(std::floor(double(limit - q) / double(period)));
    return {q + lo * period, std::max<int64_t>(0, hi - lo + 1)};
}

[[noreturn]] void notADensity(const VolumeInfo& info, int64_t i, int64_t j, int64_t k, float f) {
    throw VolumeError((info.path.empty() ? info.name : info.path) + ": sample (" +
                      std::to_string(i) + ", " + std::to_string(j) + ", " + std::to_string(k) +
                      ") is " + std::to_string(f) +
                      "; densities must be finite and >= 0 (map or clamp them first)");
}

}  // namespace

std::string fourierFilterName(FourierFilter f) {
    switch (f) {
        case FourierFilter::Nearest:
            return "nearest";
        case FourierFilter::Trilinear:
            return "trilinear";
        case FourierFilter::Cubic:
            return "cubic";
        case FourierFilter::Lanczos:
            return "lanczos";
    }
    return "unknown";
}

FourierFilter parseFourierFilter(const std::string& name) {
    for (FourierFilter f : {FourierFilter::Nearest, FourierFilter::Trilinear, FourierFilter::Cubic,
                            FourierFilter::Lanczos})
        if (name == fourierFilterName(f)) return f;
    throw ArgumentError("unknown Fourier resampling filter '" + name +
                        "': expected nearest, trilinear, cubic or lanczos");
}

/// The r2c transform of the zero-padded, centred volume: bins [z][y][x] with
/// x in [0, n/2] (the rest follows by Hermitian symmetry). Voxel i of an axis
/// with n samples sits at grid index i - floor(n/2) (mod the padded size), so
/// that the volume's centre is near the transform's origin and the spectrum
/// varies slowly between bins; `delta` is the world position of grid index 0
/// relative to the box centre, which a phase factor restores.
struct FourierProjector::Spectrum {
    int64_t n[3] = {0, 0, 0};
    int64_t half = 0;
    double delta[3] = {0, 0, 0};
    fftw_complex* data = nullptr;

    ~Spectrum() { fftw_free(data); }

    Complex at(int64_t x, int64_t y, int64_t z, int64_t yNeg, int64_t zNeg) const {
        if (x < half) {
            const fftw_complex& c = data[(z * n[1] + y) * half + x];
            return {c[0], c[1]};
        }
        const fftw_complex& c = data[(zNeg * n[1] + yNeg) * half + (n[0] - x)];
        return {c[0], -c[1]};
    }
};

FourierProjector::FourierProjector(const InMemoryVolume& volume, KernelType kernel,
                                   const FourierOptions& options)
    : info_(volume.info()), kernel_(kernel), options_(options), spectrum_(new Spectrum) {
    if (options.padding < 1 || options.padding > 4)
        throw ArgumentError("Fourier volume rendering: zero padding " +
                            std::to_string(options.padding) + " given; expected 1 to 4");
    if (options.folds < 1 || options.folds > 9 || options.folds % 2 == 0)
        throw ArgumentError("Fourier volume rendering: " + std::to_string(options.folds) +
                            " spectrum folds given; expected an odd number from 1 to 9");
    Spectrum& s = *spectrum_;
    int64_t centre[3];
    for (int a = 0; a < 3; ++a) {
        const int64_t n = info_.dims[size_t(a)];
        s.n[a] = fastSize(options.padding * n);
        centre[a] = n / 2;
        s.delta[a] = (double(centre[a]) + 0.5 - 0.5 * double(n)) * info_.spacing[a];
    }
    s.half = s.n[0] / 2 + 1;
    const int64_t bins = s.n[2] * s.n[1] * s.half;
    s.data = fftw_alloc_complex(size_t(bins));
    if (!s.data) throw Error("Fourier volume rendering: out of memory for the 3-D spectrum");
    auto* real = reinterpret_cast<double*>(s.data);
    std::fill(real, real + 2 * bins, 0.0);
    const int64_t rowStride = 2 * s.half;
    for (int64_t k = 0; k < info_.dims[2]; ++k)
        for (int64_t j = 0; j < info_.dims[1]; ++j) {
            double* row =
                real +
                (wrap(k - centre[2], s.n[2]) * s.n[1] + wrap(j - centre[1], s.n[1])) * rowStride;
            for (int64_t i = 0; i < info_.dims[0]; ++i) {
                const float f = volume.at(i, j, k);
                if (!(f >= 0.0f) || !std::isfinite(f)) notADensity(info_, i, j, k, f);
                mass_ += f;
                row[wrap(i - centre[0], s.n[0])] = f;
            }
        }
    if (!(mass_ > 0.0))
        throw VolumeError((info_.path.empty() ? info_.name : info_.path) +
                          ": every sample is 0, so there is no density to render");
    fftw_plan plan;
    {
        std::lock_guard lock(plannerMutex());
        useThreads(workerCount());
        plan = fftw_plan_dft_r2c_3d(int(s.n[2]), int(s.n[1]), int(s.n[0]), real, s.data,
                                    FFTW_ESTIMATE);
    }
    fftw_execute(plan);
    std::lock_guard lock(plannerMutex());
    fftw_destroy_plan(plan);
}

FourierProjector::~FourierProjector() = default;

Complex FourierProjector::interpolate(const double q[3]) const {
    const Spectrum& s = *spectrum_;
    int64_t first[3];
    double w[3][6];
    int taps[3];
    for (int a = 0; a < 3; ++a) taps[a] = filterTaps(options_.filter, q[a], &first[a], w[a]);
    int64_t x[6], y[6], yNeg[6], z[6], zNeg[6];
    for (int t = 0; t < taps[0]; ++t) x[t] = wrap(first[0] + t, s.n[0]);
    for (int t = 0; t < taps[1]; ++t) {
        y[t] = wrap(first[1] + t, s.n[1]);
        yNeg[t] = wrap(-y[t], s.n[1]);
    }
    for (int t = 0; t < taps[2]; ++t) {
        z[t] = wrap(first[2] + t, s.n[2]);
        zNeg[t] = wrap(-z[t], s.n[2]);
    }
    Complex sum = 0.0;
    for (int c = 0; c < taps[2]; ++c)
        for (int b = 0; b < taps[1]; ++b) {
            Complex row = 0.0;
            for (int a = 0; a < taps[0]; ++a)
                row += w[0][a] * s.at(x[a], y[b], z[c], yNeg[b], zNeg[c]);
            sum += (w[1][b] * w[2][c]) * row;
        }
    return sum;
}

/// The central slice's grid: mx by my bins (half + 1 columns of them
/// stored, the transform being real), grid index 0 at the centre of pixel
/// (uc, vc), whose offset from the image centre is (cx, cy); ea and eb the
/// image axes in world space (the second pointing down), and the folds of
/// aliases summed into each bin.
struct FourierProjector::Slice {
    int64_t mx = 0, my = 0, half = 0;
    int uc = 0, vc = 0;
    double p = 0.0, cx = 0.0, cy = 0.0;
    glm::dvec3 ea{}, eb{};
    int64_t limitX = 0, limitY = 0;
};

FourierProjector::Slice FourierProjector::sliceFor(const Camera& camera) const {
    const ImageSize size = camera.size();
    Slice g;
    g.p = camera.pixelSize();
    // The transform makes the image periodic: its period must keep the
    // copies of the kernel's support (radius rs) off the image.
    const double rs =
        0.5 * glm::length(info_.extent() + 2.0 * kernelRadius(kernel_) * info_.spacing);
    g.mx = fastSize(
        std::max<int64_t>(size.width, int64_t(std::ceil(0.5 * size.width + rs / g.p)) + 2));
    g.my = fastSize(
        std::max<int64_t>(size.height, int64_t(std::ceil(0.5 * size.height + rs / g.p)) + 2));
    g.half = g.mx / 2 + 1;
    g.uc = size.width / 2;
    g.vc = size.height / 2;
    g.cx = (g.uc + 0.5 - 0.5 * size.width) * g.p;
    g.cy = (g.vc + 0.5 - 0.5 * size.height) * g.p;
    g.ea = camera.right();
    g.eb = -camera.up();
    g.limitX = options_.folds * g.mx / 2;
    g.limitY = options_.folds * g.my / 2;
    return g;
}

std::complex<double> FourierProjector::bin(const Slice& g, int64_t qx, int64_t qy,
                                           uint64_t* points) const {
    const Spectrum& s = *spectrum_;
    const int order = kernelOrder(kernel_);
    const Aliases ay = aliasesOf(qy, g.my, g.limitY), ax = aliasesOf(qx, g.mx, g.limitX);
    Complex sum = 0.0;
    for (int64_t j = 0; j < ay.count; ++j) {
        const double ky = double(ay.first + j * g.my);
        const double vy = ky / (double(g.my) * g.p);
        for (int64_t i = 0; i < ax.count; ++i) {
            const double kx = double(ax.first + i * g.mx);
            const double vx = kx / (double(g.mx) * g.p);
            const glm::dvec3 w = vx * g.ea + vy * g.eb;
            double weight = sinc(kx / double(g.mx)) * sinc(ky / double(g.my));
            double q[3], phase = vx * g.cx + vy * g.cy;
            for (int a = 0; a < 3; ++a) {
                const double cycles = w[a] * info_.spacing[a];
                weight *= std::pow(sinc(cycles), order);
                q[a] = cycles * double(s.n[a]);
                phase -= w[a] * s.delta[a];
            }
            sum += weight * std::polar(1.0, 2.0 * kPi * phase) * interpolate(q);
        }
    }
    *points += uint64_t(ay.count * ax.count);
    return sum;
}

namespace {

// The image from the slice's bins: a 2D inverse real transform (FFTW's
// planner is not thread-safe, so planning holds its lock).
void inverseTransform(int64_t mx, int64_t my, fftw_complex* bins, double* image) {
    fftw_plan plan;
    {
        std::lock_guard lock(plannerMutex());
        useThreads(1);
        plan = fftw_plan_dft_c2r_2d(int(my), int(mx), bins, image, FFTW_ESTIMATE);
    }
    fftw_execute(plan);
    std::lock_guard lock(plannerMutex());
    fftw_destroy_plan(plan);
}

}  // namespace

BaselineImage FourierProjector::project(const Camera& camera) const {
    if (camera.perspective())
        throw ArgumentError(
            "Fourier volume rendering makes parallel projections only; drop the perspective "
            "option");
    if (std::abs(camera.baseRadius() - info_.boundingRadius()) > 1e-9 * info_.boundingRadius())
        throw ArgumentError("Fourier volume rendering: the camera was made for another volume");
    const Slice g = sliceFor(camera);
    const FftwBuffer<fftw_complex> binBuffer(fftw_alloc_complex(size_t(g.my * g.half)));
    const FftwBuffer<double> imageBuffer(fftw_alloc_real(size_t(g.my * g.mx)));
    fftw_complex* bins = binBuffer.get();
    double* image = imageBuffer.get();
    if (!bins || !image) throw Error("Fourier volume rendering: out of memory for the slice");
    std::vector<uint64_t> points(size_t(workerCount()), 0);
    parallelFor(0, g.my, 1, [&](int worker, int64_t begin, int64_t end) {
        for (int64_t qy = begin; qy < end; ++qy)
            for (int64_t qx = 0; qx < g.half; ++qx) {
                const Complex sum = bin(g, qx, qy, &points[size_t(worker)]);
                bins[qy * g.half + qx][0] = sum.real();
                bins[qy * g.half + qx][1] = sum.imag();
            }
    });
    inverseTransform(g.mx, g.my, bins, image);
    const ImageSize size = camera.size();
    BaselineImage result;
    result.intensity.resize(size_t(size.pixels()));
    // The pixel box's transform is p sinc(v p) per axis: its p^2 cancels the
    // 1 / (M p)^2 of the inverse transform's frequency step.
    const double scale = 1.0 / (double(g.mx) * double(g.my) * mass_);
    for (int v = 0; v < size.height; ++v)
        for (int u = 0; u < size.width; ++u)
            result.intensity[size_t(v) * size_t(size.width) + size_t(u)] =
                image[wrap(v - g.vc, g.my) * g.mx + wrap(u - g.uc, g.mx)] * scale;
    for (uint64_t n : points) result.samples += n;
    return result;
}

}  // namespace mcvr

#include "core/reference/reconstructed_density.h"

#include <cmath>
#include <string>

#include "core/util/error.h"

namespace mcvr {

namespace {

std::string volumeName(const VolumeInfo& info) {
    return info.path.empty() ? info.name : info.path;
}

[[noreturn]] void notADensity(const VolumeInfo& info, int64_t i, int64_t j, int64_t k, float f) {
    throw VolumeError(volumeName(info) + ": sample (" + std::to_string(i) + ", " +
                      std::to_string(j) + ", " + std::to_string(k) + ") is " + std::to_string(f) +
                      "; densities must be finite and >= 0 (map or clamp them first)");
}

}  // namespace

ReconstructedDensity::ReconstructedDensity(const InMemoryVolume& volume, KernelType kernel)
    : info_(volume.info()), kernel_(kernel), shift_(kernel == KernelType::Box ? 0.5 : 0.0) {
    const auto& n = info_.dims;
    stride_ = {n[0] + 2 * kPad, n[1] + 2 * kPad};
    padded_.assign(size_t(stride_[0] * stride_[1] * (n[2] + 2 * kPad)), 0.0f);
    double sum = 0.0;
    for (int64_t k = 0; k < n[2]; ++k)
        for (int64_t j = 0; j < n[1]; ++j) {
            float* row = &padded_[size_t(((k + kPad) * stride_[1] + j + kPad) * stride_[0] + kPad)];
            for (int64_t i = 0; i < n[0]; ++i) {
                const float f = volume.at(i, j, k);
                if (!(f >= 0.0f) || !std::isfinite(f)) notADensity(info_, i, j, k, f);
                row[i] = f;
                sum += f;
            }
        }
    if (!(sum > 0.0))
        throw VolumeError(volumeName(info_) +
                          ": every sample is 0, so there is no density to render");
    totalMass_ = sum * info_.spacing.x * info_.spacing.y * info_.spacing.z;
    // Voxel i's kernel covers index coordinates [i - r, i + r].
    const double r = kernelRadius(kernel);
    for (int a = 0; a < 3; ++a) {
        lo_[a] = -r + shift_;
        hi_[a] = double(n[size_t(a)] - 1) + r + shift_;
    }
}

glm::dvec3 ReconstructedDensity::toCell(const glm::dvec3& world) const {
    return (world + 0.5 * info_.extent()) / info_.spacing - 0.5 + shift_;
}

double ReconstructedDensity::density(const glm::dvec3& cell) const {
    const double r = kernelRadius(kernel_);
    const glm::dvec3 u = cell - shift_;
    int64_t first[3], last[3];
    for (int a = 0; a < 3; ++a) {
        first[a] = std::max<int64_t>(int64_t(std::ceil(u[a] - r)), -kPad);
        last[a] =
            std::min<int64_t>(int64_t(std::floor(u[a] + r)), info_.dims[size_t(a)] + kPad - 1);
    }
    double sum = 0.0;
    for (int64_t k = first[2]; k <= last[2]; ++k)
        for (int64_t j = first[1]; j <= last[1]; ++j) {
            const double wyz =
                kernelPdf(kernel_, u.y - double(j)) * kernelPdf(kernel_, u.z - double(k));
            if (wyz == 0.0) continue;
            for (int64_t i = first[0]; i <= last[0]; ++i)
                sum += at(i, j, k) * kernelPdf(kernel_, u.x - double(i)) * wyz;
        }
    return sum;
}

}  // namespace mcvr

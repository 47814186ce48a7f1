#include "core/sampling/kernel.h"

#include <cmath>

#include "core/util/error.h"

namespace mcvr {

std::string kernelName(KernelType k) {
    switch (k) {
        case KernelType::Box: return "box";
        case KernelType::Tent: return "tent";
        case KernelType::BSpline: return "bspline";
    }
    return "unknown";
}

KernelType parseKernel(const std::string& name) {
    if (name == "box" || name == "nearest") return KernelType::Box;
    if (name == "tent" || name == "trilinear" || name == "linear") return KernelType::Tent;
    if (name == "bspline" || name == "b-spline" || name == "cubic") return KernelType::BSpline;
    throw ArgumentError("unknown kernel '" + name + "': expected box, tent or bspline");
}

double kernelRadius(KernelType k) { return 0.5 * kernelOrder(k); }

int kernelOrder(KernelType k) {
    switch (k) {
        case KernelType::Box: return 1;
        case KernelType::Tent: return 2;
        case KernelType::BSpline: return 4;
    }
    return 1;
}

double kernelPdf(KernelType k, double t) {
    const double a = std::abs(t);
    switch (k) {
        case KernelType::Box: return a < 0.5 ? 1.0 : (a == 0.5 ? 0.5 : 0.0);
        case KernelType::Tent: return a < 1.0 ? 1.0 - a : 0.0;
        case KernelType::BSpline:
            if (a < 1.0) return 2.0 / 3.0 - a * a + 0.5 * a * a * a;
            if (a < 2.0) return (2.0 - a) * (2.0 - a) * (2.0 - a) / 6.0;
            return 0.0;
    }
    return 0.0;
}

double kernelCdf(KernelType k, double t) {
    // Symmetric kernels: H(t) = 1 - H(-t); integrate the right half in closed form.
    if (t < 0.0) return 1.0 - kernelCdf(k, -t);
    switch (k) {
        case KernelType::Box: return t < 0.5 ? 0.5 + t : 1.0;
        case KernelType::Tent: return t < 1.0 ? 0.5 + t - 0.5 * t * t : 1.0;
        case KernelType::BSpline:
            if (t < 1.0) return 0.5 + 2.0 / 3.0 * t - t * t * t / 3.0 + t * t * t * t / 8.0;
            if (t < 2.0) {
                const double r = 2.0 - t;
                return 1.0 - r * r * r * r / 24.0;
            }
            return 1.0;
    }
    return 0.0;
}

}  // namespace mcvr

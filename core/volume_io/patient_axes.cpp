#include "core/volume_io/patient_axes.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>

#include "core/util/error.h"
#include "core/util/parse.h"

namespace mcvr {
namespace {

constexpr double kSnap = 1e-5;
// cos(89.99 degrees): looser would let a sheared grid pass as orthogonal,
// tighter would refuse the rounding of 6-digit DICOM direction cosines.
const double kMaxCosine = std::cos((90.0 - 0.01) * std::numbers::pi / 180.0);

double snapped(double c) {
    for (const double exact : {0.0, 1.0, -1.0})
        if (std::abs(c - exact) <= kSnap) return exact;
    return c;
}

std::string vectorText(const glm::dvec3& v) {
    std::string text = formatNumber(v.x);
    text.insert(0, 1, '(');
    for (const double c : {v.y, v.z}) text.append(", ").append(formatNumber(c));
    return text.append(")");
}

// The patient direction an axis runs toward, or 0 for an oblique one.
char patientLetter(const glm::dvec3& v) {
    static constexpr char kPositive[3] = {'L', 'P', 'S'}, kNegative[3] = {'R', 'A', 'I'};
    int axis = -1;
    for (int a = 0; a < 3; ++a) {
        if (v[a] == 0.0) continue;
        if (axis >= 0 || std::abs(v[a]) != 1.0) return 0;
        axis = a;
    }
    return axis < 0 ? 0 : v[axis] > 0 ? kPositive[axis] : kNegative[axis];
}

}  // namespace

glm::dmat3 patientAxes(const std::array<glm::dvec3, 3>& directions, const std::string& where) {
    static constexpr char kIndex[3] = {'i', 'j', 'k'};
    glm::dmat3 axes(1.0);
    for (int a = 0; a < 3; ++a) {
        const glm::dvec3& d = directions[size_t(a)];
        const double length = glm::length(d);
        if (!(std::isfinite(length) && length > 0.0))
            throw VolumeError(where + ": the direction of axis " + kIndex[a] + " is " +
                              vectorText(d) + ": expected a finite, non-zero vector");
        for (int c = 0; c < 3; ++c) axes[a][c] = snapped(d[c] / length);
    }
    for (int a = 0; a < 3; ++a)
        for (int b = a + 1; b < 3; ++b) {
            const double cosine = glm::dot(axes[a], axes[b]);
            if (std::abs(cosine) <= kMaxCosine) continue;
            const double angle =
                std::acos(std::clamp(cosine, -1.0, 1.0)) * 180.0 / std::numbers::pi;
            throw VolumeError(where + ": axes " + kIndex[a] + " " + vectorText(axes[a]) + " and " +
                              kIndex[b] + " " + vectorText(axes[b]) + " are " +
                              formatNumber(angle) +
                              " degrees apart, not perpendicular: a sheared grid (a tilted "
                              "gantry, say) cannot be rendered exactly; resample the volume "
                              "onto an orthogonal grid first");
        }
    return axes;
}

bool isIndexAligned(const glm::dmat3& axes) {
    return axes == glm::dmat3(1.0);
}

std::string describeAxes(const glm::dmat3& axes) {
    static constexpr char kIndex[3] = {'i', 'j', 'k'};
    std::string aligned, oblique;
    bool isAligned = true;
    for (int a = 0; a < 3; ++a) {
        const char letter = patientLetter(axes[a]);
        isAligned = isAligned && letter != 0;
        if (a > 0) {
            aligned.push_back(' ');
            oblique.push_back(' ');
        }
        aligned.push_back(kIndex[a]);
        aligned.append("->");
        aligned.push_back(letter);
        oblique.push_back(kIndex[a]);
        oblique.append(vectorText(axes[a]));
    }
    return isAligned ? aligned : oblique;
}

}  // namespace mcvr

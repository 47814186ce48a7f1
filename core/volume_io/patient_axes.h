#pragma once
// The patient's axes along which a volume's index axes run: the orientation
// a DICOM series, a NIfTI sform or qform or a NRRD "space directions" gives,
// as a matrix whose columns are the unit LPS directions of i, j and k. The
// samples stay where they are in the file; the camera turns the view into
// the index-aligned frame instead (CONVENTIONS.md), which is exact for any
// rotation or reflection, axis-aligned or oblique.

#include <array>
#include <string>

#include <glm/mat3x3.hpp>
#include <glm/vec3.hpp>

namespace mcvr {

/// The axes of `directions` (the LPS directions of i, j, k, any length):
/// normalized, with components within 1e-5 of 0 or +-1 made exact, so that
/// a file's rounding does not tell an axis-aligned volume from one without
/// an orientation. Throws VolumeError naming `where` for a zero or
/// non-finite direction, or two directions more than 0.01 degrees from
/// perpendicular (a sheared grid, such as a tilted gantry's), which the
/// renderers cannot place exactly.
glm::dmat3 patientAxes(const std::array<glm::dvec3, 3>& directions, const std::string& where);

/// Whether `axes` is the identity: i, j, k along +L, +P, +S.
bool isIndexAligned(const glm::dmat3& axes);

/// A RAS direction (NIfTI, NRRD "right-anterior-superior") in LPS.
inline glm::dvec3 rasToLps(const glm::dvec3& v) {
    return {-v.x, -v.y, v.z};
}

/// "i->L j->P k->S" for axes along the patient's axes (each index axis and the
/// patient direction it runs toward: L, R, P, A, S or I), or the three unit
/// vectors, "i(0.866, 0.5, 0) j(...) k(...)", for oblique ones.
std::string describeAxes(const glm::dmat3& axes);

}  // namespace mcvr

#pragma once
// The exact X-ray image of a residual cloud's coarse part h, in milliseconds.
// h is trilinear on the boxes of a rectilinear grid: the coarse cells inside
// the volume and, over its one-voxel border, cells one voxel deep on whose
// outer faces h is 0 (the fine tent reconstruction of g falls to zero there).
// Along a ray h is therefore a cubic on each box, and Gauss-Legendre with two
// nodes (three with the perspective weight t^2) integrates each piece
// exactly; the walk crosses K times fewer cells than one through the fine
// reconstruction of g. Across rays the integral is smooth on the scale of
// the projected cells, so by default exact rays are cast on a lattice of
// pixel corners a few pixels apart and each pixel is the mean over its
// square of their cubic interpolant (lattice_resampling.h): within a tenth
// of a gray level of the exact image at a ninth of the rays. Orthographic
// views whose pixel rows or columns run along a grid axis (every view at
// elevation 0, the views along an axis) are separable: h is linear in that
// axis between node planes, and face_projection.h integrates them exactly
// along it from 2-D walks shared by all node planes, at a few per cent of
// the rays' cost. The other views that would break the lattice (a
// perspective view axis along a cell face, cells projecting to about a
// pixel) take one exact ray through each pixel's centre, by the numerical
// reference's pixel rule (numerical_image.h), plus the midpoint rule's
// leading error, a 24th of the image's Laplacian in pixel units; where a
// cell projects to less than a pixel, 2 x 2 rays a pixel extrapolated from
// the centre one.

#include <array>
#include <cstdint>
#include <mutex>
#include <vector>

#include "core/cloud/cloud_header.h"
#include "core/reference/camera_rays.h"
#include "core/reference/numerical_image.h"
#include "core/render/camera.h"
#include "core/sampling/coarse_grid.h"

namespace mcvr {

/// h on its rectilinear grid, in the tent's cell coordinates (voxel indices):
/// nodes at -1, 0, K, 2K, ... below n - 1, then n - 1 and n along an axis of n
/// voxels, h = g on the nodes inside the volume and 0 on the outer ones.
/// Built once per grid, it serves any number of views, from any thread.
class CoarseField {
  public:
    explicit CoarseField(const CoarseGrid& grid);

    /// The grid's factor K and fine dimensions.
    int factor() const { return factor_; }
    const std::array<int64_t, 3>& fine() const { return fine_; }
    /// Node positions along an axis, increasing.
    const std::vector<double>& nodes(int axis) const { return nodes_[size_t(axis)]; }
    glm::dvec3 supportLo() const { return glm::dvec3(-1.0); }
    glm::dvec3 supportHi() const;
    /// h at node (a, b, c).
    double at(int64_t a, int64_t b, int64_t c) const {
        return values_[size_t((c * stride_[1] + b) * stride_[0] + a)];
    }

    /// The exact integral of h(c(t)) (times t^2 when ray.depthWeighted) over
    /// [ray.tMin, ray.tMax], the ray in the cell coordinates above.
    double integrate(const CellRay& ray) const;

    /// h's values with `axis` fastest: node (a, b, c) at ((q * Np + p) * J
    /// + j), j its index along `axis`, p and q along the other two axes in
    /// increasing order, Np the node count along p. Made on first use.
    const std::vector<float>& linesAlong(int axis) const;

  private:
    template <int Nodes, bool Depth>
    double walk(const CellRay& ray) const;

    int factor_ = 0;
    std::array<int64_t, 3> fine_{};
    std::array<std::vector<double>, 3> nodes_, inverseWidths_;
    /// Per axis, the box holding [p, p + 1) at index p + 1, p = -1 ... n - 1.
    std::array<std::vector<int64_t>, 3> boxOfUnit_;
    std::array<int64_t, 2> stride_{};
    std::vector<float> values_;
    mutable std::array<std::once_flag, 3> linesMade_;
    mutable std::array<std::vector<float>, 3> lines_;
};

/// How coarseProjection integrates each pixel's area.
enum class CoarseRule {
    /// Orthographic views whose pixel rows or columns run along a grid axis
    /// by faceProjection (face_projection.h); other views by exact rays on a
    /// lattice of pixel corners `step` pixels apart, the step chosen from
    /// the projected cells (coarseLatticeStep), and pixel means of their
    /// cubic interpolant (lattice_resampling.h); every pixel by `pixel`
    /// where the step comes out 1 (when `pixel` is one ray a pixel, corrected
    /// by the Laplacian or with 2 x 2 rays, as above).
    Lattice,
    /// Every pixel by `pixel`: the exact rule, for tests and references.
    PixelRule,
};

struct CoarseProjectionOptions {
    /// The per-pixel rule: one ray through the pixel's centre by default. h
    /// is smooth on the scale of a pixel (its kinks are the projections of
    /// cells K voxels wide, its border ramp a voxel wide), so the midpoint
    /// rule's error on the engine at 512^2 is about a hundredth of a gray
    /// level, a tenth of what the renders need.
    NumericalImageOptions pixel{.subpixels = 1, .extrapolate = false};
    CoarseRule rule = CoarseRule::Lattice;
    /// The lattice's step in pixels, for every view but the pixel rule's;
    /// 0 chooses it from the view, and faceProjection where that applies.
    int latticeStep = 0;
    /// faceProjection's rays across a strip's pixel width; 0 chooses them
    /// from the view (faceSubraysFor).
    int faceSubrays = 0;
};

/// The lattice step CoarseRule::Lattice uses for `camera` on a coarse grid
/// of factor K over a volume of `volume`'s geometry, from 1 (the pixel rule
/// instead) to 8: the projected size in pixels of a cell at the volume's
/// centre over a number of cells per step that grows with K, less where
/// the view axis runs nearly along a face of the cells.
int coarseLatticeStep(const Camera& camera, const VolumeInfo& volume, int factor);

/// I_h = (integral over the pixel of h) / F for every pixel, W * H values,
/// row 0 at the top, orthographic or perspective; multithreaded over rows.
/// `cloud` must be a residual cloud whose coarse grid is `grid` (else
/// ArgumentError). With CoarseRule::PixelRule and the reference's pixel
/// rule it equals coarseImage to rounding; by default it is within 0.1 gray
/// RMS of that at 512^2 (coarse_projection_test).
std::vector<double> coarseProjection(const CoarseGrid& grid, const CloudHeader& cloud,
                                     const Camera& camera,
                                     const CoarseProjectionOptions& options = {});
/// The same from h's field, made once for any number of views.
std::vector<double> coarseProjection(const CoarseField& field, const CloudHeader& cloud,
                                     const Camera& camera,
                                     const CoarseProjectionOptions& options = {});

/// The same for a preview of the cloud's grid (coarse_preview.h), whose
/// knots lie further apart than the cloud's K: the image of its h over the
/// cloud's density mass, a blurred likeness of the coarse image.
std::vector<double> coarsePreviewProjection(const CoarseGrid& preview, const CloudHeader& cloud,
                                            const Camera& camera);

}  // namespace mcvr

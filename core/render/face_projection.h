#pragma once
// The coarse projection of orthographic views whose image rows (or columns)
// run along an axis A of h's grid, as every view at elevation 0 does along
// y. Their rays lie in the planes of cell faces normal to A, where h is
// linear in A between its node planes; so is every ray integral, the linear
// interpolation in A of the integrals over the node planes, and a pixel's
// mean over its extent in A is an exact sum of a few of those. Across A, a
// strip of pixels (a column when A runs along the rows) meets the same cells
// in every node plane: one walk through the plane's bilinear cells gives a
// weight per node of the plane, and the strip's integrals on all node planes
// at once are those weights applied to h's lines of nodes along A. A
// segment's weights are closed forms (the mean of a product of two linear
// functions), and the strip's mean across its width is Gauss-Legendre over
// a few rays, exact along A; views along a grid axis are separable twice,
// and node weights make the strip's mean exact across the rays as well.

#include <optional>
#include <vector>

#include "core/reference/camera_rays.h"
#include "core/render/camera.h"

namespace mcvr {

class CoarseField;

/// Which grid axis an orthographic view's pixel rows or columns run along.
struct FaceAlignment {
    int axis = 0;
    /// A changes from one pixel row to the next (image up along A); else
    /// from one column to the next (image right along A).
    bool rows = true;
};

/// The alignment of `camera`'s image axes, to the rounding of the view's
/// angles, or none (perspective, or neither image axis along a grid axis).
std::optional<FaceAlignment> faceAlignment(const Camera& camera);

/// The rays across a strip's pixel width for `camera`: two Gauss-Legendre
/// nodes, exact for the cubic pieces of a strip's integral, four where the
/// rays run within a tenth (in slope) of a grid axis, where those pieces
/// shrink to kinks (the error falls as 1/n^2 there).
int faceSubraysFor(const Camera& camera, FaceAlignment alignment);

/// W * H pixel means of h's ray integrals times `scale` for a view of that
/// alignment, `subrays` rays across each strip's pixel width (at least 1).
/// Multithreaded over strips; the result does not depend on the split.
std::vector<double> faceProjection(const CoarseField& field, const CameraRays& rays,
                                   const Camera& camera, FaceAlignment alignment, double scale,
                                   int subrays);

}  // namespace mcvr

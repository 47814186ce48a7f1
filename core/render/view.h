#pragma once
// What a user chooses about an image: its size and the view of
// CONVENTIONS.md (orbit angles, zoom, projection, pan). Plain values, so
// that the wire contract (protocol/) and the command lines share them
// without the camera that turns them into a projection.

#include <cstdint>
#include <string>

namespace mcvr {

/// Image dimensions in pixels.
struct ImageSize {
    int width = 0;
    int height = 0;

    int64_t pixels() const { return int64_t(width) * height; }
    bool operator==(const ImageSize&) const = default;
};

/// Largest accepted width or height: bounds what a request can make us allocate.
constexpr int kMaxImageSide = 16384;

/// Parses "WIDTHxHEIGHT" (e.g. "512x512", 1 to kMaxImageSide per side). Throws
/// ArgumentError naming the text and the expected form.
ImageSize parseImageSize(const std::string& text);
/// "WIDTHxHEIGHT".
std::string toString(ImageSize size);

/// What a user chooses about a view; CONVENTIONS.md gives the meaning.
struct ViewParams {
    double azimuthDeg = 0.0;    ///< turn about world +y
    double elevationDeg = 0.0;  ///< then tilt toward +y
    double zoom = 1.0;          ///< > 0; divides the window (or the tangent of the half FOV)
    bool perspective = false;
    double fovDeg = 30.0;   ///< vertical field of view (perspective), in (0, 180)
    double distance = 3.0;  ///< eye distance from the origin in units of R0 (perspective)
    /// Moves the window across the view plane, along image right and up:
    /// orthographic, its centre sits at (panX, panY) R0 instead of the origin;
    /// perspective, at (panX, panY) tan(fov / 2) on the plane one unit in
    /// front of the eye. Zero keeps the origin at the image centre. The
    /// accumulators (PixelMap) and project() honour it; the reference
    /// integrators take unpanned views.
    double panX = 0.0;
    double panY = 0.0;
};

/// Throws ArgumentError, naming the value and what is expected, for an
/// image side outside 1 .. kMaxImageSide, a zoom that is not finite and
/// positive, angles or pan that are not finite, or (perspective) a field of
/// view outside (0, 180) degrees or a distance that is not finite and positive.
void checkView(const ViewParams& view, ImageSize size);

}  // namespace mcvr

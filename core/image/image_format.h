#pragma once
// The formats an image is encoded in for a reader that names one (a
// request's format or Accept header): 8-bit PNG or JPEG of Eq. 15, or the
// unquantized intensity as float OpenEXR.

#include <string>

namespace mcvr {

enum class ImageFormat { Png, Jpeg, Exr };

/// "png", "jpg", "exr": the extension OpenImageIO encodes by.
std::string formatExtension(ImageFormat format);
/// "image/png", "image/jpeg", "image/x-exr".
std::string formatMediaType(ImageFormat format);

}  // namespace mcvr

#pragma once
// The encodings an image is delivered in: 8-bit PNG or JPEG of Eq. 15, or
// float OpenEXR of the intensity itself.

#include <string>

namespace mcvr {

enum class ImageFormat { Png, Jpeg, Exr };

/// "png", "jpg", "exr": the extension OpenImageIO encodes by.
std::string formatExtension(ImageFormat format);
/// "image/png", "image/jpeg", "image/x-exr".
std::string formatMediaType(ImageFormat format);

}  // namespace mcvr

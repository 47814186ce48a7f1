#include "core/image/image_format.h"

namespace mcvr {

std::string formatExtension(ImageFormat format) {
    switch (format) {
        case ImageFormat::Png:
            return "png";
        case ImageFormat::Jpeg:
            return "jpg";
        case ImageFormat::Exr:
            return "exr";
    }
    return "png";
}

std::string formatMediaType(ImageFormat format) {
    switch (format) {
        case ImageFormat::Png:
            return "image/png";
        case ImageFormat::Jpeg:
            return "image/jpeg";
        case ImageFormat::Exr:
            return "image/x-exr";
    }
    return "image/png";
}

}  // namespace mcvr

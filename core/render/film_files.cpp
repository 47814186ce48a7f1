// The Film's image files and encoded images. They go through OpenImageIO,
// so they are built into mcvr_image_io with the writers they call, and a
// program that writes no images can use a Film without linking it.

#include "core/image/image_io.h"
#include "core/render/film.h"

namespace mcvr {

void Film::writePixels(const std::string& path) const {
    writeImage8(path, pixels(), size(), channels());
}

void Film::writeIntensity(const std::string& path) const {
    writeImageFloat(path, intensity(), size(), channels());
}

void Film::writeFiles(const std::string& image, const std::optional<std::string>& intensity) const {
    ImageFileSet files;
    files.add8(image, pixels(), size(), channels());
    if (intensity) files.addFloat(*intensity, this->intensity(), size(), channels());
    files.commit();
}

std::string Film::encode(ImageFormat format) const {
    if (format == ImageFormat::Exr) return encodeImageFloat("exr", intensity(), size(), channels());
    return encodeImage8(formatExtension(format), pixels(), size(), channels());
}

}  // namespace mcvr

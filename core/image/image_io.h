#pragma once
// Image files through OpenImageIO: 8-bit display images in any format OIIO
// writes by extension (png, jpg, tif, ...) and the unquantized intensity as
// 32-bit float OpenEXR. Row 0 is the top of the image in every file.

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "core/render/camera.h"

namespace mcvr {

/// Writes W * H * channels bytes (row 0 at the top, channels interleaved) as
/// an 8-bit image whose format follows the extension of `path`. One channel
/// is gray, three are R, G, B. The file appears complete or not at all
/// (written to a temporary file beside it, then renamed). Throws ArgumentError
/// for a wrong pixel count or channel count and Error naming the file and
/// OpenImageIO's message when it cannot be written.
void writeImage8(const std::string& path, std::span<const uint8_t> pixels, ImageSize size,
                 int channels = 1);

/// As writeImage8 for 32-bit floats; meant for .exr (float is kept exactly),
/// other formats convert as OpenImageIO does (8-bit ones clamp to [0, 1]).
void writeImageFloat(const std::string& path, std::span<const float> pixels, ImageSize size,
                     int channels = 1);

/// Image files written together: each to a temporary file beside it, all
/// renamed into place only once every one is written, so that a command
/// that writes two (a display image and its float EXR) leaves both or
/// neither. Files not committed are removed, also when the process is
/// interrupted (interrupt_cleanup.h).
class ImageFileSet {
  public:
    ImageFileSet();
    ~ImageFileSet();
    ImageFileSet(const ImageFileSet&) = delete;
    ImageFileSet& operator=(const ImageFileSet&) = delete;

    /// Writes what writeImage8 writes, into a temporary file; throws as it does.
    void add8(const std::string& path, std::span<const uint8_t> pixels, ImageSize size,
              int channels = 1);
    /// Writes what writeImageFloat writes, into a temporary file.
    void addFloat(const std::string& path, std::span<const float> pixels, ImageSize size,
                  int channels = 1);
    /// Renames every file into place, in the order added. Throws Error
    /// naming the file that could not be moved.
    void commit();

  private:
    struct Staged;
    std::vector<std::unique_ptr<Staged>> staged_;
};

/// The bytes writeImage8() would write to a file ending in "." + format
/// (png, jpg, exr, ...), made in memory. Throws ArgumentError as writeImage8
/// does and for a format OpenImageIO cannot write to memory, Error when
/// encoding fails.
std::string encodeImage8(const std::string& format, std::span<const uint8_t> pixels, ImageSize size,
                         int channels = 1);
/// The bytes writeImageFloat() would write, made in memory.
std::string encodeImageFloat(const std::string& format, std::span<const float> pixels,
                             ImageSize size, int channels = 1);

/// Pixels of an image file, row 0 at the top, channels interleaved.
template <typename T>
struct ImageData {
    int width = 0;
    int height = 0;
    int channels = 0;
    std::vector<T> data;

    ImageSize size() const { return {width, height}; }
};

/// Reads the first subimage as float. 8-bit files come back as value / 255
/// (OpenImageIO's convention). Throws Error naming the file and the reason.
ImageData<float> readImageFloat(const std::string& path);
/// Reads the first subimage as 8-bit values (float files are clamped to
/// [0, 1] and scaled to 0 .. 255 by OpenImageIO).
ImageData<uint8_t> readImage8(const std::string& path);

}  // namespace mcvr

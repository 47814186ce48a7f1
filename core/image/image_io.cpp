#include "core/image/image_io.h"

#include <filesystem>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include "core/util/error.h"
#include "core/util/interrupt_cleanup.h"
#include "core/util/text_file.h"

namespace mcvr {

namespace {

namespace fs = std::filesystem;

/// Caps what a file header can make the reader allocate.
constexpr int kMaxChannels = 64;

void checkLayout(size_t values, ImageSize size, int channels, const std::string& path) {
    if (channels < 1 || channels > 4)
        throw ArgumentError(path + ": " + std::to_string(channels) +
                            " channels requested; expected 1 (gray), 3 (RGB) or 4 (RGBA)");
    if (size.width < 1 || size.height < 1)
        throw ArgumentError(path + ": cannot write an empty " + toString(size) + " image");
    if (static_cast<int64_t>(values) != size.pixels() * channels)
        throw ArgumentError(path + ": " + std::to_string(values) + " values given but a " +
                            toString(size) + " image of " + std::to_string(channels) +
                            " channels needs " + std::to_string(size.pixels() * channels));
}

void nameChannels(OIIO::ImageSpec& spec) {
    static const char* kColour[] = {"R", "G", "B", "A"};
    spec.channelnames.clear();
    if (spec.nchannels == 1) {
        spec.channelnames.emplace_back("Y");
        return;
    }
    for (int c = 0; c < spec.nchannels; ++c) spec.channelnames.emplace_back(kColour[c]);
    spec.alpha_channel = spec.nchannels == 4 ? 3 : -1;
}

// Writes the image into a new temporary file beside `path` and returns its
// name; on any failure the temporary file is removed, whether OpenImageIO
// got as far as creating it or not.
fs::path stagePixels(const std::string& path, OIIO::TypeDesc type, const void* data, ImageSize size,
                     int channels) {
    auto out = OIIO::ImageOutput::create(path);
    if (!out)
        throw Error(path + ": cannot write this kind of image (" + OIIO::geterror() +
                    "); use an extension such as .png, .tif or .exr");
    OIIO::ImageSpec spec(size.width, size.height, channels, type);
    nameChannels(spec);
    const fs::path temp = temporaryBeside(path);
    const InterruptCleanup cleanup(temp);
    auto removeAndFail = [&](const std::string& why) {
        std::error_code ignored;
        fs::remove(temp, ignored);
        throw Error(path + ": " + why);
    };
    if (!out->open(temp.string(), spec))
        removeAndFail("cannot create the image file: " + out->geterror() +
                      " (does the folder exist and is it writable, and does the format hold " +
                      std::to_string(channels) + "-channel " + type.c_str() + " images?)");
    const bool written = out->write_image(type, data);
    const bool closed = out->close();
    if (!written || !closed) removeAndFail("writing the image failed: " + out->geterror());
    return temp;
}

// The same encoder stagePixels() uses, writing into memory: a server's image
// is then byte for byte the file the offline renderer writes.
std::string encodePixels(const std::string& format, OIIO::TypeDesc type, const void* data,
                         ImageSize size, int channels) {
    const std::string name = "image." + format;
    auto out = OIIO::ImageOutput::create(name);
    if (!out || !out->supports("ioproxy"))
        throw ArgumentError("cannot encode ." + format + " images in memory (" + OIIO::geterror() +
                            "); use png, jpg or exr");
    OIIO::ImageSpec spec(size.width, size.height, channels, type);
    nameChannels(spec);
    std::vector<unsigned char> bytes;
    OIIO::Filesystem::IOVecOutput proxy(bytes);
    if (!out->set_ioproxy(&proxy) || !out->open(name, spec) || !out->write_image(type, data) ||
        !out->close())
        throw Error("encoding a " + toString(size) + " ." + format +
                    " image failed: " + out->geterror());
    return std::string(bytes.begin(), bytes.end());
}

template <typename T>
ImageData<T> readPixels(const std::string& path, OIIO::TypeDesc type) {
    auto in = OIIO::ImageInput::open(path);
    if (!in) throw Error(path + ": cannot read the image: " + OIIO::geterror());
    const OIIO::ImageSpec& spec = in->spec();
    if (spec.depth > 1 || spec.width < 1 || spec.height < 1 || spec.nchannels < 1 ||
        spec.width > kMaxImageSide || spec.height > kMaxImageSide || spec.nchannels > kMaxChannels)
        throw Error(path + ": expected a 2-D image of at most " + std::to_string(kMaxImageSide) +
                    " pixels per side and " + std::to_string(kMaxChannels) + " channels, found " +
                    std::to_string(spec.width) + "x" + std::to_string(spec.height) + "x" +
                    std::to_string(spec.depth) + " with " + std::to_string(spec.nchannels) +
                    " channels");
    ImageData<T> image;
    image.width = spec.width;
    image.height = spec.height;
    image.channels = spec.nchannels;
    image.data.resize(static_cast<size_t>(image.width) * image.height * image.channels);
    if (!in->read_image(0, 0, 0, spec.nchannels, type, image.data.data()))
        throw Error(path + ": reading the pixels failed: " + in->geterror());
    in->close();
    return image;
}

}  // namespace

struct ImageFileSet::Staged {
    Staged(std::string p, fs::path t) : path(std::move(p)), temp(std::move(t)), cleanup(temp) {}

    std::string path;
    fs::path temp;
    InterruptCleanup cleanup;
};

ImageFileSet::ImageFileSet() = default;

ImageFileSet::~ImageFileSet() {
    for (const auto& s : staged_) {
        std::error_code ignored;
        fs::remove(s->temp, ignored);
    }
}

void ImageFileSet::add8(const std::string& path, std::span<const uint8_t> pixels, ImageSize size,
                        int channels) {
    checkLayout(pixels.size(), size, channels, path);
    const fs::path temp = stagePixels(path, OIIO::TypeDesc::UINT8, pixels.data(), size, channels);
    staged_.push_back(std::make_unique<Staged>(path, temp));
}

void ImageFileSet::addFloat(const std::string& path, std::span<const float> pixels, ImageSize size,
                            int channels) {
    checkLayout(pixels.size(), size, channels, path);
    const fs::path temp = stagePixels(path, OIIO::TypeDesc::FLOAT, pixels.data(), size, channels);
    staged_.push_back(std::make_unique<Staged>(path, temp));
}

void ImageFileSet::commit() {
    while (!staged_.empty()) {
        const Staged& s = *staged_.front();
        std::error_code ec;
        fs::rename(s.temp, s.path, ec);
        if (ec)
            throw Error(s.path + ": cannot move the finished image into place: " + ec.message());
        staged_.erase(staged_.begin());
    }
}

void writeImage8(const std::string& path, std::span<const uint8_t> pixels, ImageSize size,
                 int channels) {
    ImageFileSet files;
    files.add8(path, pixels, size, channels);
    files.commit();
}

void writeImageFloat(const std::string& path, std::span<const float> pixels, ImageSize size,
                     int channels) {
    ImageFileSet files;
    files.addFloat(path, pixels, size, channels);
    files.commit();
}

std::string encodeImage8(const std::string& format, std::span<const uint8_t> pixels, ImageSize size,
                         int channels) {
    checkLayout(pixels.size(), size, channels, "a ." + format + " image");
    return encodePixels(format, OIIO::TypeDesc::UINT8, pixels.data(), size, channels);
}

std::string encodeImageFloat(const std::string& format, std::span<const float> pixels,
                             ImageSize size, int channels) {
    checkLayout(pixels.size(), size, channels, "a ." + format + " image");
    return encodePixels(format, OIIO::TypeDesc::FLOAT, pixels.data(), size, channels);
}

ImageData<float> readImageFloat(const std::string& path) {
    return readPixels<float>(path, OIIO::TypeDesc::FLOAT);
}

ImageData<uint8_t> readImage8(const std::string& path) {
    return readPixels<uint8_t>(path, OIIO::TypeDesc::UINT8);
}

}  // namespace mcvr

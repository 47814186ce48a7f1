#include "core/image/image_io.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <random>

#include <gtest/gtest.h>

#include "core/util/error.h"

namespace mcvr {
namespace {

namespace fs = std::filesystem;

/// A fresh folder under the system's temporary directory, removed afterwards.
class ImageIo : public testing::Test {
  protected:
    void SetUp() override {
        std::random_device rd;
        dir_ = fs::temp_directory_path() / ("mcvr_image_io_" + std::to_string(rd()));
        fs::create_directories(dir_);
    }
    void TearDown() override { fs::remove_all(dir_); }

    std::string path(const std::string& name) const { return (dir_ / name).string(); }
    std::vector<std::string> files() const {
        std::vector<std::string> names;
        for (const auto& e : fs::directory_iterator(dir_)) names.push_back(e.path().filename());
        std::sort(names.begin(), names.end());
        return names;
    }

    fs::path dir_;
};

TEST_F(ImageIo, FloatExrRoundTripsExactlyWithRowZeroAtTheTop) {
    const ImageSize size{5, 3};
    std::vector<float> pixels(15);
    for (size_t i = 0; i < pixels.size(); ++i) pixels[i] = 1e-7f * float(i) + 0.1234567e-5f;
    pixels[0] = 0.75f;  // the top-left pixel is the bright one
    writeImageFloat(path("i.exr"), pixels, size);
    const ImageData<float> back = readImageFloat(path("i.exr"));
    EXPECT_EQ(back.width, 5);
    EXPECT_EQ(back.height, 3);
    EXPECT_EQ(back.channels, 1);
    // Exact equality: the file holds 32-bit floats, not half.
    EXPECT_EQ(back.data, pixels);
    EXPECT_EQ(files(), std::vector<std::string>{"i.exr"});  // no temporary left behind
}

TEST_F(ImageIo, EightBitPngRoundTripsWithRowZeroAtTheTop) {
    const ImageSize size{4, 3};
    std::vector<uint8_t> pixels(12, 10);
    pixels[0] = 255;  // top left
    pixels[11] = 1;   // bottom right
    pixels[5] = 128;
    writeImage8(path("q.png"), pixels, size);
    const ImageData<uint8_t> back = readImage8(path("q.png"));
    EXPECT_EQ(back.size(), size);
    EXPECT_EQ(back.channels, 1);
    EXPECT_EQ(back.data, pixels);
    // Read as float, 8-bit values come back over 255.
    const ImageData<float> asFloat = readImageFloat(path("q.png"));
    EXPECT_FLOAT_EQ(asFloat.data[0], 1.0f);
    EXPECT_FLOAT_EQ(asFloat.data[5], 128.0f / 255);
}

TEST_F(ImageIo, OtherFormatsByExtension) {
    const ImageSize size{3, 2};
    const std::vector<uint8_t> pixels = {0, 50, 100, 150, 200, 250};
    writeImage8(path("q.tif"), pixels, size);
    EXPECT_EQ(readImage8(path("q.tif")).data, pixels);
    writeImage8(path("q.jpg"), pixels, size);
    const ImageData<uint8_t> jpg = readImage8(path("q.jpg"));  // lossy: close, not equal
    ASSERT_EQ(jpg.data.size(), pixels.size());
    for (size_t i = 0; i < pixels.size(); ++i) EXPECT_NEAR(jpg.data[i], pixels[i], 12);
}

TEST_F(ImageIo, ThreeChannelImages) {
    const ImageSize size{2, 2};
    const std::vector<uint8_t> rgb = {255, 0, 0, 0, 255, 0, 0, 0, 255, 9, 8, 7};
    writeImage8(path("c.png"), rgb, size, 3);
    const ImageData<uint8_t> back = readImage8(path("c.png"));
    EXPECT_EQ(back.channels, 3);
    EXPECT_EQ(back.data, rgb);
    const std::vector<float> rgbf = {0.5f, 1e-6f, 2.0f, 0, 0, 0, 3, 4, 5, 0.25f, 0.125f, 1};
    writeImageFloat(path("c.exr"), rgbf, size, 3);
    const ImageData<float> backf = readImageFloat(path("c.exr"));
    EXPECT_EQ(backf.channels, 3);
    EXPECT_EQ(backf.data, rgbf);
}

TEST_F(ImageIo, ReplacesAnExistingFile) {
    writeImage8(path("r.png"), std::vector<uint8_t>(4, 1), {2, 2});
    writeImage8(path("r.png"), std::vector<uint8_t>(4, 2), {2, 2});
    EXPECT_EQ(readImage8(path("r.png")).data, std::vector<uint8_t>(4, 2));
    EXPECT_EQ(files(), std::vector<std::string>{"r.png"});
}

TEST_F(ImageIo, ErrorsNameTheFile) {
    const std::vector<float> pixels(4, 0.5f);
    auto expectError = [](auto&& call, const std::string& name) {
        try {
            call();
            ADD_FAILURE() << "no exception for " << name;
        } catch (const Error& e) {
            EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
        }
    };
    expectError(
        [&] {
            writeImageFloat(path("x.unknownformat"), pixels, {2, 2});
        },
        "x.unknownformat");
    expectError(
        [&] {
            writeImageFloat(path("missing/dir/x.exr"), pixels, {2, 2});
        },
        "missing/dir/x.exr");
    expectError([&] { readImageFloat(path("absent.exr")); }, "absent.exr");
    EXPECT_THROW(writeImageFloat(path("x.exr"), pixels, {3, 2}), ArgumentError);
    EXPECT_THROW(writeImageFloat(path("x.exr"), pixels, {2, 2}, 5), ArgumentError);
    // A file that is not an image.
    { std::ofstream(path("junk.png")) << "not a png"; }
    expectError([&] { readImage8(path("junk.png")); }, "junk.png");
    EXPECT_EQ(files(), std::vector<std::string>{"junk.png"});
}

TEST_F(ImageIo, AFormatThatCannotHoldTheImageLeavesNoTemporary) {
    // OpenImageIO creates the GIF file before it finds that it cannot write
    // a single-channel image into it.
    EXPECT_THROW(writeImage8(path("x.gif"), std::vector<uint8_t>(4, 9), {2, 2}), Error);
    EXPECT_EQ(files(), std::vector<std::string>{});
}

TEST_F(ImageIo, AFileSetWritesEveryFileOrNone) {
    const std::vector<uint8_t> pixels(4, 7);
    const std::vector<float> intensity(4, 0.25f);
    {
        ImageFileSet files;
        files.add8(path("q.png"), pixels, {2, 2});
        EXPECT_THROW(files.addFloat(path("missing/q.exr"), intensity, {2, 2}), Error);
    }
    EXPECT_EQ(files(), std::vector<std::string>{});
    ImageFileSet both;
    both.add8(path("q.png"), pixels, {2, 2});
    both.addFloat(path("q.exr"), intensity, {2, 2});
    EXPECT_EQ(files().size(), 2u) << "two temporaries before the commit";
    EXPECT_FALSE(fs::exists(path("q.png")));
    both.commit();
    EXPECT_EQ(files(), (std::vector<std::string>{"q.exr", "q.png"}));
    EXPECT_EQ(readImage8(path("q.png")).data, pixels);
    EXPECT_EQ(readImageFloat(path("q.exr")).data, intensity);
}

}  // namespace
}  // namespace mcvr

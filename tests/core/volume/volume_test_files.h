#pragma once
// Helpers for the volume reader tests: a temporary folder that cleans up
// after itself, sample encoding in any type and byte order, gzip and zlib
// compression, and reading a whole source through a chosen slab size.

#include <algorithm>
#include <atomic>
#include <bit>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <unistd.h>
#include <zlib.h>

#include "core/util/error.h"
#include "core/volume/slab_source.h"
#include "core/volume/volume_info.h"

namespace mcvr::test {

/// A fresh folder under the system's temporary directory, removed with
/// everything in it when the object goes.
class TempDir {
  public:
    TempDir() {
        static std::atomic<int> counter{0};
        std::random_device rd;
        path_ = std::filesystem::temp_directory_path() /
                ("mcvr_volume_test_" + std::to_string(::getpid()) + "_" +
                 std::to_string(counter++) + "_" + std::to_string(rd()));
        std::filesystem::create_directories(path_);
    }
    ~TempDir() {
        std::error_code ec;
        std::filesystem::remove_all(path_, ec);
    }
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;

    const std::filesystem::path& path() const { return path_; }
    std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

  private:
    std::filesystem::path path_;
};

inline void writeFile(const std::filesystem::path& path, const std::string& bytes) {
    std::ofstream out(path, std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    if (!out) throw std::runtime_error("cannot write " + path.string());
}

inline std::string fileContents(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

template <typename T>
void appendValue(std::string& out, T v, bool bigEndian) {
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    if (bigEndian != (std::endian::native == std::endian::big)) std::reverse(b, b + sizeof(T));
    out.append(b, sizeof(T));
}

/// The bytes of `values` stored as `type` in the given byte order.
inline std::string encodeSamples(const std::vector<double>& values, ScalarType type,
                                 bool bigEndian = false) {
    std::string out;
    for (double v : values) {
        switch (type) {
            case ScalarType::UInt8:
                appendValue(out, static_cast<uint8_t>(v), bigEndian);
                break;
            case ScalarType::Int8:
                appendValue(out, static_cast<int8_t>(v), bigEndian);
                break;
            case ScalarType::UInt16:
                appendValue(out, static_cast<uint16_t>(v), bigEndian);
                break;
            case ScalarType::Int16:
                appendValue(out, static_cast<int16_t>(v), bigEndian);
                break;
            case ScalarType::UInt32:
                appendValue(out, static_cast<uint32_t>(v), bigEndian);
                break;
            case ScalarType::Int32:
                appendValue(out, static_cast<int32_t>(v), bigEndian);
                break;
            case ScalarType::Float32:
                appendValue(out, static_cast<float>(v), bigEndian);
                break;
            case ScalarType::Float64:
                appendValue(out, v, bigEndian);
                break;
        }
    }
    return out;
}

/// Compresses with deflate; windowBits 15 + 16 writes a gzip file, 15 a
/// zlib stream (MetaImage's CompressedData).
inline std::string deflateBytes(const std::string& data, int windowBits) {
    z_stream z{};
    if (deflateInit2(&z, 6, Z_DEFLATED, windowBits, 8, Z_DEFAULT_STRATEGY) != Z_OK)
        throw std::runtime_error("deflateInit2 failed");
    std::string out(deflateBound(&z, static_cast<uLong>(data.size())) + 64, '\0');
    z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
    z.avail_in = static_cast<uInt>(data.size());
    z.next_out = reinterpret_cast<Bytef*>(out.data());
    z.avail_out = static_cast<uInt>(out.size());
    const int code = deflate(&z, Z_FINISH);
    deflateEnd(&z);
    if (code != Z_STREAM_END) throw std::runtime_error("deflate failed");
    out.resize(z.total_out);
    return out;
}

inline std::string gzipBytes(const std::string& data) {
    return deflateBytes(data, 15 + 16);
}
inline std::string zlibBytes(const std::string& data) {
    return deflateBytes(data, 15);
}

/// Every sample of `source` read from slice 0 with reads of `slab` slices.
inline std::vector<float> readSamples(SlabSource& source, int64_t slab) {
    const VolumeInfo& info = source.info();
    std::vector<float> all(static_cast<size_t>(info.voxelCount()));
    std::vector<float> buffer(static_cast<size_t>(slab * info.sliceVoxels()));
    source.rewind();
    int64_t done = 0;
    while (done < info.dims[2]) {
        const int64_t got = source.read(slab, buffer);
        if (got <= 0) throw std::runtime_error("source ended early");
        std::copy_n(buffer.begin(), got * info.sliceVoxels(),
                    all.begin() + done * info.sliceVoxels());
        done += got;
    }
    return all;
}

/// A small test pattern: distinct values in 0..119 (they fit every type).
inline std::vector<double> patternValues(int64_t nx, int64_t ny, int64_t nz) {
    std::vector<double> v;
    for (int64_t k = 0; k < nz; ++k)
        for (int64_t j = 0; j < ny; ++j)
            for (int64_t i = 0; i < nx; ++i) v.push_back(double((i + 5 * j + 17 * k) % 120));
    return v;
}

inline std::vector<float> asFloats(const std::vector<double>& v) {
    return std::vector<float>(v.begin(), v.end());
}

/// All eight storage types, for parameterised tests.
inline const std::vector<ScalarType>& allTypes() {
    static const std::vector<ScalarType> types = {
        ScalarType::UInt8,  ScalarType::Int8,  ScalarType::UInt16,  ScalarType::Int16,
        ScalarType::UInt32, ScalarType::Int32, ScalarType::Float32, ScalarType::Float64};
    return types;
}

/// Expects `f` to throw VolumeError whose message holds every one of `parts`
/// (the file's name and the words that say what is wrong).
template <typename F>
void expectVolumeError(F&& f, std::initializer_list<std::string> parts) {
    EXPECT_THROW(f(), VolumeError);
    try {
        f();
    } catch (const VolumeError& e) {
        const std::string message = e.what();
        for (const std::string& p : parts)
            EXPECT_NE(message.find(p), std::string::npos)
                << "the message '" << message << "' does not contain '" << p << "'";
    }
}

}  // namespace mcvr::test

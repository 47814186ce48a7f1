#include "core/volume_io/data_layout.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <system_error>

#include "core/util/error.h"

namespace mcvr {
namespace {

// "engine.nhdr" for data in the header's own file, or
// "engine.nhdr (data file engine.raw.gz)" so that the user sees both names.
std::string describeSource(const std::string& owner, const std::filesystem::path& file) {
    if (file.string() == owner) return owner;
    return owner + " (data file " + file.string() + ")";
}

int64_t fileSizeOf(const std::string& owner, const std::filesystem::path& file) {
    std::error_code ec;
    const auto status = std::filesystem::status(file, ec);
    if (ec || !std::filesystem::exists(status))
        throw VolumeError(owner + ": data file '" + file.string() +
                          "' does not exist (a header names its data file relative to the "
                          "header's own folder)");
    if (!std::filesystem::is_regular_file(status))
        throw VolumeError(owner + ": data file '" + file.string() + "' is not a regular file");
    const auto size = std::filesystem::file_size(file, ec);
    if (ec)
        throw VolumeError(owner + ": cannot get the size of data file '" + file.string() +
                          "': " + ec.message());
    return static_cast<int64_t>(size);
}

// The byte after `lines` newlines that follow `offset`: NRRD's "line skip",
// used to step over the text header of another format (PGM, for example).
int64_t skipLines(const std::string& owner, const DataSegment& s) {
    std::ifstream in(s.file, std::ios::binary);
    if (!in) throw VolumeError(owner + ": cannot open data file '" + s.file.string() + "'");
    in.seekg(s.offset);
    for (int64_t found = 0; found < s.lineSkip; ++found) {
        in.ignore(std::numeric_limits<std::streamsize>::max(), '\n');
        if (!in)
            throw VolumeError(describeSource(owner, s.file) + ": line skip " +
                              std::to_string(s.lineSkip) +
                              " goes past the end of the file, which has only " +
                              std::to_string(found) + " lines after the header");
    }
    return static_cast<int64_t>(in.tellg());
}

std::string segmentShare(const DataLayout& layout, const DataSegment& s) {
    if (layout.segments.size() == 1) return "";
    return " (" + std::to_string(s.bytes) + " bytes in each of its " +
           std::to_string(layout.segments.size()) + " data files)";
}

// Raw data can be checked against the file size before anything is read.
void checkRawSize(const DataLayout& layout, const DataSegment& s, int64_t start, int64_t size) {
    const std::string& owner = layout.info.path;
    const int64_t available = std::max<int64_t>(0, size - start);
    const std::string where = s.file.string() == owner ? "" : " of data file " + s.file.string();
    const std::string from = " (from byte " + std::to_string(start) + where + ")";
    if (available < s.bytes)
        throw VolumeError(owner + ": " + layout.describedBy + " says " +
                          describeLayout(layout.info) + segmentShare(layout, s) +
                          " but the data holds only " + std::to_string(available) + " bytes" +
                          from + ": the file is truncated, or the sizes or type are wrong");
    if (available > s.bytes)
        throw VolumeError(owner + ": " + layout.describedBy + " says " +
                          describeLayout(layout.info) + segmentShare(layout, s) +
                          " but the data holds " + std::to_string(available) + " bytes" + from +
                          ": size mismatch; check the sizes and type, or skip a leading "
                          "header with a byte skip / header size");
}

// Deflate codes a run of 258 bytes in two bits at the least, so a stream
// decompresses to at most 1032 times its size: a bound on what compressed
// data can hold that needs no decompression.
constexpr int64_t kMaxDeflateRatio = 1032;

void checkCompressedSize(const DataLayout& layout, const DataSegment& s, int64_t start,
                         int64_t size) {
    const std::string& owner = layout.info.path;
    const int64_t available = std::max<int64_t>(0, size - start);
    const uint64_t needed = static_cast<uint64_t>(s.decodedSkip) + static_cast<uint64_t>(s.bytes);
    if (needed <= static_cast<uint64_t>(available) * kMaxDeflateRatio) return;
    const std::string skipped =
        s.decodedSkip > 0 ? " after skipping " + std::to_string(s.decodedSkip) + " bytes" : "";
    throw VolumeError(describeSource(owner, s.file) + ": " + layout.describedBy + " says " +
                      describeLayout(layout.info) + segmentShare(layout, s) + skipped +
                      ", but the compressed data hold " + std::to_string(available) +
                      " bytes, which decompress to at most " +
                      std::to_string(available * kMaxDeflateRatio) +
                      ": the file is truncated, or the sizes, type or skip are wrong");
}

// The byte where a segment's data begin: after its offset, lines and skipped
// bytes, or where the samples end the file for a skip of -1. A skip past the
// end of the file is refused here, before any sum could overflow.
int64_t segmentStart(const std::string& owner, const DataSegment& s, int64_t size) {
    const int64_t afterLines = s.lineSkip > 0 ? skipLines(owner, s) : s.offset;
    if (s.fileSkip == -1) return std::max(afterLines, size - s.bytes);
    if (s.fileSkip > size - afterLines)
        throw VolumeError(describeSource(owner, s.file) + ": the header skips " +
                          std::to_string(s.fileSkip) +
                          " bytes (byte skip / header size), past the end of the file, which "
                          "holds " +
                          std::to_string(size - afterLines) +
                          " bytes there: check the skip, or whether this is the right data file");
    return afterLines + s.fileSkip;
}

std::string numberText(double v) {
    std::ostringstream s;
    s.precision(12);
    s << v;
    return s.str();
}

}  // namespace

void checkGeometry(const VolumeInfo& info) {
    int64_t voxels = 1;
    for (int a = 0; a < 3; ++a) {
        const int64_t n = info.dims[a];
        if (n <= 0)
            throw VolumeError(info.path + ": size " + std::to_string(n) + " along axis " +
                              std::to_string(a) + ": every size must be positive");
        if (n > kMaxVoxels / voxels)
            throw VolumeError(info.path + ": sizes " + std::to_string(info.dims[0]) + " " +
                              std::to_string(info.dims[1]) + " " + std::to_string(info.dims[2]) +
                              " give more than 2^40 voxels, the most this program reads");
        voxels *= n;
    }
    for (int a = 0; a < 3; ++a) {
        const double s = info.spacing[a];
        if (!(std::isfinite(s) && s > 0.0))
            throw VolumeError(info.path + ": spacing " + numberText(s) + " along axis " +
                              std::to_string(a) + ": spacings must be positive and finite");
    }
}

std::string describeLayout(const VolumeInfo& info) {
    return std::to_string(info.dims[0]) + "x" + std::to_string(info.dims[1]) + "x" +
           std::to_string(info.dims[2]) + " " + scalarName(info.type) + " = " +
           std::to_string(info.voxelCount() * scalarBytes(info.type)) + " bytes";
}

std::vector<ResolvedSegment> resolveSegments(const DataLayout& layout) {
    checkGeometry(layout.info);
    const std::string& owner = layout.info.path;
    [[maybe_unused]] int64_t total = 0;
    std::vector<ResolvedSegment> resolved;
    resolved.reserve(layout.segments.size());
    for (const DataSegment& s : layout.segments) {
        assert(s.fileSkip >= 0 || (s.fileSkip == -1 && layout.encoding == DataEncoding::Raw));
        const int64_t size = fileSizeOf(owner, s.file);
        const int64_t start = segmentStart(owner, s, size);
        if (layout.encoding == DataEncoding::Raw) checkRawSize(layout, s, start, size);
        if (layout.encoding == DataEncoding::Deflate) checkCompressedSize(layout, s, start, size);
        resolved.push_back({s.file, start, s.decodedSkip, s.bytes});
        total += s.bytes;
    }
    assert(total == layout.info.voxelCount() * scalarBytes(layout.info.type));
    return resolved;
}

}  // namespace mcvr

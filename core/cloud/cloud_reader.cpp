#include "core/cloud/cloud_reader.h"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>

#include <nlohmann/json.hpp>

#include "core/cloud/cloud_format.h"
#include "core/cloud/coarse_section.h"
#include "core/util/crc32c.h"
#include "core/util/error.h"
#include "core/util/nested_json.h"

namespace mcvr {
namespace {

std::string hex32(uint32_t v) {
    char text[11];
    std::snprintf(text, sizeof text, "0x%08x", v);
    return text;
}

// The first bytes of a file that is not a cloud, as text and as hex.
std::string describeMagic(const uint8_t* p, size_t n) {
    std::string text, hex;
    for (size_t i = 0; i < n; ++i) {
        text += (p[i] >= 0x20 && p[i] < 0x7f) ? char(p[i]) : '.';
        char byte[3];
        std::snprintf(byte, sizeof byte, "%02x", p[i]);
        hex += byte;
    }
    return "\"" + text + "\" (0x" + hex + ")";
}

// "10", or "3, 6, then 10" for a schedule.
std::string scheduleText(const CloudHeader& h) {
    std::string text;
    for (const uint32_t n : h.chunkSchedule) text += std::to_string(n) + ", ";
    return text + (h.chunkSchedule.empty() ? "" : "then ") + std::to_string(h.chunkSamples);
}

}  // namespace

CloudReader::CloudReader(std::istream& in, std::string name) : in_(&in), name_(std::move(name)) {
    readHeader();
}

CloudReader::CloudReader(const std::filesystem::path& path) : name_(path.string()) {
    errno = 0;
    auto file = std::make_unique<std::ifstream>(path, std::ios::binary);
    if (!file->is_open()) {
        const int error = errno;
        throw CloudError("cannot open point cloud " + name_ + ": " +
                         (error != 0 ? std::strerror(error) : "the file cannot be opened"));
    }
    owned_ = std::move(file);
    in_ = owned_.get();
    readHeader();
}

void CloudReader::fail(const std::string& what) const {
    throw CloudError(name_ + what);
}

// The samples before a damaged chunk are a valid cloud: say how many there are.
void CloudReader::failChunk(const std::string& what) const {
    fail(": " + what + " (the " + std::to_string(samplesRead_) +
         " samples before it are intact; re-create the file for the rest)");
}

size_t CloudReader::readUpTo(uint8_t* dst, size_t n) {
    in_->read(reinterpret_cast<char*>(dst), std::streamsize(n));
    const size_t got = static_cast<size_t>(in_->gcount());
    if (got < n && in_->bad() && !in_->eof())
        fail(": read error after " + std::to_string(got) + " of " + std::to_string(n) + " bytes");
    return got;
}

uint32_t CloudReader::readFixedHeader(uint32_t& jsonBytes) {
    uint8_t prefix[kFileHeaderPrefixBytes];
    const size_t got = readUpTo(prefix, sizeof prefix);
    const size_t magicBytes = std::min(got, kCloudMagic.size());
    if (got == 0) fail(" is not an mcvr point cloud (it is empty)");
    if (std::memcmp(prefix, kCloudMagic.data(), magicBytes) != 0)
        fail(" is not an mcvr point cloud (magic " + describeMagic(prefix, magicBytes) +
             ", expected \"MCPCLOUD\")");
    if (got < sizeof prefix)
        fail(" is truncated inside its header (" + std::to_string(got) +
             " bytes; the fixed header alone is 16)");

    const uint32_t version = loadLE32(prefix + 8);
    const std::string supported = "1.." + std::to_string(CloudHeader::kFormatVersion);
    if (version > uint32_t(CloudHeader::kFormatVersion))
        fail(" has format version " + std::to_string(version) + "; this build reads versions " +
             supported + ": upgrade mcvr");
    if (version < 1)
        fail(" has format version 0; this build reads versions " + supported +
             ": the file is corrupted");

    jsonBytes = loadLE32(prefix + 12);
    if (jsonBytes > kMaxHeaderJsonBytes)
        fail(": header JSON length " + std::to_string(jsonBytes) + " bytes exceeds the limit of " +
             std::to_string(kMaxHeaderJsonBytes) + ": the file is corrupted");
    return version;
}

CloudHeader CloudReader::parseHeaderJson(std::span<const uint8_t> json, uint32_t version) const {
    nlohmann::json parsed;
    try {
        parsed = parseNestedJson({reinterpret_cast<const char*>(json.data()), json.size()},
                                 kMaxHeaderJsonDepth);
    } catch (const JsonTooDeep& e) {
        fail(": header JSON is malformed: " + std::string(e.what()) + ": the file is corrupted");
    } catch (const nlohmann::json::exception& e) {
        // parse_error, or out_of_range for a number beyond a double's range.
        fail(": header JSON is malformed: " + std::string(e.what()));
    }
    CloudHeader header;
    try {
        header = parsed.get<CloudHeader>();
    } catch (const CloudError& e) {
        fail(": " + std::string(e.what()));
    }
    if (uint32_t(header.formatVersion) != version)
        fail(": header JSON says format version " + std::to_string(header.formatVersion) +
             " but the file header says " + std::to_string(version) + ": the file is corrupted");
    return header;
}

void CloudReader::readHeader() {
    uint32_t jsonBytes = 0;
    const uint32_t version = readFixedHeader(jsonBytes);
    buffer_.resize(jsonBytes + kCrcBytes);
    const size_t jsonGot = readUpTo(buffer_.data(), buffer_.size());
    if (jsonGot < buffer_.size())
        fail(" is truncated inside its header (" +
             std::to_string(kFileHeaderPrefixBytes + jsonGot) + " bytes; the header is " +
             std::to_string(kFileHeaderPrefixBytes + buffer_.size()) + ")");
    const std::span<const uint8_t> json(buffer_.data(), jsonBytes);
    const uint32_t stored = loadLE32(buffer_.data() + jsonBytes);
    const uint32_t computed = crc32c(json);
    if (stored != computed)
        fail(": header CRC32C mismatch (stored " + hex32(stored) + ", computed " + hex32(computed) +
             "): the header is corrupted");
    header_ = parseHeaderJson(json, version);
    if (header_.residual) {
        coarseOffset_ = uint64_t(std::max<std::streamoff>(in_->tellg(), 0));
        coarse_ = readCoarseSection(*in_, header_, name_);
    }
    decoder_.emplace(header_);
}

std::optional<DecodedChunk> CloudReader::next() {
    DecodedChunk chunk;
    if (!next(chunk)) return std::nullopt;
    return chunk;
}

bool CloudReader::next(DecodedChunk& chunk) {
    if (finished_) return false;
    if (chunksRead_ == chunkCount(header_)) {
        finished_ = true;
        if (in_->peek() != std::istream::traits_type::eof())
            fail(" has data after its last chunk (the header says " +
                 std::to_string(header_.sampleCount) + " samples in " +
                 std::to_string(chunksRead_) +
                 " chunks): the file is corrupted or was appended to");
        return false;
    }
    auto endTruncated = [this] {
        finished_ = truncated_ = true;
        return false;
    };
    uint8_t prefixBytes[kChunkPrefixBytes];
    if (readUpTo(prefixBytes, sizeof prefixBytes) < sizeof prefixBytes) return endTruncated();
    ChunkPrefix prefix;
    try {
        prefix = decodeChunkPrefix(header_, prefixBytes, chunksRead_);
    } catch (const CloudError& e) {
        failChunk(e.what());
    }
    const uint32_t expected = chunkSampleCount(header_, chunksRead_);
    if (prefix.count != expected)
        failChunk("chunk " + std::to_string(chunksRead_) + ": holds " +
                  std::to_string(prefix.count) + " samples; expected " + std::to_string(expected) +
                  " (the header says " + std::to_string(header_.sampleCount) +
                  " samples in chunks of " + scheduleText(header_) + "): the file is corrupted");

    buffer_.resize(kChunkPrefixBytes + prefix.payloadBytes + kCrcBytes);
    std::memcpy(buffer_.data(), prefixBytes, sizeof prefixBytes);
    const size_t rest = buffer_.size() - kChunkPrefixBytes;
    if (readUpTo(buffer_.data() + kChunkPrefixBytes, rest) < rest) return endTruncated();
    try {
        decoder_->decode(buffer_, chunksRead_, chunk);
    } catch (const CloudError& e) {
        failChunk(e.what());
    }
    ++chunksRead_;
    samplesRead_ += chunk.count;
    lastChunkBytes_ = buffer_.size();
    return true;
}

std::string CloudReader::warning() const {
    if (!truncated_) return {};
    return name_ + " is truncated: " + std::to_string(samplesRead_) + " of " +
           std::to_string(header_.sampleCount) + " samples readable";
}

std::optional<uint64_t> CloudReader::bytesRemaining() {
    const std::istream::pos_type here = in_->tellg();
    if (here == std::istream::pos_type(-1)) return std::nullopt;
    in_->seekg(0, std::ios::end);
    const std::istream::pos_type end = in_->tellg();
    in_->clear();
    in_->seekg(here);
    if (end == std::istream::pos_type(-1) || end < here) return std::nullopt;
    return static_cast<uint64_t>(end - here);
}

void appendChunk(PointCloud& cloud, const DecodedChunk& chunk, uint64_t take) {
    const size_t first = static_cast<size_t>(cloud.size());
    const size_t n = static_cast<size_t>(take);
    cloud.resize(first + n);
    if (chunk.encoding == PositionEncoding::UNorm16)
        std::copy_n(chunk.unorm16.begin(), 3 * n, cloud.unorm16().begin() + 3 * first);
    else
        std::copy_n(chunk.float32.begin(), 3 * n, cloud.float32().begin() + 3 * first);
    for (size_t a = 0; a < cloud.attributeCount(); ++a) {
        const size_t stride = static_cast<size_t>(cloud.attributeStride(a));
        std::copy_n(chunk.attributes[a].begin(), n * stride,
                    cloud.attribute(a).begin() + first * stride);
    }
}

PointCloud readCloud(CloudReader& reader, uint64_t prefix, std::string* warning) {
    if (reader.chunksRead() != 0)
        throw ArgumentError("readCloud needs a reader at the first chunk; " + reader.name() +
                            " has been read up to sample " + std::to_string(reader.samplesRead()));
    CloudHeader header = reader.header();
    const uint64_t target = std::min(prefix, header.sampleCount);
    // Allocate by what the input can hold, not by what its header claims.
    const auto remaining = reader.bytesRemaining();
    // A set-coded sample takes one bit at the least.
    const bool set = header.chunkCoding == ChunkCoding::Set;
    const uint64_t bound = !remaining ? header.chunkSamples
                           : set      ? *remaining * 8
                                      : *remaining / sampleBytes(header);
    header.sampleCount = 0;
    PointCloud cloud(std::move(header));
    cloud.reserve(std::min(target, bound));
    DecodedChunk chunk;
    while (cloud.size() < target && reader.next(chunk)) {
        const uint32_t take = uint32_t(std::min<uint64_t>(chunk.count, target - cloud.size()));
        if (set) shuffleChunk(reader.header(), reader.chunksRead() - 1, chunk, take);
        appendChunk(cloud, chunk, take);
    }
    // A whole cloud is checked to its end, so that appended garbage is noticed.
    if (cloud.size() == reader.header().sampleCount) (void)reader.next();
    if (warning) *warning = cloud.size() < target ? reader.warning() : std::string();
    return cloud;
}

PointCloud readCloud(std::istream& in, uint64_t prefix, std::string* warning) {
    CloudReader reader(in);
    return readCloud(reader, prefix, warning);
}

PointCloud readCloud(const std::filesystem::path& path, uint64_t prefix, std::string* warning) {
    CloudReader reader(path);
    return readCloud(reader, prefix, warning);
}

}  // namespace mcvr

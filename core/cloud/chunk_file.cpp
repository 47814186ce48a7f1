#include "core/cloud/chunk_file.h"

#include "core/cloud/chunk_codec.h"
#include "core/cloud/chunk_schedule.h"
#include "core/cloud/cloud_format.h"
#include "core/cloud/cloud_reader.h"
#include "core/util/error.h"

namespace mcvr {

ChunkFile::ChunkFile(const std::filesystem::path& path) : path_(path), in_(path, std::ios::binary) {
    if (!in_) throw CloudError("cannot open " + path.string() + " for streaming");
    header_ = CloudReader(in_, path.string()).header();
    uint64_t offset = uint64_t(in_.tellg());
    const uint64_t count = mcvr::chunkCount(header_);
    offsets_.reserve(count + 1);
    for (uint64_t i = 0; i < count; ++i) {
        offsets_.push_back(offset);
        uint8_t prefix[kChunkPrefixBytes];
        in_.seekg(std::streamoff(offset));
        if (!in_.read(reinterpret_cast<char*>(prefix), sizeof prefix))
            throw CloudError(path.string() + " ends inside chunk " + std::to_string(i) + " of " +
                             std::to_string(count) + ": the cache should not have offered it");
        const ChunkPrefix p = decodeChunkPrefix(header_, prefix, i);
        offset += kChunkPrefixBytes + p.payloadBytes + kCrcBytes;
    }
    offsets_.push_back(offset);
}

uint64_t ChunkFile::bytes(uint64_t first, uint64_t count) const {
    return offsets_.at(first + count) - offsets_.at(first);
}

std::vector<uint8_t> ChunkFile::read(uint64_t first, uint64_t count) {
    std::vector<uint8_t> out(bytes(first, count));
    in_.clear();
    in_.seekg(std::streamoff(offsets_[first]));
    if (!in_.read(reinterpret_cast<char*>(out.data()), std::streamsize(out.size())))
        throw Error("cannot read chunks " + std::to_string(first) + " .. " +
                    std::to_string(first + count - 1) + " of " + path_.string() +
                    ": the file changed while it was being streamed");
    return out;
}

}  // namespace mcvr

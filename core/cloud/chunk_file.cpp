#include "core/cloud/chunk_file.h"

#include "core/cloud/chunk_codec.h"
#include "core/cloud/chunk_schedule.h"
#include "core/cloud/cloud_format.h"
#include "core/cloud/cloud_reader.h"
#include "core/util/error.h"

namespace mcvr {

ChunkFile::ChunkFile(const std::filesystem::path& path) : path_(path), in_(path, std::ios::binary) {
    if (!in_) throw CloudError("cannot open " + path.string() + " for streaming");
    {
        const CloudReader reader(in_, path.string());
        header_ = reader.header();
        coarseOffset_ = reader.coarseOffset();
    }
    uint64_t offset = uint64_t(in_.tellg());
    if (!header_.residual) coarseOffset_ = offset;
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
    if (!readAt(offsets_[first], out))
        throw Error("cannot read chunks " + std::to_string(first) + " .. " +
                    std::to_string(first + count - 1) + " of " + path_.string() +
                    ": the file changed while it was being streamed");
    return out;
}

std::vector<uint8_t> ChunkFile::readCoarseSection() {
    std::vector<uint8_t> out(offsets_[0] - coarseOffset_);
    if (!readAt(coarseOffset_, out))
        throw Error("cannot read the coarse section of " + path_.string() +
                    ": the file changed while it was being streamed");
    return out;
}

bool ChunkFile::readAt(uint64_t offset, std::vector<uint8_t>& out) {
    in_.clear();
    in_.seekg(std::streamoff(offset));
    return bool(in_.read(reinterpret_cast<char*>(out.data()), std::streamsize(out.size())));
}

}  // namespace mcvr

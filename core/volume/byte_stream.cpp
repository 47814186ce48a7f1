#include "core/volume/byte_stream.h"

#include <fstream>

#include "core/util/error.h"

namespace mcvr {

IstreamByteStream::IstreamByteStream(std::unique_ptr<std::istream> in, int64_t start,
                                     std::string name)
    : in_(std::move(in)), start_(start), name_(std::move(name)) {
    rewind();
}

size_t IstreamByteStream::read(std::span<std::byte> out) {
    if (out.empty() || in_->eof()) return 0;
    in_->read(reinterpret_cast<char*>(out.data()), static_cast<std::streamsize>(out.size()));
    if (in_->bad()) throw VolumeError(name_ + ": read error");
    return static_cast<size_t>(in_->gcount());
}

void IstreamByteStream::rewind() {
    in_->clear();
    in_->seekg(start_);
    if (!*in_)
        throw VolumeError(name_ + ": cannot seek to byte " + std::to_string(start_) +
                          " where the data starts");
}

std::unique_ptr<ByteStream> openFileStream(const std::string& owner, const std::string& file,
                                           int64_t start) {
    auto in = std::make_unique<std::ifstream>(file, std::ios::binary);
    if (!*in) {
        const std::string which = file == owner ? "" : " data file '" + file + "'";
        throw VolumeError(owner + ": cannot open" + which + " for reading");
    }
    return std::make_unique<IstreamByteStream>(std::move(in), start, file);
}

}  // namespace mcvr

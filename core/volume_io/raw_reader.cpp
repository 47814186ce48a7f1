#include "core/volume_io/raw_reader.h"

#include "core/util/error.h"
#include "core/volume_io/stream_volume.h"
#include "core/volume_io/volume_name.h"

namespace mcvr {

DataLayout rawDataLayout(const std::filesystem::path& path, const RawLayout& raw, bool compressed) {
    if (raw.headerBytes < 0)
        throw ArgumentError(path.string() + ": header bytes " + std::to_string(raw.headerBytes) +
                            ": expected a byte count of 0 or more");
    DataLayout layout;
    layout.info.dims = raw.dims;
    layout.info.spacing = raw.spacing;
    layout.info.type = raw.type;
    layout.info.path = path.string();
    layout.info.name = volumeName(path);
    checkGeometry(layout.info);
    layout.encoding = compressed ? DataEncoding::Deflate : DataEncoding::Raw;
    layout.bigEndian = raw.bigEndian;
    layout.describedBy = "the layout from --dims and --type";
    DataSegment segment;
    segment.file = path;
    segment.fileSkip = compressed ? 0 : raw.headerBytes;
    segment.decodedSkip = compressed ? raw.headerBytes : 0;
    segment.bytes = layout.info.voxelCount() * scalarBytes(raw.type);
    layout.segments = {segment};
    return layout;
}

std::unique_ptr<SlabSource> openRaw(const std::filesystem::path& path, const RawLayout& raw,
                                    NegativeSamples negatives) {
    const std::string ext = volumeExtension(path);
    const bool compressed = ext.size() >= 3 && ext.compare(ext.size() - 3, 3, ".gz") == 0;
    return std::make_unique<StreamVolume>(rawDataLayout(path, raw, compressed), negatives);
}

}  // namespace mcvr

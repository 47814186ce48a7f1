#pragma once
// Set-coded chunk payloads (format version 2; layout in cloud_format.h).
// Within a chunk the order of the samples carries no information, so a
// chunk is stored as a set: its cells sorted along the Morton curve, the
// gaps between consecutive codes Rice-coded, the attributes in the same
// order. Sorting drops about log2(n!) / n bits per sample of ordering, and
// the cells hold no more precision than the images need.

#include <cstdint>
#include <span>
#include <vector>

#include "core/cloud/chunk_codec.h"
#include "core/cloud/cloud_format.h"
#include "core/cloud/gap_coder.h"
#include "core/cloud/position_grid.h"
#include "core/sampling/counter_rng.h"

namespace mcvr {

/// Makes `header` set-coded at `precision` voxels: chunk coding, precision,
/// format version 2 and, for unorm16 positions, the frame cellFrame(frame).
/// Checks nothing; chunkLayoutProblem(header) says whether it can be used.
void useSetCoding(CloudHeader& header, double precision);

/// The jitter of set-coded samples: for the sample at slot g of a chunk's
/// curve order (the chunk's first sample index plus its rank), the 32 bits
/// [32 (g mod 2), 32 (g mod 2) + 32) of CounterRng(seed ^ kCellJitterKey)
/// .bits(g / 2, 0); PositionGrid::place uses the low 24. One hash serves
/// two samples.
class CellJitter {
  public:
    explicit CellJitter(uint64_t seed);
    uint32_t at(uint64_t g) const { return uint32_t(rng_.bits(g >> 1, 0) >> (32 * (g & 1))); }
    /// The jitter of slots [first, first + n) into out[0, n): with
    /// AVX-512, eight hashes at a time, the same bits as at().
    void fill(uint64_t first, int n, uint32_t* out) const;
    /// The same without vector instructions.
    void fillScalar(uint64_t first, int n, uint32_t* out) const;

  private:
    CounterRng rng_;
    // rng_.counter(0, 0): the vector path steps the counters itself (a test
    // holds it to at()).
    uint64_t counter0_;
};

/// Bounds on the payload of a set-coded chunk of `count` samples: the
/// attributes and the stream length alone, and every gap escaped.
size_t minSetPayloadBytes(const CloudHeader& header, uint32_t count);
size_t maxSetPayloadBytes(const CloudHeader& header, uint32_t count);

/// The bytes a sample of `header`'s full chunks would take were its density
/// uniform over the volume's support: gaps all equal to the cells of the
/// support over the chunk's samples, Rice-coded in at most two bits more
/// than their logarithm. A denser density takes fewer (the engine's 16M
/// cloud: 1.64 against 1.88), so this serves to compare the bytes of two
/// densities of one volume, never as a file's size.
double uniformSetBytesPerSample(const CloudHeader& header);

/// Appends the payload of samples [first, first + count) of `cloud`.
void encodeSetPayload(const CloudHeader& header, const PositionGrid& grid, const PointCloud& cloud,
                      uint64_t first, uint32_t count, std::vector<uint8_t>& out);

/// Where the decoding of a set-coded position stream stands.
struct SetDecodeState {
    GapReader reader;
    CellJitter jitter;
    uint64_t slot;      ///< jitter slot of the next sample
    uint64_t code = 0;  ///< the last code decoded
    bool bad = false;   ///< some code wrapped or fell outside the grid
};

/// The loops that decode set-coded unorm16 positions, fastest first; each
/// gives the positions of the others, bit for bit. Where the processor
/// cannot run a form, the next one it can runs instead.
enum class SetDecodeForm {
    Fastest,
    Avx512Vbmi,  ///< AVX-512 with VBMI: cells by byte-permute tables
    Avx512,      ///< AVX-512 F, BW, VL: cells by magic-bit compaction
    Pext,        ///< BMI2's parallel bit extract, one sample at a time
    Portable,    ///< table look-ups, one sample at a time
};

/// Decodes the positions of one set-coded payload in curve order, a batch
/// at a time, so that a renderer can project them while they are still in
/// the first-level cache instead of storing the whole chunk first. The
/// positions are the ones decodeSetPayload gives, in the same order.
class SetPositionReader {
  public:
    /// Checks the payload's lengths; throws CloudError without naming the
    /// chunk. `grid` and `payload` must outlive the reader.
    SetPositionReader(const CloudHeader& header, const PositionGrid& grid,
                      std::span<const uint8_t> payload, uint32_t count, uint64_t chunkIndex);

    /// Decodes the next positions into out (3 values a sample): all that
    /// are left when at most n are, otherwise the largest multiple of
    /// kGapBlock up to n (n >= kGapBlock). Returns how many; 0 at the end.
    /// The storage type is the header's position encoding.
    uint32_t read(uint16_t* out, uint32_t n);
    uint32_t read(float* out, uint32_t n);

    /// After the last read: throws CloudError when not every sample was
    /// read, a position fell outside the grid, or the stream does not end
    /// where its length says.
    void finish() const;

    /// The attribute bytes of the payload, in header order.
    std::span<const uint8_t> attributes() const { return attributes_; }

    /// Decodes unorm16 positions with `form` or the next form the processor
    /// can run (tests hold the forms to each other).
    void useForm(SetDecodeForm form) { form_ = form; }

  private:
    static std::span<const uint8_t> streamOf(const CloudHeader& header,
                                             std::span<const uint8_t> payload, uint32_t count);
    template <typename Stored>
    uint32_t readAny(Stored* out, uint32_t n);

    const PositionGrid& grid_;
    uint32_t count_;
    uint32_t read_ = 0;
    size_t streamBytes_ = 0;
    SetDecodeState state_;
    std::span<const uint8_t> attributes_;
    SetDecodeForm form_ = SetDecodeForm::Fastest;
};

/// Decodes the payload of chunk `chunkIndex`, `count` samples, into `out`
/// (in curve order, storage reused). Throws CloudError, without naming the
/// chunk, when the payload is not one encodeSetPayload writes.
void decodeSetPayload(const CloudHeader& header, const PositionGrid& grid,
                      std::span<const uint8_t> payload, uint32_t count, uint64_t chunkIndex,
                      DecodedChunk& out);

/// Moves every sample of a set-coded cloud to where its chunk decodes it:
/// its cell, at the jitter of its rank in the chunk's curve order. The
/// samples keep their places in the cloud, so its order is untouched; its
/// chunks are then stored without loss. Throws CloudError for a header
/// that is not set-coded or whose precision cannot be used.
void snapToCells(PointCloud& cloud);

}  // namespace mcvr

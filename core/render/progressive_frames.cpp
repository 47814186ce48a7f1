#include "core/render/progressive_frames.h"

#include <cstdio>

#include "core/render/image_io.h"
#include "core/render/image_quantization.h"
#include "core/util/error.h"

namespace mcvr {

ProgressiveFrames::ProgressiveFrames(const std::filesystem::path& dir, double brightness,
                                     uint64_t firstFrame)
    : dir_(dir), brightness_(brightness), next_(std::max<uint64_t>(1, firstFrame)) {
    std::filesystem::create_directories(dir_);
    csv_.open(dir_ / "frames.csv", std::ios::trunc);
    if (!csv_) throw Error((dir_ / "frames.csv").string() + ": cannot create the frame list");
    csv_ << "frame,samples,estimated_rms_gray,file\n";
}

bool ProgressiveFrames::offer(const Accumulator& acc) {
    if (acc.total() < next_) return false;
    write(acc);
    return true;
}

double ProgressiveFrames::write(const Accumulator& acc) {
    return writeFrame(acc.total(), quantize(acc, brightness_), acc.size(), 1,
                      estimatedRmsGray(acc, brightness_));
}

double ProgressiveFrames::write(const WeightedAccumulator& acc) {
    return writeFrame(acc.total(), quantize(acc, brightness_), acc.size(), acc.channels(),
                      estimatedRmsGray(acc, brightness_));
}

bool ProgressiveFrames::offer(const Film& film) {
    if (film.samples() < next_) return false;
    write(film);
    return true;
}

double ProgressiveFrames::write(const Film& film) {
    return writeFrame(film.samples(), film.pixels(), film.size(), film.channels(),
                      film.estimatedRmsGray());
}

double ProgressiveFrames::writeFrame(uint64_t samples, const std::vector<uint8_t>& pixels,
                                     ImageSize size, int channels, double rms) {
    char name[64];
    std::snprintf(name, sizeof name, "frame_%02d_%llu.png", frame_, (unsigned long long)samples);
    writeImage8((dir_ / name).string(), pixels, size, channels);
    csv_ << frame_ << ',' << samples << ',' << rms << ',' << name << '\n' << std::flush;
    ++frame_;
    while (next_ <= samples) next_ *= 2;
    return rms;
}

}  // namespace mcvr

#include "core/image/progressive_frames.h"

#include <cstdio>

#include "core/image/image_io.h"
#include "core/util/error.h"

namespace mcvr {

ProgressiveFrames::ProgressiveFrames(const std::filesystem::path& dir, uint64_t firstFrame)
    : dir_(dir), next_(std::max<uint64_t>(1, firstFrame)) {
    std::filesystem::create_directories(dir_);
    csv_.open(dir_ / "frames.csv", std::ios::trunc);
    if (!csv_) throw Error((dir_ / "frames.csv").string() + ": cannot create the frame list");
    csv_ << "frame,samples,estimated_rms_gray,file\n";
}

double ProgressiveFrames::write(const Film& film) {
    return record(film.samples(), film.estimatedRmsGray(),
                  [&](const std::string& path) { film.writePixels(path); });
}

double ProgressiveFrames::write(const ResidualFilm& film) {
    return record(film.samples(), film.estimatedRmsGray(),
                  [&](const std::string& path) { writeImage8(path, film.pixels(), film.size()); });
}

double ProgressiveFrames::record(uint64_t samples, double rms,
                                 const std::function<void(const std::string&)>& writePng) {
    char name[64];
    std::snprintf(name, sizeof name, "frame_%02d_%llu.png", frame_, (unsigned long long)samples);
    writePng((dir_ / name).string());
    csv_ << frame_ << ',' << samples << ',' << rms << ',' << name << '\n' << std::flush;
    ++frame_;
    while (next_ <= samples) next_ *= 2;
    return rms;
}

}  // namespace mcvr

#include "eval/plastimatch_peer.h"

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "core/util/error.h"

namespace mcvr {

namespace {

/// Source-to-isocentre and source-to-detector distances (mm): far enough that
/// the beam is parallel to 1e-4 over a volume some hundred millimetres deep.
constexpr double kSourceAxis = 1.0e6, kSourceImage = 1.5e6;

std::string quoted(const std::string& s) {
    std::string q = "'";
    for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
}

std::string vector3(const glm::dvec3& v) {
    std::ostringstream out;
    out.precision(17);
    out << v.x << ' ' << v.y << ' ' << v.z;
    return out.str();
}

}  // namespace

bool PlastimatchPeer::available() {
    return std::system("command -v plastimatch >/dev/null 2>&1") == 0;
}

bool plastimatchMapsHu(const DensityMapping& m) {
    return m.transfer == DensityTransfer::Hounsfield && m.muWater == kMuWater &&
           m.huFloor == kHuFloor;
}

PlastimatchPeer::PlastimatchPeer(const InMemoryVolume& volume, std::filesystem::path workDir,
                                 const InMemoryVolume* hounsfield)
    : dir_(std::move(workDir)), volumePath_(dir_ / "volume.mha"), convertsHu_(hounsfield) {
    std::filesystem::create_directories(dir_);
    const VolumeInfo& info = volume.info();
    const glm::dvec3 first = info.indexToWorld(glm::dvec3(0.0));
    std::ofstream out(volumePath_, std::ios::binary);
    out.precision(17);
    out << "ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = False\n"
        << "Offset = " << vector3(first) << "\nElementSpacing = " << vector3(info.spacing)
        << "\nDimSize = " << info.dims[0] << ' ' << info.dims[1] << ' ' << info.dims[2]
        << "\nElementType = MET_FLOAT\nElementDataFile = LOCAL\n";
    const auto written = hounsfield ? hounsfield->samples() : volume.samples();
    out.write(reinterpret_cast<const char*>(written.data()),
              std::streamsize(written.size() * sizeof(float)));
    if (!out) throw Error("cannot write " + volumePath_.string() + " for plastimatch");
    for (float f : volume.samples()) mass_ += f;
    mass_ *= info.spacing.x * info.spacing.y * info.spacing.z;
}

// The volume goes; so do plastimatch's files and the folder, unless a run
// failed, whose log an error message names.
PlastimatchPeer::~PlastimatchPeer() {
    std::error_code ignored;
    std::filesystem::remove(volumePath_, ignored);
    if (failed_) return;
    for (const char* name : {"drr_0000.raw", "drr_0000.txt", "plastimatch.log"})
        std::filesystem::remove(dir_ / name, ignored);
    std::filesystem::remove(dir_, ignored);  // only if empty
}

std::vector<double> PlastimatchPeer::render(const Camera& camera,
                                            const std::string& algorithm) const {
    if (camera.perspective())
        throw ArgumentError("the plastimatch peer is set up for parallel projections only");
    const ImageSize size = camera.size();
    const double p = camera.pixelSize(), magnification = kSourceImage / kSourceAxis;
    const std::filesystem::path prefix = dir_ / "drr_";
    const std::filesystem::path log = dir_ / "plastimatch.log";
    std::ostringstream cmd;
    cmd.precision(17);
    cmd << "plastimatch drr -i " << quoted(algorithm) << " -t raw -P "
        << (convertsHu_ ? "preprocess" : "none") << " -r "
        << quoted(std::to_string(size.height) + " " + std::to_string(size.width)) << " --sad "
        << kSourceAxis << " --sid " << kSourceImage << " -z '" << size.height * p * magnification
        << ' ' << size.width * p * magnification << "'"
        << " --nrm " << quoted(vector3(-camera.forward())) << " --vup "
        << quoted(vector3(camera.up())) << " -O " << quoted(prefix.string()) << ' '
        << quoted(volumePath_.string()) << " >" << quoted(log.string()) << " 2>&1";
    const std::filesystem::path image = dir_ / "drr_0000.raw";
    std::filesystem::remove(image);
    if (std::system(cmd.str().c_str()) != 0) {
        failed_ = true;
        throw Error("plastimatch drr failed; see " + log.string());
    }
    std::vector<float> raw(size_t(size.pixels()));
    std::ifstream in(image, std::ios::binary);
    in.read(reinterpret_cast<char*>(raw.data()), std::streamsize(raw.size() * sizeof(float)));
    if (!in) {
        failed_ = true;
        throw Error("plastimatch wrote no complete image at " + image.string());
    }
    std::vector<double> intensity(raw.size());
    const double scale = 10.0 * p * p / mass_;
    for (int v = 0; v < size.height; ++v)
        for (int u = 0; u < size.width; ++u)
            intensity[size_t(v) * size_t(size.width) + size_t(u)] =
                raw[size_t(v) * size_t(size.width) + size_t(size.width - 1 - u)] * scale;
    return intensity;
}

}  // namespace mcvr

// Preprocessing reads a volume slab by slab: a 512 MiB volume on disk is
// sampled with a peak resident memory far below its size (the process's
// own ru_maxrss; ctest runs each test in a process of its own).

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <vector>

#include "core/sampling/preprocess.h"
#include "core/util/resource_usage.h"
#include "core/volume_io/open_volume.h"

namespace mcvr {
namespace {

// A 1024 x 1024 x 512 uint8 volume: nested shells, written slice by slice.
std::filesystem::path writeLargeVolume() {
    const auto path = std::filesystem::temp_directory_path() /
                      ("mcvr-large-" + std::to_string(::getpid()) + ".raw");
    std::ofstream out(path, std::ios::binary);
    const int n = 1024, nz = 512;
    std::vector<uint8_t> slice(size_t(n) * n);
    for (int z = 0; z < nz; ++z) {
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x) {
                const int dx = x - 512, dy = y - 512, dz = 2 * (z - 256);
                const int r = int(std::sqrt(double(dx * dx + dy * dy + dz * dz)));
                slice[size_t(y) * n + size_t(x)] = r < 500 ? uint8_t((r / 40) % 2 ? 200 : 20) : 0;
            }
        out.write(reinterpret_cast<const char*>(slice.data()), std::streamsize(slice.size()));
    }
    return path;
}

TEST(LargeVolume, PreprocessingMemoryStaysFarBelowTheVolumeSize) {
#if defined(__SANITIZE_ADDRESS__)
    // AddressSanitizer's shadow memory and freed-memory quarantine are part of
    // the resident set: the bound would measure the sanitizer, not the code.
    GTEST_SKIP() << "resident memory is not the program's own under AddressSanitizer";
#endif
    const auto path = writeLargeVolume();
    struct Remove {
        std::filesystem::path p;
        ~Remove() { std::filesystem::remove(p); }
    } cleanup{path};
    VolumeOpenOptions open;
    open.raw = RawLayout{{1024, 1024, 512}, ScalarType::UInt8, {1, 1, 1}, false, 0};
    const double before = peakResidentMiB();
    for (SamplingMethod m : {SamplingMethod::MonteCarlo, SamplingMethod::QuasiMonteCarlo}) {
        auto volume = openVolume(path, open);
        PreprocessOptions o;
        o.method = m;
        o.samples = uint64_t(1) << 22;
        o.slabBytes = size_t(64) << 20;
        const PointCloud cloud = preprocess(*volume, o);
        ASSERT_EQ(cloud.size(), roundedSampleCount(m, o.samples));
    }
    const double peak = peakResidentMiB(), volumeMiB = 512.0;
    std::printf("volume %.0f MiB, peak RSS %.0f MiB (%.0f MiB before preprocessing)\n", volumeMiB,
                peak, before);
    // The cloud is 24 MiB, the sort index 16 MiB, a slab and its tables 64 MiB.
    EXPECT_LT(peak, volumeMiB / 3) << "preprocessing held too much of the volume at once";
}

}  // namespace
}  // namespace mcvr

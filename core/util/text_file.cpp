#include "core/util/text_file.h"

#include <fstream>
#include <random>
#include <string>

#include "core/util/error.h"
#include "core/util/interrupt_cleanup.h"

namespace mcvr {
namespace fs = std::filesystem;

fs::path temporaryBeside(const fs::path& path) {
    static thread_local std::mt19937_64 rng{std::random_device{}()};
    // Appending piece by piece: GCC 12 warns (-Wrestrict, falsely) on "." + string&&.
    std::string name(1, '.');
    name.append(path.stem().string());
    name.append(".tmp");
    name.append(std::to_string(rng() % 1000000000000ull));
    name.append(path.extension().string());
    return path.parent_path() / name;
}

void writeTextFile(const fs::path& path, std::string_view text) {
    const fs::path temp = temporaryBeside(path);
    const InterruptCleanup cleanup(temp);
    {
        std::ofstream out(temp, std::ios::binary | std::ios::trunc);
        out.write(text.data(), std::streamsize(text.size()));
        if (!out.flush()) {
            std::error_code ignored;
            fs::remove(temp, ignored);
            throw Error(path.string() +
                        ": cannot write the file (does the folder exist and is it writable?)");
        }
    }
    std::error_code ec;
    fs::rename(temp, path, ec);
    if (ec) {
        std::error_code ignored;
        fs::remove(temp, ignored);
        throw Error(path.string() + ": cannot move the finished file into place: " + ec.message());
    }
}

}  // namespace mcvr

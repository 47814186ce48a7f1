#include "server/catalogue/file_stamp.h"

#include <sys/stat.h>

namespace mcvr::server {

std::string FileStamp::text() const {
    return std::to_string(size) + ":" + std::to_string(mtimeNs);
}

std::optional<FileStamp> stampOf(const std::filesystem::path& path) {
    struct stat st {};
    // A folder is stamped too: a DICOM series is one.
    if (::stat(path.c_str(), &st) != 0 || !(S_ISREG(st.st_mode) || S_ISDIR(st.st_mode)))
        return std::nullopt;
    return FileStamp{uint64_t(st.st_size),
                     int64_t(st.st_mtim.tv_sec) * 1000000000 + int64_t(st.st_mtim.tv_nsec)};
}

std::optional<std::string> stampsOf(const std::vector<std::filesystem::path>& files,
                                    uint64_t* bytes) {
    std::string joined;
    uint64_t total = 0;
    for (const auto& f : files) {
        const auto s = stampOf(f);
        if (!s) return std::nullopt;
        joined += s->text() + ";";
        total += s->size;
    }
    if (bytes) *bytes = total;
    return joined;
}

}  // namespace mcvr::server

#include "core/util/split_text.h"

namespace mcvr {

std::vector<std::string> splitText(std::string_view text, std::string_view separators) {
    std::vector<std::string> parts;
    for (size_t start = 0;;) {
        const size_t end = text.find_first_of(separators, start);
        parts.emplace_back(text.substr(start, end - start));
        if (end == std::string_view::npos) return parts;
        start = end + 1;
    }
}

}  // namespace mcvr

#include "core/util/parse.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>

#include "core/util/error.h"

namespace mcvr {
namespace {

[[noreturn]] void fail(std::string_view option, std::string_view text, std::string_view expected) {
    throw ArgumentError(std::string(option) + ": '" + std::string(text) + "' is not " +
                        std::string(expected));
}

bool parseDouble(const std::string& s, double& out) {
    if (s.empty()) return false;
    char* end = nullptr;
    errno = 0;
    out = std::strtod(s.c_str(), &end);
    return errno == 0 && end == s.c_str() + s.size() && std::isfinite(out);
}

}  // namespace

uint64_t parseCount(std::string_view text, std::string_view option) {
    constexpr std::string_view expected = "a positive count (for example 1000000, 512K, 16M, 1G)";
    if (text.empty()) fail(option, text, expected);
    uint64_t scale = 1;
    std::string digits(text);
    switch (digits.back()) {
        case 'K': case 'k': scale = uint64_t(1) << 10; break;
        case 'M': case 'm': scale = uint64_t(1) << 20; break;
        case 'G': case 'g': scale = uint64_t(1) << 30; break;
        default: break;
    }
    if (scale != 1) digits.pop_back();
    if (digits.empty() || digits.find_first_not_of("0123456789") != std::string::npos)
        fail(option, text, expected);
    errno = 0;
    const unsigned long long value = std::strtoull(digits.c_str(), nullptr, 10);
    if (errno != 0 || value == 0 || value > std::numeric_limits<uint64_t>::max() / scale)
        fail(option, text, expected);
    return uint64_t(value) * scale;
}

double parseNumber(std::string_view text, std::string_view option) {
    const std::string s(text);
    double value = 0.0;
    if (const auto slash = s.find('/'); slash != std::string::npos) {
        double num = 0.0, den = 0.0;
        if (parseDouble(s.substr(0, slash), num) && parseDouble(s.substr(slash + 1), den) &&
            den != 0.0)
            return num / den;
        fail(option, text, "a number or a fraction such as 1/16");
    }
    if (!parseDouble(s, value)) fail(option, text, "a number or a fraction such as 1/16");
    return value;
}

int64_t parseInteger(std::string_view text, std::string_view option, int64_t lo, int64_t hi) {
    const std::string s(text);
    char* end = nullptr;
    errno = 0;
    const long long v = std::strtoll(s.c_str(), &end, 10);
    if (s.empty() || errno != 0 || end != s.c_str() + s.size() || v < lo || v > hi)
        fail(option, text,
             "an integer from " + std::to_string(lo) + " to " + std::to_string(hi));
    return v;
}

std::string formatCount(uint64_t count) {
    const char* suffix[] = {"", "K", "M", "G"};
    int s = 0;
    while (s < 3 && count >= 1024 && count % 1024 == 0) {
        count /= 1024;
        ++s;
    }
    return std::to_string(count) + suffix[s];
}

std::string formatNumber(double value) {
    char text[32];
    std::snprintf(text, sizeof text, "%.10g", value);
    return text;
}

}  // namespace mcvr

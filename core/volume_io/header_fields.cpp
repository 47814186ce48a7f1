#include "core/volume_io/header_fields.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <optional>

#include "core/util/error.h"

namespace mcvr::header {
namespace {

bool isSpace(char c) {
    return std::isspace(static_cast<unsigned char>(c)) != 0;
}

[[noreturn]] void badValue(const std::string& file, const std::string& field,
                           const std::string& text, const std::string& expected) {
    throw VolumeError(file + ": field '" + field + "' is '" + quote(text) + "', expected " +
                      expected);
}

// from_chars accepts no leading '+', which some writers emit.
std::string_view withoutPlus(std::string_view s) {
    return (s.size() > 1 && s[0] == '+') ? s.substr(1) : s;
}

// printf's %d with an optional width and zero padding. The magnitude is
// taken in unsigned arithmetic, where INT64_MIN has one too.
std::string formatIndex(int64_t i, size_t width, bool zeroPad) {
    const std::string sign = i < 0 ? "-" : "";
    const uint64_t magnitude = i < 0 ? 0 - static_cast<uint64_t>(i) : static_cast<uint64_t>(i);
    std::string digits = std::to_string(magnitude);
    if (zeroPad && sign.size() + digits.size() < width)
        digits.insert(0, width - sign.size() - digits.size(), '0');
    std::string text = sign + digits;
    if (text.size() < width) text.insert(0, width - text.size(), ' ');
    return text;
}

// The steps from the first index of a pattern range to its last (one less
// than its indices), counted in unsigned arithmetic, in which no range of
// int64 overflows; none when the step does not lead from first to last.
std::optional<uint64_t> patternSteps(int64_t first, int64_t last, int64_t step) {
    if (step == 0 || (step > 0 ? last < first : last > first)) return std::nullopt;
    const uint64_t span = step > 0 ? static_cast<uint64_t>(last) - static_cast<uint64_t>(first)
                                   : static_cast<uint64_t>(first) - static_cast<uint64_t>(last);
    const uint64_t stride =
        step > 0 ? static_cast<uint64_t>(step) : 0 - static_cast<uint64_t>(step);
    return span / stride;
}

}  // namespace

std::string trim(std::string_view s) {
    size_t b = 0, e = s.size();
    while (b < e && isSpace(s[b])) ++b;
    while (e > b && isSpace(s[e - 1])) --e;
    return std::string(s.substr(b, e - b));
}

std::string lower(std::string_view s) {
    std::string out(s);
    for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return out;
}

std::vector<std::string> words(std::string_view s) {
    std::vector<std::string> out;
    size_t i = 0;
    while (i < s.size()) {
        while (i < s.size() && isSpace(s[i])) ++i;
        size_t j = i;
        while (j < s.size() && !isSpace(s[j])) ++j;
        if (j > i) out.emplace_back(s.substr(i, j - i));
        i = j;
    }
    return out;
}

bool readLine(std::istream& in, std::string& line, const std::string& file) {
    line.clear();
    char c;
    bool any = false;
    while (in.get(c)) {
        any = true;
        if (c == '\n') break;
        if (line.size() >= kMaxLineBytes)
            throw VolumeError(file + ": a header line is longer than " +
                              std::to_string(kMaxLineBytes) +
                              " bytes: this is not a text header, or the data follows without "
                              "the blank line that must end the header");
        line += c;
    }
    if (!line.empty() && line.back() == '\r') line.pop_back();
    return any;
}

int64_t parseInt(const std::string& file, const std::string& field, const std::string& text) {
    const std::string t = trim(text);
    const std::string_view v = withoutPlus(t);
    int64_t value = 0;
    const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), value);
    if (v.empty() || ec != std::errc() || end != v.data() + v.size())
        badValue(file, field, text, "a whole number");
    return value;
}

double parseDouble(const std::string& file, const std::string& field, const std::string& text) {
    const std::string t = trim(text);
    const std::string_view v = withoutPlus(t);
    double value = 0;
    const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), value);
    if (v.empty() || ec != std::errc() || end != v.data() + v.size())
        badValue(file, field, text, "a number");
    return value;
}

bool parseBool(const std::string& file, const std::string& field, const std::string& text) {
    const std::string v = lower(trim(text));
    if (v == "true" || v == "1" || v == "yes") return true;
    if (v == "false" || v == "0" || v == "no") return false;
    badValue(file, field, text, "True or False");
}

std::vector<int64_t> parseInts(const std::string& file, const std::string& field,
                               const std::string& text, size_t count) {
    const std::vector<std::string> w = words(text);
    if (w.size() != count) badValue(file, field, text, std::to_string(count) + " whole numbers");
    std::vector<int64_t> out;
    for (const std::string& s : w) out.push_back(parseInt(file, field, s));
    return out;
}

std::vector<double> parseDoubles(const std::string& file, const std::string& field,
                                 const std::string& text, size_t count) {
    const std::vector<std::string> w = words(text);
    if (w.size() != count) badValue(file, field, text, std::to_string(count) + " numbers");
    std::vector<double> out;
    for (const std::string& s : w) out.push_back(parseDouble(file, field, s));
    return out;
}

std::string expandPattern(const std::string& file, const std::string& pattern, int64_t i) {
    std::string out;
    int conversions = 0;
    for (size_t p = 0; p < pattern.size(); ++p) {
        if (pattern[p] != '%') {
            out += pattern[p];
            continue;
        }
        if (p + 1 < pattern.size() && pattern[p + 1] == '%') {
            out += '%';
            ++p;
            continue;
        }
        size_t q = p + 1;
        const bool zeroPad = q < pattern.size() && pattern[q] == '0';
        size_t width = 0;
        while (q < pattern.size() && std::isdigit(static_cast<unsigned char>(pattern[q])))
            width = std::min<size_t>(width * 10 + size_t(pattern[q++] - '0'), 64);
        while (q < pattern.size() && pattern[q] == 'l') ++q;
        if (q >= pattern.size() || (pattern[q] != 'd' && pattern[q] != 'i' && pattern[q] != 'u')) {
            conversions = -1;  // an unsupported conversion: refuse the whole pattern
            break;
        }
        out += formatIndex(i, width, zeroPad);
        ++conversions;
        p = q;
    }
    if (conversions != 1)
        throw VolumeError(file + ": data file pattern '" + quote(pattern) +
                          "' must hold exactly one integer conversion such as %d or %03d");
    return out;
}

std::vector<std::string> patternNames(const std::string& file, const std::string& field,
                                      const std::vector<std::string>& w) {
    const int64_t first = parseInt(file, field, w.at(1));
    const int64_t last = parseInt(file, field, w.at(2));
    const int64_t step = parseInt(file, field, w.at(3));
    const std::string range = w[1] + " " + w[2] + " " + w[3];
    const std::optional<uint64_t> steps = patternSteps(first, last, step);
    if (!steps)
        throw VolumeError(file + ": " + field + " pattern range " + range +
                          " does not step from the first index to the last");
    // Each name is about as long as the pattern, which a header line may
    // make 64 KiB long: the cap is on the bytes of the names as well.
    const uint64_t most =
        std::min(uint64_t(kMaxDataFiles), kMaxDataFileNameBytes / (w[0].size() + 20));
    if (*steps >= most)
        throw VolumeError(file + ": " + field + " pattern range " + range + " gives " +
                          (*steps == UINT64_MAX ? "2^64" : std::to_string(*steps + 1)) +
                          " file names, more than the " + std::to_string(most) +
                          " a header may list: check the first index, the last and the step");
    const uint64_t count = *steps + 1;
    std::vector<std::string> names;
    names.reserve(count);
    // Modular steps: every index lies in [first, last], so the sum is exact.
    for (uint64_t k = 0; k < count; ++k)
        names.push_back(expandPattern(
            file, w[0],
            static_cast<int64_t>(static_cast<uint64_t>(first) + k * static_cast<uint64_t>(step))));
    return names;
}

int64_t axisProduct(const std::vector<int64_t>& sizes, size_t from, size_t to) {
    int64_t p = 1;
    for (size_t a = from; a < to; ++a) p *= sizes[a];
    return p;
}

std::filesystem::path besideHeader(const std::filesystem::path& headerPath,
                                   const std::string& name) {
    const std::filesystem::path p(name);
    if (p.is_absolute()) return p;
    return headerPath.parent_path() / p;
}

std::string quote(std::string_view text) {
    std::string out;
    for (char c : text.substr(0, 40)) {
        const auto u = static_cast<unsigned char>(c);
        out += (u >= 0x20 && u < 0x7f) ? c : '?';
    }
    if (text.size() > 40) out += "...";
    return out;
}

}  // namespace mcvr::header

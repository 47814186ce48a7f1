#pragma once
// Text helpers shared by the NRRD and MetaImage header parsers, so that both
// read lines with the same limits and report a malformed value the same way:
// the file, the field, what was found and what was expected.

#include <cstdint>
#include <filesystem>
#include <istream>
#include <string>
#include <string_view>
#include <vector>

namespace mcvr::header {

/// Longest header line accepted: real headers have short lines, and a cap
/// stops a binary file from being read as one endless line.
inline constexpr size_t kMaxLineBytes = size_t(1) << 16;
/// Most data files a header may list.
inline constexpr int64_t kMaxDataFiles = int64_t(1) << 20;
/// Most bytes the names of a numbered file pattern may take in all.
inline constexpr uint64_t kMaxDataFileNameBytes = uint64_t(1) << 26;

std::string trim(std::string_view s);
std::string lower(std::string_view s);
/// Splits at runs of white space.
std::vector<std::string> words(std::string_view s);

/// Reads one line (without its "\n" or "\r\n") into `line`; false at the end
/// of the stream. Throws VolumeError naming `file` past kMaxLineBytes.
bool readLine(std::istream& in, std::string& line, const std::string& file);

/// Parses a whole decimal integer, or throws VolumeError naming the field.
int64_t parseInt(const std::string& file, const std::string& field, const std::string& text);
/// Parses a floating-point number (also "nan", "inf"), or throws VolumeError.
double parseDouble(const std::string& file, const std::string& field, const std::string& text);
/// Parses True/False (also 1/0, yes/no, any case), or throws VolumeError.
bool parseBool(const std::string& file, const std::string& field, const std::string& text);
/// Parses exactly `count` integers separated by white space.
std::vector<int64_t> parseInts(const std::string& file, const std::string& field,
                               const std::string& text, size_t count);
/// Parses exactly `count` numbers separated by white space.
std::vector<double> parseDoubles(const std::string& file, const std::string& field,
                                 const std::string& text, size_t count);

/// Expands a file-name pattern with one printf-style integer conversion
/// ("slice%03d.raw", "%d", "%%" for a percent sign) for index `i`. Throws
/// VolumeError unless the pattern has exactly one %d, %i or %u conversion.
std::string expandPattern(const std::string& file, const std::string& pattern, int64_t i);

/// The names of a numbered file pattern "<pattern> <first> <last> <step>"
/// (words w[0..3]), first to last inclusive. Throws VolumeError naming
/// `field` on a range that does not step from first to last, and on one of
/// more than kMaxDataFiles names or kMaxDataFileNameBytes of them.
std::vector<std::string> patternNames(const std::string& file, const std::string& field,
                                      const std::vector<std::string>& w);

/// Product of sizes[from..to): voxels per file of a volume split over files.
int64_t axisProduct(const std::vector<int64_t>& sizes, size_t from, size_t to);

/// `name` as a path: absolute as given, otherwise relative to the folder
/// that holds the header `headerPath`.
std::filesystem::path besideHeader(const std::filesystem::path& headerPath,
                                   const std::string& name);

/// Up to 40 characters of `text` with control and non-ASCII bytes shown as
/// '?', to quote what was found in a file that may not be text at all.
std::string quote(std::string_view text);

}  // namespace mcvr::header

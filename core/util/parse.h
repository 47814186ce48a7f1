#pragma once
// Parsing of the values people type on command lines and in query strings:
// sample counts with binary suffixes and numbers written as fractions.
// Every parser throws ArgumentError naming the option and the text.

#include <cstdint>
#include <string>
#include <string_view>

namespace mcvr {

/// A count such as "16M", "512K", "1G" or "1000000": the suffixes K, M, G
/// are powers of two (16M = 16,777,216). Zero and negative counts are errors.
uint64_t parseCount(std::string_view text, std::string_view option);

/// A real number written as a decimal ("0.0625", "1e-3") or a fraction
/// ("1/16").
double parseNumber(std::string_view text, std::string_view option);

/// An integer within [lo, hi].
int64_t parseInteger(std::string_view text, std::string_view option, int64_t lo, int64_t hi);

/// A count written back with the largest exact binary suffix ("16M").
std::string formatCount(uint64_t count);

/// A number written back for people: at most 10 significant digits, no
/// trailing zeros ("0.022", "-800", "1e-06").
std::string formatNumber(double value);

}  // namespace mcvr

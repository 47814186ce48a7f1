#pragma once
// Writing metrics in the Prometheus text exposition format (version
// 0.0.4): the HELP and TYPE lines of a metric, its samples, and label
// values escaped as the format asks. Every room's counters are written
// with these, so GET /metrics reads as one document.

#include <cstdint>
#include <initializer_list>
#include <map>
#include <string>
#include <string_view>
#include <utility>

namespace mcvr::server {

/// "# HELP name help" and "# TYPE name type".
void metricHeader(std::string& out, const char* name, const char* type, const char* help);

/// "name value".
template <typename T>
void metricSample(std::string& out, const std::string& name, T value) {
    out += name + " " + std::to_string(value) + "\n";
}

/// A metric of one sample: its HELP and TYPE lines and "name value".
template <typename T>
void metric(std::string& out, const char* name, const char* type, const char* help, T value) {
    metricHeader(out, name, type, help);
    metricSample(out, name, value);
}

/// A label value with backslash, quote and newline escaped.
std::string metricLabel(std::string_view value);

/// A counter with one label, one sample per value seen.
void labelledCounter(std::string& out, const char* name, const char* help, const char* key,
                     const std::map<std::string, uint64_t>& values);

/// A metric with one label, one sample per value in the order given.
void labelledMetric(std::string& out, const char* name, const char* type, const char* help,
                    const char* key,
                    std::initializer_list<std::pair<std::string_view, uint64_t>> values);

/// A float as the format writes it (up to nine significant digits).
std::string metricNumber(double value);

/// Raises `peak` to `value` if it is lower, from any thread.
template <typename Atomic, typename T>
void raiseTo(Atomic& peak, T value) {
    auto seen = peak.load();
    while (value > seen && !peak.compare_exchange_weak(seen, value)) {
    }
}

}  // namespace mcvr::server

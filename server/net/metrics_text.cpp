#include "server/net/metrics_text.h"

#include <cstdio>

namespace mcvr::server {

void metricHeader(std::string& out, const char* name, const char* type, const char* help) {
    out += "# HELP " + std::string(name) + " " + help + "\n";
    out += "# TYPE " + std::string(name) + " " + type + "\n";
}

// Label values are route patterns and reasons the server chose, but are
// escaped anyway as the format asks.
std::string metricLabel(std::string_view value) {
    std::string s;
    for (char c : value) {
        if (c == '\\' || c == '"') s += '\\';
        if (c == '\n') {
            s += "\\n";
            continue;
        }
        s += c;
    }
    return s;
}

namespace {

void labelledSample(std::string& out, const char* name, const char* key, std::string_view value,
                    uint64_t n) {
    metricSample(out, std::string(name) + "{" + key + "=\"" + metricLabel(value) + "\"}", n);
}

}  // namespace

void labelledCounter(std::string& out, const char* name, const char* help, const char* key,
                     const std::map<std::string, uint64_t>& values) {
    metricHeader(out, name, "counter", help);
    for (const auto& [value, n] : values) labelledSample(out, name, key, value, n);
}

void labelledMetric(std::string& out, const char* name, const char* type, const char* help,
                    const char* key,
                    std::initializer_list<std::pair<std::string_view, uint64_t>> values) {
    metricHeader(out, name, type, help);
    for (const auto& [value, n] : values) labelledSample(out, name, key, value, n);
}

std::string metricNumber(double v) {
    char text[32];
    std::snprintf(text, sizeof text, "%.9g", v);
    return text;
}

}  // namespace mcvr::server

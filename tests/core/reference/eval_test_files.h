#pragma once
// Files of the evaluation commands' tests: a small phantom volume to
// evaluate and a reader for the CSV files they write.

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace mcvr::test {

namespace fs = std::filesystem;

inline std::vector<std::string> splitCsv(const std::string& line) {
    std::vector<std::string> cells;
    std::stringstream in(line);
    for (std::string cell; std::getline(in, cell, ',');) cells.push_back(cell);
    if (!line.empty() && line.back() == ',') cells.emplace_back();
    return cells;
}

struct Csv {
    std::vector<std::string> header;
    std::vector<std::map<std::string, std::string>> rows;
};

inline Csv readCsv(const fs::path& path) {
    std::ifstream in(path);
    Csv csv;
    std::string line;
    std::getline(in, line);
    csv.header = splitCsv(line);
    while (std::getline(in, line)) {
        const auto cells = splitCsv(line);
        std::map<std::string, std::string> row;
        for (size_t i = 0; i < csv.header.size() && i < cells.size(); ++i)
            row[csv.header[i]] = cells[i];
        csv.rows.push_back(row);
    }
    return csv;
}

/// A 20 x 16 x 12 uint8 NRRD volume: a bright ellipsoid with a dimmer shell.
inline fs::path writeVolume(const fs::path& dir) {
    const int nx = 20, ny = 16, nz = 12;
    std::vector<uint8_t> v;
    for (int k = 0; k < nz; ++k)
        for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i) {
                const double r = std::hypot((i - 9.5) / 8.0, (j - 7.0) / 6.0, (k - 6.0) / 5.0);
                v.push_back(uint8_t(r < 0.6 ? 200 : r < 1.0 ? 60 : 0));
            }
    std::ofstream(dir / "phantom.raw", std::ios::binary)
        .write(reinterpret_cast<const char*>(v.data()), std::streamsize(v.size()));
    std::ofstream(dir / "phantom.nhdr")
        << "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 20 16 12\nspacings: 1 1.2 0.9\n"
           "endian: little\nencoding: raw\ndata file: phantom.raw\n";
    return dir / "phantom.nhdr";
}

}  // namespace mcvr::test

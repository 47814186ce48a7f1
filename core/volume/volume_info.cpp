#include "core/volume/volume_info.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>

#include "core/util/error.h"

namespace mcvr {

int scalarBytes(ScalarType type) {
    switch (type) {
        case ScalarType::UInt8:
        case ScalarType::Int8: return 1;
        case ScalarType::UInt16:
        case ScalarType::Int16: return 2;
        case ScalarType::UInt32:
        case ScalarType::Int32:
        case ScalarType::Float32: return 4;
        case ScalarType::Float64: return 8;
    }
    return 0;
}

std::string scalarName(ScalarType type) {
    switch (type) {
        case ScalarType::UInt8: return "uint8";
        case ScalarType::Int8: return "int8";
        case ScalarType::UInt16: return "uint16";
        case ScalarType::Int16: return "int16";
        case ScalarType::UInt32: return "uint32";
        case ScalarType::Int32: return "int32";
        case ScalarType::Float32: return "float";
        case ScalarType::Float64: return "double";
    }
    return "unknown";
}

ScalarType parseScalarType(const std::string& name) {
    std::string key;
    for (char c : name) key += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (key.rfind("met_", 0) == 0) key = key.substr(4);
    static const std::map<std::string, ScalarType> names = {
        {"uchar", ScalarType::UInt8},        {"unsigned char", ScalarType::UInt8},
        {"uint8", ScalarType::UInt8},        {"uint8_t", ScalarType::UInt8},
        {"char", ScalarType::Int8},          {"signed char", ScalarType::Int8},
        {"int8", ScalarType::Int8},          {"int8_t", ScalarType::Int8},
        {"ushort", ScalarType::UInt16},      {"unsigned short", ScalarType::UInt16},
        {"unsigned short int", ScalarType::UInt16},
        {"uint16", ScalarType::UInt16},      {"uint16_t", ScalarType::UInt16},
        {"short", ScalarType::Int16},        {"short int", ScalarType::Int16},
        {"signed short", ScalarType::Int16}, {"signed short int", ScalarType::Int16},
        {"int16", ScalarType::Int16},        {"int16_t", ScalarType::Int16},
        {"uint", ScalarType::UInt32},        {"unsigned int", ScalarType::UInt32},
        {"uint32", ScalarType::UInt32},      {"uint32_t", ScalarType::UInt32},
        {"int", ScalarType::Int32},          {"signed int", ScalarType::Int32},
        {"int32", ScalarType::Int32},        {"int32_t", ScalarType::Int32},
        {"float", ScalarType::Float32},      {"float32", ScalarType::Float32},
        {"double", ScalarType::Float64},     {"float64", ScalarType::Float64},
    };
    auto it = names.find(key);
    if (it == names.end())
        throw ArgumentError("unknown sample type '" + name +
                            "': expected one of uint8, int8, uint16, int16, uint32, int32, "
                            "float, double (or their NRRD and MetaImage spellings)");
    return it->second;
}

glm::dvec3 VolumeInfo::extent() const {
    return glm::dvec3(double(dims[0]), double(dims[1]), double(dims[2])) * spacing;
}

double VolumeInfo::boundingRadius() const {
    const glm::dvec3 e = extent();
    return 0.5 * std::sqrt(e.x * e.x + e.y * e.y + e.z * e.z);
}

glm::dvec3 VolumeInfo::indexToWorld(const glm::dvec3& u) const {
    return (u + 0.5) * spacing - 0.5 * extent();
}

}  // namespace mcvr

#pragma once
// The geometry and storage type of a volume: everything a tool needs to know
// about it without reading its samples. World-space rules are those of
// CONVENTIONS.md: sample (i, j, k) sits at ((i + 0.5) s - c) with the box
// centred on the origin.

#include <array>
#include <cstdint>
#include <string>

#include <glm/mat3x3.hpp>
#include <glm/vec3.hpp>

#include "core/volume/density_mapping.h"

namespace mcvr {

/// Storage type of the samples in a file; every reader converts to float.
enum class ScalarType { UInt8, Int8, UInt16, Int16, UInt32, Int32, Float32, Float64 };

/// Bytes per sample of a storage type.
int scalarBytes(ScalarType type);
/// Canonical lower-case name ("uint8", "int16", "float", ...).
std::string scalarName(ScalarType type);
/// Parses NRRD, MetaImage and command-line spellings ("uchar", "MET_USHORT",
/// "uint16", "float", ...). Throws ArgumentError naming the accepted ones.
ScalarType parseScalarType(const std::string& name);

/// Dimensions and spacing of a sampled volume, and how its values became
/// densities.
struct VolumeInfo {
    std::array<int64_t, 3> dims{0, 0, 0};   ///< nx, ny, nz (x fastest in memory)
    glm::dvec3 spacing{1.0, 1.0, 1.0};      ///< millimetres per voxel along x, y, z
    ScalarType type = ScalarType::Float32;  ///< storage type in the file
    std::string name;                       ///< file name without extension
    std::string path;                       ///< where it was read from (for messages)
    /// The file's own rescale (DICOM Rescale Slope and Intercept, NIfTI
    /// scl_slope and scl_inter), which its reader applies: the values a
    /// source gives are slope * stored + intercept, and their hash is of them.
    Rescale rescale;
    /// How the source turns its values into densities (openVolume's
    /// mapping); the identity when the values are the densities.
    DensityMapping density;
    /// The patient's LPS directions of the index axes i, j, k (columns;
    /// patient_axes.h), from the file's orientation; the identity where it
    /// gives none. World positions stay index-aligned (indexToWorld); the
    /// camera turns its view by these axes.
    glm::dmat3 axes{1.0};

    int64_t voxelCount() const { return dims[0] * dims[1] * dims[2]; }
    int64_t sliceVoxels() const { return dims[0] * dims[1]; }
    /// (nx sx, ny sy, nz sz): the box's edge lengths in world units.
    glm::dvec3 extent() const;
    /// Half the box diagonal: the radius R of CONVENTIONS.md at zoom 1.
    double boundingRadius() const;
    /// World position of a point given in voxel-index coordinates, where the
    /// centre of voxel (i, j, k) is (i, j, k).
    glm::dvec3 indexToWorld(const glm::dvec3& u) const;
};

}  // namespace mcvr

#pragma once
// Options that several commands share (the offline commands of mcvr-server
// and mcvr-client view): how to open a volume, how to sample it, and which
// view to render. Declared once so that every command spells and documents
// them the same way.

#include <string>

#include "core/render/camera.h"
#include "core/sampling/preprocess.h"
#include "core/util/arg_parser.h"
#include "core/volume_io/open_volume.h"

namespace mcvr {

/// --dims, --type, --spacing, --big-endian, --header-bytes, --clamp-negative
/// and the density options.
void addVolumeOptions(ArgParser& args);
VolumeOpenOptions volumeOptions(const ArgParser& args);

/// --rescale, --density, --mu-water, --hu-floor, --window, --tf: how a
/// volume's values become densities. `windowOption` names the window
/// option where "window" means something else (the client's display).
void addDensityOptions(ArgParser& args, const std::string& windowOption = "window");
/// The mapping those options give (the identity when none is given).
/// Throws ArgumentError for a bad value or two transfers at once.
DensityMapping densityOptions(const ArgParser& args, const std::string& windowOption = "window");

/// --method, --kernel, --seed: what names a cloud besides its volume and size.
void addMethodOptions(ArgParser& args);
/// Those three, parsed into `options` (the rest is left as it is).
void methodOptions(const ArgParser& args, PreprocessOptions& options);

/// The method options and --float32, --chunk. --samples is declared by
/// each command, whose default and meaning differ.
void addSamplingOptions(ArgParser& args);
PreprocessOptions samplingOptions(const ArgParser& args, uint64_t samples);

/// --size, --azimuth, --elevation, --zoom, --perspective, --distance, --pan.
void addViewOptions(ArgParser& args, const std::string& defaultSize = "512x512",
                    const std::string& defaultAzimuth = "0",
                    const std::string& defaultElevation = "0");
ViewParams viewOptions(const ArgParser& args);
ImageSize sizeOption(const ArgParser& args);

/// --brightness B (a decimal or a fraction such as 1/16).
void addBrightnessOption(ArgParser& args);
double brightnessOption(const ArgParser& args);

/// True when `path` names a point cloud (.mcpc) rather than a volume.
bool isCloudPath(const std::string& path);

/// A sampling request rounded for its method, with a note when rounding
/// changed it ("QMC clouds have 2^m - 1 samples: 16777216 becomes ...").
uint64_t roundedWithNote(SamplingMethod method, uint64_t requested);

}  // namespace mcvr

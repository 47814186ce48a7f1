#pragma once
// What the process has used so far, for the figures commands and tests
// report (peak memory of preprocessing, for one).

namespace mcvr {

/// Peak resident set size of this process so far, in MiB (ru_maxrss).
double peakResidentMiB();

}  // namespace mcvr

#include "core/util/resource_usage.h"

#include <sys/resource.h>

namespace mcvr {

double peakResidentMiB() {
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    return double(usage.ru_maxrss) / 1024.0;  // Linux reports KiB
}

}  // namespace mcvr

#include "core/util/cpu_features.h"

namespace mcvr {

bool hasAvx512() {
    static const bool has = __builtin_cpu_supports("avx512f") &&
                            __builtin_cpu_supports("avx512bw") &&
                            __builtin_cpu_supports("avx512vl");
    return has;
}

}  // namespace mcvr

#include "core/util/cpu_features.h"

namespace mcvr {

bool hasAvx512() {
    static const bool has = __builtin_cpu_supports("avx512f") &&
                            __builtin_cpu_supports("avx512bw") &&
                            __builtin_cpu_supports("avx512vl");
    return has;
}

bool hasAvx512Dq() {
    static const bool has = hasAvx512() && __builtin_cpu_supports("avx512dq");
    return has;
}

bool hasAvx512Vbmi2() {
    static const bool has = hasAvx512Dq() && __builtin_cpu_supports("avx512vbmi") &&
                            __builtin_cpu_supports("avx512vbmi2");
    return has;
}

}  // namespace mcvr

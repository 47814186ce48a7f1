#include "core/util/cpu_features.h"

#include <cpuid.h>

#include <cstdint>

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

bool canTellUpperVectorState() {
    static const bool can = [] {
        unsigned a = 0, b = 0, c = 0, d = 0;
        if (!__get_cpuid(1, &a, &b, &c, &d) || !(c & bit_OSXSAVE)) return false;
        if (__get_cpuid_max(0, nullptr) < 0xD) return false;
        __cpuid_count(0xD, 1, a, b, c, d);
        return (a & (1u << 2)) != 0;
    }();
    return can;
}

bool upperVectorStateInUse() {
    if (!canTellUpperVectorState()) return false;
    uint32_t lo = 0, hi = 0;
    __asm__ volatile("xgetbv" : "=a"(lo), "=d"(hi) : "c"(1));
    // XINUSE bit 2: the upper halves of YMM 0-15; bit 6: of ZMM 0-15.
    return (lo & ((1u << 2) | (1u << 6))) != 0;
}

}  // namespace mcvr

#pragma once
// What the processor the program runs on can do, for the few loops that
// have a vector form: they are compiled for it apart and chosen at run time,
// so that one build runs everywhere.

namespace mcvr {

/// AVX-512 with the byte, word and 128/256-bit forms (F, BW, VL).
bool hasAvx512();

/// hasAvx512() plus the quadword multiply and conversions (DQ): Skylake-SP,
/// Zen 4 and later. The counter-based random numbers need them.
bool hasAvx512Dq();

/// hasAvx512() plus the quadword multiply (DQ) and the byte permutes and
/// compresses (VBMI, VBMI2): Ice Lake, Zen 4 and later. The bit-stream
/// decoders need them.
bool hasAvx512Vbmi2();

/// Whether the processor can tell if the upper halves of the vector
/// registers are in use (XGETBV with ECX = 1).
bool canTellUpperVectorState();

/// Whether the upper halves of YMM / ZMM 0-15 hold state, as the processor
/// reports it (false when it cannot tell). Code without AVX that runs while
/// they do must carry them along: every vector loop has to leave them
/// clean (vzeroupper), or the scalar loops after it, and the threads
/// started later, which inherit the state, run slower.
bool upperVectorStateInUse();

/// vzeroupper: what every vector loop's entry point runs before it returns to
/// baseline code, whatever the compiler left out (a vector function that
/// ends by jumping to another that takes vectors returns without it).
/// Callable from baseline code, on processors with AVX; it keeps the low
/// 128 bits such code uses.
inline void clearUpperVectorState() {
    __asm__ volatile("vzeroupper");
}

}  // namespace mcvr

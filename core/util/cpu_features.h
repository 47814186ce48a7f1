#pragma once
// What the processor the program runs on can do, for the few loops that
// have a vector form: they are compiled for it apart and chosen at run time,
// so that one build runs everywhere.

namespace mcvr {

/// AVX-512 with the byte, word and 128/256-bit forms (F, BW, VL).
bool hasAvx512();

}  // namespace mcvr

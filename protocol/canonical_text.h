#pragma once
// Numbers in the canonical texts that name clouds and images (cache keys,
// ETags): "%.17g", which reads back as the same double, so distinct values
// give distinct texts and equal values (30 and 30.0) the same one.

#include <string>

namespace mcvr::protocol {

std::string canonicalNumber(double value);

}  // namespace mcvr::protocol

#include "core/sampling/radical_inverse.h"

#include <array>

namespace mcvr {

double radicalInverse(uint64_t k, uint64_t base) {
    const double inv = 1.0 / double(base);
    double scale = inv, value = 0.0;
    while (k > 0) {
        value += double(k % base) * scale;
        k /= base;
        scale *= inv;
    }
    return value;
}

namespace {

// Radical inverses of all D-digit numbers in base B: a block of D digits
// contributes table[block] scaled by B^-D per block already consumed.
template <uint64_t B, int D>
struct DigitTable {
    static constexpr uint64_t kSize = [] {
        uint64_t s = 1;
        for (int i = 0; i < D; ++i) s *= B;
        return s;
    }();
    std::array<double, kSize> values{};

    DigitTable() {
        for (uint64_t i = 0; i < kSize; ++i) values[i] = radicalInverse(i, B);
    }

    double operator()(uint64_t k) const {
        constexpr double blockScale = 1.0 / double(kSize);
        double value = 0.0, scale = 1.0;
        while (k > 0) {
            value += values[k % kSize] * scale;
            k /= kSize;
            scale *= blockScale;
        }
        return value;
    }
};

const DigitTable<3, 8> kBase3;  // 6561 entries
const DigitTable<5, 6> kBase5;  // 15625 entries

}  // namespace

double radicalInverse3(uint64_t k) {
    return kBase3(k);
}
double radicalInverse5(uint64_t k) {
    return kBase5(k);
}
DigitTableView radicalInverse3Table() {
    return {kBase3.values.data(), kBase3.kSize};
}
DigitTableView radicalInverse5Table() {
    return {kBase5.values.data(), kBase5.kSize};
}

}  // namespace mcvr

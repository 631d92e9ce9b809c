#pragma once
// The median, as numpy computes it.

#include <algorithm>
#include <cstddef>
#include <vector>

namespace frustum3d {

/// The median of `values` (the mean of the two middle values for an even count), reordering
/// them; `fallback` when there are none. O(n): a selection, no sort.
template <typename T>
double MedianInPlace(std::vector<T>& values, double fallback = 0.0) {
    const size_t n = values.size();
    if (n == 0) return fallback;
    const auto middle = values.begin() + std::ptrdiff_t(n / 2);
    std::nth_element(values.begin(), middle, values.end());
    const double upper = double(*middle);
    if (n % 2 == 1) return upper;
    // After nth_element the lower half holds the smaller values; its maximum is the other middle.
    const double lower = double(*std::max_element(values.begin(), middle));
    return 0.5 * (lower + upper);
}

}  // namespace frustum3d

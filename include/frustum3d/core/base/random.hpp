#pragma once
// A small seeded generator whose stream is the same with every standard library (the std::
// distributions are implementation-defined), for data that must be byte-identical per seed.

#include <cmath>
#include <cstdint>
#include <numbers>

namespace frustum3d {

/// One SplitMix64 step: a well-mixed 64-bit function of x.
constexpr uint64_t SplitMix64Hash(uint64_t x) {
    x += 0x9E3779B97F4A7C15ull;
    x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
    x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
    return x ^ (x >> 31);
}

/// Uniform integer in [0, n), n > 0, from a 64-bit engine's raw output (e.g. std::mt19937_64),
/// by Lemire's multiply-shift with rejection: the same draws with every standard library, which
/// std::uniform_int_distribution does not promise.
template <class Engine64>
uint64_t UniformBelow(Engine64& engine, uint64_t n) {
    __extension__ using U128 = unsigned __int128;
    U128 product = U128(engine()) * n;
    auto low = uint64_t(product);
    if (low < n) {
        const uint64_t threshold = (0 - n) % n;
        while (low < threshold) {
            product = U128(engine()) * n;
            low = uint64_t(product);
        }
    }
    return uint64_t(product >> 64);
}

/// A SplitMix64 stream with uniform, normal and Bernoulli draws.
class SeededRng {
  public:
    explicit SeededRng(uint64_t seed) : state_(SplitMix64Hash(seed)) {}
    /// A seed for a sub-stream, so that independent parts (scenes, samples) draw independently.
    static uint64_t Derive(uint64_t seed, uint64_t a, uint64_t b = 0) {
        return SplitMix64Hash(SplitMix64Hash(seed ^ SplitMix64Hash(a)) ^
                              (b * 0xD1B54A32D192ED03ull));
    }
    uint64_t Next() { return state_ = SplitMix64Hash(state_); }
    /// Uniform in [lo, hi).
    double Uniform(double lo, double hi) {
        return lo + (hi - lo) * double(Next() >> 11) * 0x1.0p-53;
    }
    /// Uniform integer in [lo, hi].
    int UniformInt(int lo, int hi) {
        return lo + int((Next() >> 33) % uint64_t(int64_t(hi) - lo + 1));
    }
    bool Bernoulli(double p) { return Uniform(0.0, 1.0) < p; }
    /// Standard normal (Box-Muller; the second value is kept for the next call).
    double Normal() {
        if (has_spare_) {
            has_spare_ = false;
            return spare_;
        }
        const double u = 1.0 - Uniform(0.0, 1.0);  // (0, 1]: log is finite
        const double v = Uniform(0.0, 1.0);
        const double r = std::sqrt(-2.0 * std::log(u));
        spare_ = r * std::sin(2.0 * std::numbers::pi * v);
        has_spare_ = true;
        return r * std::cos(2.0 * std::numbers::pi * v);
    }
    double Normal(double mean, double stddev) { return mean + stddev * Normal(); }

  private:
    uint64_t state_;
    double spare_ = 0.0;
    bool has_spare_ = false;
};

}  // namespace frustum3d

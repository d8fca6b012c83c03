// A small, fully specified random number generator, so that the same seed gives the same
// result bit for bit on every platform and standard library (std:: distributions are
// implementation-defined). xoshiro256** (Blackman and Vigna, 2018), seeded by splitmix64.
//
// Threading: an Rng is a value; give each thread its own (e.g. Rng(seed).Fork(stream)).
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <utility>

namespace oe3d {

class Rng {
  public:
    explicit Rng(std::uint64_t seed = 0);

    // Next 64 random bits.
    std::uint64_t Next();
    // Uniform integer in [0, n); n > 0. Unbiased (Lemire's method).
    std::uint64_t Below(std::uint64_t n);
    // Uniform double in [0, 1) with 53 random bits.
    double Uniform();
    // An independent generator for stream `stream` (e.g. fold or run index), deterministic in
    // this generator's seed, not its current position.
    Rng Fork(std::uint64_t stream) const;

    // Fisher-Yates shuffle.
    template <typename T>
    void Shuffle(std::span<T> values) {
        for (std::size_t i = values.size(); i > 1; --i) {
            std::size_t j = static_cast<std::size_t>(Below(i));
            std::swap(values[i - 1], values[j]);
        }
    }

    // The complete state, for saving and restoring a generator exactly.
    std::array<std::uint64_t, 4> State() const { return state_; }
    void SetState(const std::array<std::uint64_t, 4>& state) { state_ = state; }
    std::uint64_t seed() const { return seed_; }

  private:
    std::array<std::uint64_t, 4> state_{};
    std::uint64_t seed_ = 0;
};

}  // namespace oe3d

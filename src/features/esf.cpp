// The Ensemble of Shape Functions (Wohlkinger and Vincze, ROBIO 2011) with PCL 1.13's
// definition (pcl/features/impl/esf.hpp), seeded and without PCL's undefined behaviour;
// docs/features.md ("ESF") lists every difference and why.
#include "oe3d/features/esf.h"

#if defined(__AVX2__)
#include <immintrin.h>
#endif

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "oe3d/core/error.h"
#include "oe3d/core/random.h"

namespace oe3d::features {
namespace {

constexpr int kBins = kEsfBinsPerHistogram;  // 64
constexpr int kMaxSamples = 1000000;
constexpr int kMinGrid = 4;
constexpr int kMaxGrid = 256;
// A view where fewer than one attempt in kAttemptsPerSample gives a usable triangle is
// (nearly) collinear: PCL loops forever there, we stop and say so.
constexpr int kAttemptsPerSample = 64;
// PCL's thresholds, in voxels of the 64^3 grid: triangles with s(s-a)(s-b)(s-c) <= 0.001 are
// redrawn; a line is "in" when at most one of its voxels is empty, "out" when at most 7 are
// occupied; a triangle is "out" when its three lines cross at most 21 occupied voxels and
// "in" when fewer than 4 of their voxels are empty.
constexpr double kMinHeron = 0.001;
constexpr int kLineOutMaxIn = 7;
constexpr int kTriangleOutMaxIn = 21;
constexpr int kTriangleInMaxEmpty = 3;

// The histograms, in PCL's output order (bins [64 h, 64 h + 64) hold histogram h).
enum Histogram : int {
    kA3In,
    kA3Out,
    kA3Mixed,
    kD3In,
    kD3Out,
    kD3Mixed,
    kD2In,
    kD2Out,
    kD2Mixed,
    kD2Ratio,
};
// PCL's final weights (its `weights` array, with the extra 0.5 of D2 in and of the ratio
// folded in); the A3 bins also carry PCL's division of each voxel count by GRIDSIZE_H.
constexpr std::array<double, kEsfHistograms> kWeights = {0.5, 0.5, 0.5, 0.5, 0.5,
                                                         1.0, 0.5, 2.0, 2.0, 1.0};

// kCosEdge[k] = cos((k + 0.5) * pi / 126): the angle acos(c) in [0, pi/2] rounds to bin
// round(acos(c) / (pi / 2) * 63) = the number of k with c <= kCosEdge[k]. Literal values (not
// std::cos at start-up) so that the bins do not depend on the platform's libm.
constexpr std::array<double, kBins - 1> kCosEdge = {
    0.9999222924809749,   0.9993007047883985,   0.9980579158045318,  0.9961946980917455,
    0.9937122098932426,   0.9906119944130527,   0.9868959788567212,  0.9825664732332883,
    0.9776261689193045,   0.9720781369857746,   0.9659258262890683,  0.9591730613269879,
    0.9518240398613224,   0.9438833303083676,   0.9353558688990341,  0.9262469566103088,
    0.9165622558699762,   0.9063077870366499,   0.895489924657301,   0.8841153935046098,
    0.8721912643966053,   0.8597249498011903,   0.8467241992282841,  0.8331970944124489,
    0.8191520442889918,   0.8045977797666684,   0.7895433483002354,  0.7739981082662275,
    0.757971723145453,    0.7414741555158266,   0.7245156608592727,  0.7071067811865476,
    0.6892583384839471,   0.6709814279859702,   0.6522874112781212,  0.6331879092341397,
    0.6136947947920475,   0.5938201855735016,   0.5735764363510462,  0.5529761313679394,
    0.5320320765153366,   0.5107572913716855,   0.48916500110928934, 0.46726862827306215,
    0.4450817844365923,   0.42261826174069944,  0.3998920243197411,  0.37691719962100534,
    0.35370806962258156,  0.33027906195516715,  0.3066447409333343,  0.28281979850182754,
    0.25881904510252074,  0.23465740046771535,  0.21034988434549592, 0.1859116071629145,
    0.16135776063280666,  0.1367036083100733,   0.11196447610330791, 0.08715574274765836,
    0.062292830244852174, 0.037391194276325604, 0.012466314595415145};

// kAngleLut[j] = the number of edges >= (j + 1) / 4096: the bin of a c in cell
// [j / 4096, (j + 1) / 4096) up to the one edge a cell can hold (consecutive edges are at least
// 6e-4 apart, a cell is 2.4e-4 wide).
constexpr int kAngleCells = 4096;
const std::array<std::uint8_t, kAngleCells>& AngleLut() {
    static const std::array<std::uint8_t, kAngleCells> lut = [] {
        std::array<std::uint8_t, kAngleCells> table{};
        for (int j = 0; j < kAngleCells; ++j) {
            const double top = static_cast<double>(j + 1) / kAngleCells;
            int count = 0;
            for (const double edge : kCosEdge) count += edge >= top ? 1 : 0;
            table[std::size_t(j)] = static_cast<std::uint8_t>(count);
        }
        return table;
    }();
    return lut;
}

// The A3 bin of |cos| of an angle (c in [0, 1]): the number of k with c <= kCosEdge[k] (checked
// against counting by bisection on 2e7 values and at every edge; the PCL transcription test
// compares the bins with std::acos).
int AngleBin(double c, const std::array<std::uint8_t, kAngleCells>& lut) {
    const int cell = std::min(static_cast<int>(c * kAngleCells), kAngleCells - 1);
    const int base = lut[std::size_t(cell)];
    return base +
           (base < kBins - 1 && c <= kCosEdge[std::size_t(std::min(base, kBins - 2))] ? 1 : 0);
}

// round(x * 63) for x in [0, 1], half away from zero as PCL's pcl_round.
// (x * 63 + 0.5 truncated: std::round without the library call; they differ only when x * 63
// is within one rounding of a half-integer.)
int UnitBin(double x) { return std::clamp(static_cast<int>(x * (kBins - 1) + 0.5), 0, kBins - 1); }

// The ratio bin of a mixed line, in float as PCL: in / count is often an exact tie
// (1 / 14 * 63 = 4.5), which PCL's float rounding of the ratio decides.
int RatioBin(int in, int count) {
    const float ratio = static_cast<float>(in) / static_cast<float>(count);
    return std::clamp(static_cast<int>(std::round(ratio * static_cast<float>(kBins - 1))), 0,
                      kBins - 1);
}

// The 64^3 occupancy grid: bit (x, y, z) set when a view point's voxel is within one voxel
// (26-neighbourhood) of (x, y, z), PCL's voxelize9. Rows along x, 64 voxels per word.
class Occupancy {
  public:
    explicit Occupancy(int grid)
        : grid_(grid),
          words_((grid + 63) / 64),
          sentinel_(static_cast<std::int32_t>(std::size_t(grid) * grid * words_ * 64)),
          bits_(std::size_t(grid) * grid * words_ + 1, 0) {}  // + the sentinel's empty word

    void Mark(int x, int y, int z) {
        bits_[Row(y, z) + std::size_t(x / 64)] |= std::uint64_t{1} << (x % 64);
    }

    // The box dilation by one voxel in each axis (separable: x, then y, then z).
    void Dilate() {
        const int g = grid_;
        const std::size_t w = words_;
        for (int z = 0; z < g; ++z) {
            for (int y = 0; y < g; ++y) {
                std::uint64_t* row = &bits_[Row(y, z)];
                std::uint64_t carry_in = 0;  // bit 63 of the previous word
                for (std::size_t i = 0; i < w; ++i) {
                    const std::uint64_t word = row[i];
                    const std::uint64_t next = i + 1 < w ? row[i + 1] : 0;
                    row[i] = word | (word << 1) | (word >> 1) | (carry_in >> 63) | (next << 63);
                    carry_in = word;
                }
                if (g % 64 != 0) row[w - 1] &= (std::uint64_t{1} << (g % 64)) - 1;
            }
        }
        std::vector<std::uint64_t> copy = bits_;
        for (int z = 0; z < g; ++z) {
            for (int y = 0; y < g; ++y) {
                for (std::size_t i = 0; i < w; ++i) {
                    std::uint64_t word = copy[Row(y, z) + i];
                    if (y > 0) word |= copy[Row(y - 1, z) + i];
                    if (y + 1 < g) word |= copy[Row(y + 1, z) + i];
                    bits_[Row(y, z) + i] = word;
                }
            }
        }
        copy = bits_;
        for (int z = 0; z < g; ++z) {
            for (int y = 0; y < g; ++y) {
                for (std::size_t i = 0; i < w; ++i) {
                    std::uint64_t word = copy[Row(y, z) + i];
                    if (z > 0) word |= copy[Row(y, z - 1) + i];
                    if (z + 1 < g) word |= copy[Row(y, z + 1) + i];
                    bits_[Row(y, z) + i] = word;
                }
            }
        }
    }

    // The voxels of PCL's lci line walk from voxel a to voxel b: a 3D Bresenham walk along the
    // major axis that visits max(L, 1) voxels, L the major-axis extent, from a up to but NOT
    // including b (PCL's loop stops one voxel early). Returns the occupied and visited counts.
    struct Line {
        int in;
        int count;
    };
    Line Walk(const std::uint8_t* a, const std::uint8_t* b) const {
        std::array<int, 3> delta{}, extent{};
        for (int d = 0; d < 3; ++d) {
            delta[d] = b[d] - a[d];
            extent[d] = std::abs(delta[d]);
        }
        // PCL's choice of major axis: x when it is at least both others, else y when it is at
        // least both others, else z.
        int major = 2;
        if (extent[0] >= extent[1] && extent[0] >= extent[2]) {
            major = 0;
        } else if (extent[1] >= extent[0] && extent[1] >= extent[2]) {
            major = 1;
        }
        const int minor1 = major == 0 ? 1 : 0;
        const int minor2 = major == 2 ? 1 : 2;
        // Bit index = (z * grid + y) * 64 * words + x; a step along axis d adds stride[d].
        const std::int64_t row_bits = std::int64_t(words_) * 64;
        const std::array<std::int64_t, 3> stride = {1, row_bits, row_bits * grid_};
        auto step = [&](int d) { return delta[d] < 0 ? -stride[d] : stride[d]; };
        const std::int64_t step_major = step(major);
        const std::int64_t step1 = step(minor1);
        const std::int64_t step2 = step(minor2);
        const int l = extent[major];
        const std::int64_t start = a[0] + a[1] * stride[1] + a[2] * stride[2];
        if (l == 0) return {Occupied(start), 1};
        // PCL's Bresenham error terms, solved: at voxel i (0 .. l-1) the walk has taken
        // s = floor((2 m i + l - 1) / (2 l)) steps along a minor axis of extent m. The float
        // division is exact here (numerator and denominator are integers below 2^18, and a
        // non-integer quotient is at least 1 / (2 l) away from the next integer), and the loop
        // has no carried dependency, so it vectorises; Esf.MatchesALiteralTranscriptionOfPcl
        // checks it against PCL's loop.
        const float two_l = static_cast<float>(2 * l);
        const int two_m = 2 * extent[minor1];
        const int two_n = 2 * extent[minor2];
        const auto base = static_cast<std::int32_t>(start);
        const auto sm = static_cast<std::int32_t>(step_major);
        const auto s1 = static_cast<std::int32_t>(step1);
        const auto s2 = static_cast<std::int32_t>(step2);
        int in = 0;
#if defined(__AVX2__)
        // The voxel indices eight at a time (the same integers as the scalar loop below, which
        // a build without AVX2 runs, so the bins do not depend on the instruction set), the
        // loads scalar (gathers are slower here).
        const std::uint64_t* bits = bits_.data();
        const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
        const __m256i v_l1 = _mm256_set1_epi32(l - 1);
        const __m256i v_m = _mm256_set1_epi32(two_m);
        const __m256i v_n = _mm256_set1_epi32(two_n);
        const __m256i v_sm = _mm256_set1_epi32(sm);
        const __m256i v_s1 = _mm256_set1_epi32(s1);
        const __m256i v_s2 = _mm256_set1_epi32(s2);
        const __m256i v_base = _mm256_set1_epi32(base);
        const __m256 v_two_l = _mm256_set1_ps(two_l);
        const __m256i v_l = _mm256_set1_epi32(l);
        const __m256i v_sentinel = _mm256_set1_epi32(sentinel_);
        alignas(32) std::int32_t index[8];
        for (int i0 = 0; i0 < l; i0 += 8) {
            const __m256i i = _mm256_add_epi32(_mm256_set1_epi32(i0), lane);
            const __m256i valid = _mm256_cmpgt_epi32(v_l, i);
            const __m256i k1 = _mm256_cvttps_epi32(_mm256_div_ps(
                _mm256_cvtepi32_ps(_mm256_add_epi32(_mm256_mullo_epi32(i, v_m), v_l1)), v_two_l));
            const __m256i k2 = _mm256_cvttps_epi32(_mm256_div_ps(
                _mm256_cvtepi32_ps(_mm256_add_epi32(_mm256_mullo_epi32(i, v_n), v_l1)), v_two_l));
            const __m256i bit = _mm256_add_epi32(
                _mm256_add_epi32(v_base, _mm256_mullo_epi32(i, v_sm)),
                _mm256_add_epi32(_mm256_mullo_epi32(k1, v_s1), _mm256_mullo_epi32(k2, v_s2)));
            // Lanes past the end read the sentinel's empty word: no branch on the length.
            _mm256_store_si256(reinterpret_cast<__m256i*>(index),
                               _mm256_blendv_epi8(v_sentinel, bit, valid));
            for (int j = 0; j < 8; ++j) {
                in += static_cast<int>((bits[index[j] >> 6] >> (index[j] & 63)) & 1);
            }
        }
#else
        const std::uint64_t* bits = bits_.data();
        for (int i = 0; i < l; ++i) {
            const auto k1 =
                static_cast<std::int32_t>(static_cast<float>(two_m * i + l - 1) / two_l);
            const auto k2 =
                static_cast<std::int32_t>(static_cast<float>(two_n * i + l - 1) / two_l);
            const std::int32_t bit = base + i * sm + k1 * s1 + k2 * s2;
            in += static_cast<int>((bits[bit >> 6] >> (bit & 63)) & 1);
        }
#endif
        return {in, l};
    }

    // Walk for `count` lines, line i from cell end(i, 0) to cell end(i, 1) (each a
    // const std::uint8_t[3]), into out[i]. With AVX2, eight lines at a time, each lane running
    // PCL's Bresenham recurrence (adds and compares only), the lines of a batch sorted by
    // length so that the lanes finish together; the same counts as Walk.
    template <typename End>
    void CountLines(std::size_t count, End end, Line* out) const {
#if defined(__AVX2__)
        constexpr std::size_t kChunk = 1024;
        const std::int32_t row_bits = static_cast<std::int32_t>(words_ * 64);
        const std::array<std::int32_t, 3> stride = {1, row_bits, row_bits * grid_};
        // Per line of the chunk, in order of length: the start bit, length, error terms,
        // increments and steps (structure of arrays, padded to a multiple of 8).
        alignas(32) std::array<std::int32_t, kChunk + 8> bit, length, err1, err2, two_l, two_m,
            two_n, step0, step1, step2;
        std::array<std::uint32_t, kChunk + 8> order;
        std::array<std::uint16_t, kChunk> major_length;
        std::vector<std::uint32_t> histogram(std::size_t(grid_) + 1);
        for (std::size_t first = 0; first < count; first += kChunk) {
            const std::size_t n = std::min(kChunk, count - first);
            // Counting sort of the chunk's lines by length.
            std::fill(histogram.begin(), histogram.end(), 0);
            for (std::size_t i = 0; i < n; ++i) {
                const std::uint8_t* a = end(first + i, 0);
                const std::uint8_t* b = end(first + i, 1);
                int l = 0;
                for (int d = 0; d < 3; ++d) l = std::max(l, std::abs(int(b[d]) - int(a[d])));
                major_length[i] = static_cast<std::uint16_t>(l);
                ++histogram[std::size_t(l) + 1];
            }
            for (std::size_t l = 1; l < histogram.size(); ++l) histogram[l] += histogram[l - 1];
            for (std::size_t i = 0; i < n; ++i)
                order[histogram[major_length[i]]++] = std::uint32_t(i);
            for (std::size_t k = n; k < (n + 7) / 8 * 8; ++k) order[k] = order[n - 1];
            const std::size_t padded = (n + 7) / 8 * 8;
            for (std::size_t k = 0; k < padded; ++k) {
                const std::uint8_t* a = end(first + order[k], 0);
                const std::uint8_t* b = end(first + order[k], 1);
                std::array<int, 3> delta{}, extent{};
                for (int d = 0; d < 3; ++d) {
                    delta[std::size_t(d)] = int(b[d]) - int(a[d]);
                    extent[std::size_t(d)] = std::abs(delta[std::size_t(d)]);
                }
                // PCL's major axis (as in Walk), written so that it compiles to selects: when x
                // is not major, y is major exactly when its extent is at least z's.
                const int major = (extent[0] >= extent[1] && extent[0] >= extent[2]) ? 0
                                  : extent[1] >= extent[2]                           ? 1
                                                                                     : 2;
                const int minor1 = major == 0 ? 1 : 0;
                const int minor2 = major == 2 ? 1 : 2;
                auto step = [&](int d) {
                    return delta[std::size_t(d)] < 0 ? -stride[std::size_t(d)]
                                                     : stride[std::size_t(d)];
                };
                const int l = extent[std::size_t(major)];
                bit[k] = a[0] + a[1] * stride[1] + a[2] * stride[2];
                length[k] = std::max(l, 1);  // PCL visits one voxel when both ends share it
                two_l[k] = 2 * l;
                two_m[k] = 2 * extent[std::size_t(minor1)];
                two_n[k] = 2 * extent[std::size_t(minor2)];
                err1[k] = two_m[k] - l;
                err2[k] = two_n[k] - l;
                step0[k] = step(major);
                step1[k] = step(minor1);
                step2[k] = step(minor2);
            }
            const std::uint64_t* bits = bits_.data();
            const __m256i zero = _mm256_setzero_si256();
            const __m256i v_sentinel = _mm256_set1_epi32(sentinel_);
            alignas(32) std::int32_t index[8];
            for (std::size_t g = 0; g < padded; g += 8) {
                auto load = [&](const std::array<std::int32_t, kChunk + 8>& values) {
                    return _mm256_load_si256(reinterpret_cast<const __m256i*>(&values[g]));
                };
                __m256i v_bit = load(bit);
                __m256i v_err1 = load(err1);
                __m256i v_err2 = load(err2);
                const __m256i v_length = load(length);
                const __m256i v_two_l = load(two_l);
                const __m256i v_two_m = load(two_m);
                const __m256i v_two_n = load(two_n);
                const __m256i v_step0 = load(step0);
                const __m256i v_step1 = load(step1);
                const __m256i v_step2 = load(step2);
                std::array<int, 8> in{};
                const int steps = length[g + 7];  // the longest: sorted
                for (int t = 0; t < steps; ++t) {
                    const __m256i valid = _mm256_cmpgt_epi32(v_length, _mm256_set1_epi32(t));
                    _mm256_store_si256(reinterpret_cast<__m256i*>(index),
                                       _mm256_blendv_epi8(v_sentinel, v_bit, valid));
                    for (int j = 0; j < 8; ++j) {
                        in[std::size_t(j)] +=
                            static_cast<int>((bits[index[j] >> 6] >> (index[j] & 63)) & 1);
                    }
                    const __m256i up1 = _mm256_cmpgt_epi32(v_err1, zero);
                    const __m256i up2 = _mm256_cmpgt_epi32(v_err2, zero);
                    v_bit = _mm256_add_epi32(_mm256_add_epi32(v_bit, v_step0),
                                             _mm256_add_epi32(_mm256_and_si256(up1, v_step1),
                                                              _mm256_and_si256(up2, v_step2)));
                    v_err1 = _mm256_add_epi32(
                        _mm256_sub_epi32(v_err1, _mm256_and_si256(up1, v_two_l)), v_two_m);
                    v_err2 = _mm256_add_epi32(
                        _mm256_sub_epi32(v_err2, _mm256_and_si256(up2, v_two_l)), v_two_n);
                }
                for (std::size_t j = 0; j < 8 && g + j < n; ++j) {
                    out[first + order[g + j]] = {in[j], length[g + j]};
                }
            }
        }
#else
        for (std::size_t i = 0; i < count; ++i) out[i] = Walk(end(i, 0), end(i, 1));
#endif
    }

  private:
    std::size_t Row(int y, int z) const { return (std::size_t(z) * grid_ + y) * words_; }
    int Occupied(std::int64_t bit) const {
        return static_cast<int>((bits_[std::size_t(bit) >> 6] >> (bit & 63)) & 1);
    }

    int grid_;
    std::size_t words_;
    std::int32_t sentinel_;  // a bit of the always-empty word after the grid
    std::vector<std::uint64_t> bits_;
};

// PCL's voxel of a coordinate scaled to [-half, half]: floor(v) + half below 0, else
// ceil(v) + half - 1; clamped to the grid (PCL reads outside its grid when rounding puts a
// point a hair beyond the sphere).
int Cell(float v, int half) {
    const int cell = v < 0.0f ? static_cast<int>(std::floor(v)) + half
                              : static_cast<int>(std::ceil(v)) + half - 1;
    return std::clamp(cell, 0, 2 * half - 1);
}

struct Lexicographic {
    bool operator()(const Eigen::Vector3f& a, const Eigen::Vector3f& b) const {
        if (a.x() != b.x()) return a.x() < b.x();
        if (a.y() != b.y()) return a.y() < b.y();
        return a.z() < b.z();
    }
};

// One 16-byte record per point: the scaled position (float, as PCL) and its voxel.
struct Scaled {
    float x, y, z;
    std::uint8_t cell[4];
};
static_assert(sizeof(Scaled) == 16);

// Working memory of Esf, one per thread, kept between calls.
struct Scratch {
    std::vector<Eigen::Vector3f> points;
    std::vector<Scaled> scaled;
    std::vector<std::array<std::uint8_t, 4>> ends;
    std::vector<std::array<std::uint8_t, 3>> angle_bins;
    std::vector<double> heron, d2, d3;
    std::vector<std::uint8_t> d2_class, d3_class;
    std::vector<Occupancy::Line> lines;
};

Scratch& ThreadScratch() {
    thread_local Scratch scratch;
    return scratch;
}

template <typename T>
std::vector<T>& Sized(std::vector<T>& values, std::size_t size) {
    values.resize(size);
    return values;
}

// One of PCL's line classes.
enum LineClass : std::uint8_t { kIn = 0, kOut = 1, kMixed = 2 };

}  // namespace

void EsfParams::Validate() const {
    if (samples < 1 || samples > kMaxSamples) {
        throw InvalidArgument("ESF parameter samples = " + std::to_string(samples) +
                              ": must be in 1..1000000");
    }
    if (grid < kMinGrid || grid > kMaxGrid || grid % 2 != 0) {
        throw InvalidArgument("ESF parameter grid = " + std::to_string(grid) +
                              ": must be even and in 4..256");
    }
}

Vector Esf(std::span<const Eigen::Vector3f> input, const EsfParams& params) {
    params.Validate();
    for (std::size_t i = 0; i < input.size(); ++i) {
        if (!input[i].allFinite()) {
            throw InvalidInput("ESF: point " + std::to_string(i) + " is not finite");
        }
    }
    // A canonical order (the bins depend on the points, never on their order in the file).
    std::vector<Eigen::Vector3f>& points = ThreadScratch().points;
    points.assign(input.begin(), input.end());
    std::sort(points.begin(), points.end(), Lexicographic{});
    std::size_t distinct = points.empty() ? 0 : 1;
    for (std::size_t i = 1; i < points.size() && distinct < 3; ++i) {
        if (points[i] != points[i - 1]) ++distinct;
    }
    if (distinct < 3) {
        throw InvalidInput("ESF: the view has " + std::to_string(distinct) +
                           " distinct point(s); a shape needs at least 3");
    }
    const std::size_t n = points.size();

    // Centred on the centroid and scaled so that the farthest point is at `half` voxels
    // (PCL's scale_points_unit_sphere with GRIDSIZE_H), in double.
    const int half = params.grid / 2;
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (const auto& p : points) centroid += p.cast<double>();
    centroid /= static_cast<double>(n);
    double radius = 0.0;
    for (const auto& p : points) {
        const Eigen::Vector3d d = p.cast<double>() - centroid;  // written out: no SIMD reordering
        radius = std::max(radius, std::sqrt(d.x() * d.x() + d.y() * d.y() + d.z() * d.z()));
    }
    const double scale = half / radius;  // radius > 0: there are distinct points
    std::vector<Scaled>& scaled = Sized(ThreadScratch().scaled, n);
    Occupancy occupancy(params.grid);
    for (std::size_t i = 0; i < n; ++i) {
        const Eigen::Vector3f q = ((points[i].cast<double>() - centroid) * scale).cast<float>();
        Scaled& point = scaled[i];
        point.x = q.x();
        point.y = q.y();
        point.z = q.z();
        for (int d = 0; d < 3; ++d) point.cell[d] = static_cast<std::uint8_t>(Cell(q[d], half));
        point.cell[3] = 0;
        occupancy.Mark(point.cell[0], point.cell[1], point.cell[2]);
    }
    occupancy.Dilate();

    const auto samples = static_cast<std::size_t>(params.samples);
    // Phase 1: draw the triplets (the geometry alone decides a redraw); phase 2: count the
    // occupied voxels on their 3 * samples lines, in batches; phase 3: classify and bin.
    // Per-sample arrays in this thread's scratch (reused: no fresh pages on every view; every
    // element is written before it is read).
    Scratch& scratch = ThreadScratch();
    auto& ends = Sized(scratch.ends, 6 * samples);  // line k of sample s: ends[6 s + 2 k], + 1
    auto& angle_bins = Sized(scratch.angle_bins, samples);
    auto& heron_of = Sized(scratch.heron, samples);
    auto& d2 = Sized(scratch.d2, 3 * samples);
    auto& d2_class = Sized(scratch.d2_class, 3 * samples);
    auto& d3 = Sized(scratch.d3, samples);
    auto& d3_class = Sized(scratch.d3_class, samples);
    // Integer counts (A3: sums of voxel counts), weighted at the end: exact and order-free.
    std::array<std::array<std::int64_t, kBins>, kEsfHistograms> counts{};
    std::array<std::int64_t, kBins + 1> ratio_counts{};

    const auto& angle_lut = AngleLut();
    Rng rng(params.seed);
    const std::uint64_t max_attempts = std::uint64_t(kAttemptsPerSample) * samples + 1000;
    std::uint64_t attempts = 0;
    for (std::size_t sample = 0; sample < samples;) {
        if (++attempts > max_attempts) {
            throw InvalidInput("ESF: only " + std::to_string(sample) + " of " +
                               std::to_string(samples) + " point triplets spanned a triangle in " +
                               std::to_string(max_attempts) +
                               " draws: the view is (nearly) collinear");
        }
        const auto i1 = static_cast<std::size_t>(rng.Below(n));
        const auto i2 = static_cast<std::size_t>(rng.Below(n));
        const auto i3 = static_cast<std::size_t>(rng.Below(n));
        if (i1 == i2 || i1 == i3 || i2 == i3) continue;
        auto position = [&](std::size_t i) {
            return Eigen::Vector3d(scaled[i].x, scaled[i].y, scaled[i].z);
        };
        const Eigen::Vector3d p1 = position(i1);
        const Eigen::Vector3d p2 = position(i2);
        const Eigen::Vector3d p3 = position(i3);
        const Eigen::Vector3d v21 = p2 - p1;
        const Eigen::Vector3d v31 = p3 - p1;
        const Eigen::Vector3d v23 = p2 - p3;
        const double a = std::sqrt(v21.x() * v21.x() + v21.y() * v21.y() + v21.z() * v21.z());
        const double b = std::sqrt(v31.x() * v31.x() + v31.y() * v31.y() + v31.z() * v31.z());
        const double c = std::sqrt(v23.x() * v23.x() + v23.y() * v23.y() + v23.z() * v23.z());
        const double s = (a + b + c) * 0.5;
        const double heron = s * (s - a) * (s - b) * (s - c);
        if (!(heron > kMinHeron)) continue;
        auto dot = [](const Eigen::Vector3d& u, const Eigen::Vector3d& v) {
            return u.x() * v.x() + u.y() * v.y() + u.z() * v.z();
        };
        // Angles folded into [0, pi/2] by |cos|, as PCL: th1 at p1, th2 at p3, th3 at p2.
        const int th1 = AngleBin(std::min(1.0, std::abs(dot(v21, v31)) / (a * b)), angle_lut);
        const int th2 = AngleBin(std::min(1.0, std::abs(dot(v23, v31)) / (c * b)), angle_lut);
        const int th3 = AngleBin(std::min(1.0, std::abs(dot(v23, v21)) / (c * a)), angle_lut);

        d2[3 * sample] = a;
        d2[3 * sample + 1] = b;
        d2[3 * sample + 2] = c;
        // The lines' end voxels, read now while the points are in cache.
        const std::array<std::size_t, 6> line_ends = {i1, i2, i1, i3, i2, i3};
        for (std::size_t k = 0; k < 6; ++k) {
            std::memcpy(ends[6 * sample + k].data(), scaled[line_ends[k]].cell, 4);
        }
        angle_bins[sample] = {std::uint8_t(th1), std::uint8_t(th2), std::uint8_t(th3)};
        heron_of[sample] = heron;
        ++sample;
    }

    auto& lines = Sized(scratch.lines, 3 * samples);
    occupancy.CountLines(
        3 * samples,
        [&](std::size_t line, int end) { return ends[2 * line + std::size_t(end)].data(); },
        lines.data());

    for (std::size_t sample = 0; sample < samples; ++sample) {
        const int th1 = angle_bins[sample][0];
        const int th2 = angle_bins[sample][1];
        const int th3 = angle_bins[sample][2];
        std::array<int, 3> line_count{};
        int in_sum = 0;
        int count_sum = 0;
        for (int k = 0; k < 3; ++k) {
            const Occupancy::Line line = lines[3 * sample + std::size_t(k)];
            // Branch-free (the classes are data-dependent): a line that is not mixed adds its
            // ratio to the spare 65th bin, which is dropped.
            const int type = line.in >= line.count - 1  ? kIn
                             : line.in <= kLineOutMaxIn ? kOut
                                                        : kMixed;
            ++ratio_counts[std::size_t(type == kMixed ? RatioBin(line.in, line.count) : kBins)];
            d2_class[3 * sample + std::size_t(k)] = static_cast<std::uint8_t>(type);
            line_count[std::size_t(k)] = line.count;
            in_sum += line.in;
            count_sum += line.count;
        }

        d3[sample] = std::sqrt(std::sqrt(heron_of[sample]));
        const int type = in_sum <= kTriangleOutMaxIn                 ? kOut
                         : count_sum - in_sum <= kTriangleInMaxEmpty ? kIn
                                                                     : kMixed;
        const int a3 = kA3In + type;
        d3_class[sample] = static_cast<std::uint8_t>(type);
        // Each angle weighted by the voxel count of the side opposite it.
        counts[std::size_t(a3)][std::size_t(th1)] += line_count[2];
        counts[std::size_t(a3)][std::size_t(th2)] += line_count[0];
        counts[std::size_t(a3)][std::size_t(th3)] += line_count[1];
    }

    for (int bin = 0; bin < kBins; ++bin)
        counts[kD2Ratio][std::size_t(bin)] = ratio_counts[std::size_t(bin)];

    // D2 and D3 relative to the largest sampled value (PCL's normalisation).
    const double max_d2 = *std::max_element(d2.begin(), d2.end());
    const double max_d3 = *std::max_element(d3.begin(), d3.end());
    for (std::size_t i = 0; i < d2.size(); ++i) {
        const int h = kD2In + d2_class[i];
        ++counts[std::size_t(h)][std::size_t(UnitBin(d2[i] / max_d2))];
    }
    for (std::size_t i = 0; i < samples; ++i) {
        const int h = kD3In + d3_class[i];
        ++counts[std::size_t(h)][std::size_t(UnitBin(d3[i] / max_d3))];
    }

    std::array<double, kEsfBins> weighted{};
    double total = 0.0;
    for (int h = 0; h < kEsfHistograms; ++h) {
        const double weight = kWeights[std::size_t(h)] / (h <= kA3Mixed ? half : 1);
        for (int bin = 0; bin < kBins; ++bin) {
            const double value =
                static_cast<double>(counts[std::size_t(h)][std::size_t(bin)]) * weight;
            weighted[std::size_t(h * kBins + bin)] = value;
            total += value;
        }
    }
    Vector histogram(kEsfBins);
    for (int i = 0; i < kEsfBins; ++i) {
        histogram(i) = static_cast<float>(weighted[std::size_t(i)] / total);
    }
    return histogram;
}

Vector Esf(const io::PointCloud& cloud, const EsfParams& params) {
    return Esf(std::span<const Eigen::Vector3f>(cloud.points), params);
}

}  // namespace oe3d::features

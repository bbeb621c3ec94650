// Smooth Gaussian random fields for spatially correlated sensor effects. Node values are
// standard normal deviates on a grid of sx x sy pixels (drawn from a keyed hash, so a key
// gives identical bytes); a pixel blends its four nodes with smoothstep weights divided by
// the weights' norm, so every pixel is exactly N(0, 1) and neighbours are correlated over
// about one cell. Evaluation is separable: once per row (Row), then two reads a pixel.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

namespace wayfind::sim::internal {

// Keyed counter-based hash (two multiply-xorshift rounds of Wellons' lowbias32 with a key in
// each).
inline uint32_t KeyedHash(uint32_t x, uint32_t k0, uint32_t k1) {
  x ^= k0;
  x ^= x >> 16;
  x *= 0x7feb352dU;
  x += k1;
  x ^= x >> 15;
  x *= 0x846ca68bU;
  x ^= x >> 16;
  return x;
}

// Standard normal quantiles at the centres of 2^kNormalTableBits equal-probability bins
// (|x| <= 3.5, variance 0.996; 16 KB, so lookups stay in the first-level cache).
constexpr int kNormalTableBits = 12;
const std::vector<float>& NormalTable();
/// The table entry that the top kNormalTableBits of h pick.
inline uint32_t NormalIndex(uint32_t h) { return h >> (32 - kNormalTableBits); }

class SmoothField {
 public:
  /// A field over a W x H image with cells of sx x sy pixels (>= 1), keyed by (k0, k1).
  void Reset(int W, int H, int sx, int sy, uint32_t k0, uint32_t k1);
  /// Prepares row v; then At(u) for u in [0, W).
  void Row(int v);
  float At(int u) const { return row_[col_[u]] * w0_[u] + row_[col_[u] + 1] * w1_[u]; }
  /// out[u] = scale * At(u) for the whole row, cell by cell (the same operations as At).
  void Expand(float scale, float* __restrict out) const;
  const float* row() const { return row_.data(); }
  const int32_t* col() const { return col_.data(); }
  const float* w0() const { return w0_.data(); }
  const float* w1() const { return w1_.data(); }

 private:
  int sx_ = 1, sy_ = 1, nx_ = 0, ny_ = 0, ox_ = 0, oy_ = 0, w_ = 0;
  std::vector<float> nodes_;  // ny x nx
  std::vector<int32_t> col_;  // per column: its left node
  std::vector<float> w0_, w1_, row_;
};

/// Standard normal CDF.
inline float Phi(float x) { return 0.5f * std::erfc(-x * 0.70710678f); }

/// Smoothstep weights at fraction t in [0, 1), divided by their norm.
inline void SmoothWeights(float t, float& w0, float& w1) {
  const float b = t * t * (3.0f - 2.0f * t);
  const float a = 1.0f - b;
  const float inv = 1.0f / std::sqrt(a * a + b * b);
  w0 = a * inv;
  w1 = b * inv;
}

}  // namespace wayfind::sim::internal

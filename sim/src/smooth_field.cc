#include "smooth_field.h"

#include <algorithm>

#include "fast_normal.h"

namespace wayfind::sim::internal {

const std::vector<float>& NormalTable() {
  static const std::vector<float> t = [] {
    std::vector<float> v(size_t{1} << kNormalTableBits);
    for (size_t i = 0; i < v.size(); ++i) {
      v[i] = static_cast<float>(FastNormal::InvPhi((i + 0.5) / static_cast<double>(v.size())));
    }
    return v;
  }();
  return t;
}

void SmoothField::Reset(int W, int H, int sx, int sy, uint32_t k0, uint32_t k1) {
  sx_ = std::max(1, sx);
  sy_ = std::max(1, sy);
  // The grid starts at a random offset within one cell, so frames do not share node lines.
  const uint32_t h = KeyedHash(0xffffffffU, k0, k1);
  const int ox = static_cast<int>(h % static_cast<uint32_t>(sx_));
  const int oy = static_cast<int>((h >> 16) % static_cast<uint32_t>(sy_));
  nx_ = (W + ox) / sx_ + 2;
  ny_ = (H + oy) / sy_ + 2;
  const float* t = NormalTable().data();
  nodes_.resize(static_cast<size_t>(nx_) * ny_);
  for (size_t i = 0; i < nodes_.size(); ++i) {
    nodes_[i] = t[NormalIndex(KeyedHash(static_cast<uint32_t>(i), k0, k1))];
  }
  col_.resize(W);
  w0_.resize(W);
  w1_.resize(W);
  for (int u = 0; u < W; ++u) {
    const int x = u + ox;
    col_[u] = x / sx_;
    SmoothWeights(static_cast<float>(x % sx_) / static_cast<float>(sx_), w0_[u], w1_[u]);
  }
  row_.resize(nx_);
  ox_ = ox;
  oy_ = oy;
  w_ = W;
}

void SmoothField::Row(int v) {
  const int y = v + oy_;
  const int j = std::min(y / sy_, ny_ - 2);
  float a, b;
  SmoothWeights(static_cast<float>(y % sy_) / static_cast<float>(sy_), a, b);
  const float* n0 = nodes_.data() + static_cast<size_t>(j) * nx_;
  const float* n1 = n0 + nx_;
  for (int i = 0; i < nx_; ++i) row_[i] = n0[i] * a + n1[i] * b;
}

// An AVX2 clone where the CPU has it (GCC; clang's multiversioning of members across units
// does not link, so the fuzzing build takes the default).
#if defined(__clang__)
#define WAYFIND_CLONES
#else
#define WAYFIND_CLONES __attribute__((target_clones("avx2", "default")))
#endif
WAYFIND_CLONES void SmoothField::Expand(float scale, float* __restrict out) const {
  const float* __restrict w0 = w0_.data();
  const float* __restrict w1 = w1_.data();
  const int W = w_;
  if (sx_ < 16) {  // cells too short for the per-cell loop to vectorise
    const int32_t* __restrict col = col_.data();
    const float* __restrict r = row_.data();
    for (int u = 0; u < W; ++u) out[u] = scale * (r[col[u]] * w0[u] + r[col[u] + 1] * w1[u]);
    return;
  }
  for (int c = 0, u = 0; u < W; ++c) {
    const float a = row_[c], b = row_[c + 1];
    const int end = std::min(W, (c + 1) * sx_ - ox_);
    for (; u < end; ++u) out[u] = scale * (a * w0[u] + b * w1[u]);
  }
}

}  // namespace wayfind::sim::internal

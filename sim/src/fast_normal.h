// Fast deterministic standard normal deviates for per-pixel noise: splitmix64 uniforms mapped
// through a tabulated inverse normal CDF with linear interpolation (error < 1e-3 sigma within
// +-4 sigma). Seeded from the caller's generator, so a seed gives identical bytes.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>

namespace wayfind::sim::internal {

class FastNormal {
 public:
  static constexpr int kBits = 12;
  static constexpr int kSize = 1 << kBits;

  explicit FastNormal(uint64_t seed) : state_(seed), t_(Table().data()) {}

  uint64_t NextU64() {
    uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  /// Uniform in [0, 1).
  float Uniform() { return static_cast<float>(NextU64() >> 40) * (1.0f / 16777216.0f); }
  /// Standard normal from 32 random bits.
  float FromBits(uint32_t bits) const {
    const uint32_t i = bits >> (32 - kBits);
    const float frac = static_cast<float>(bits & ((1u << (32 - kBits)) - 1)) *
                       (1.0f / static_cast<float>(1u << (32 - kBits)));
    return t_[i] + frac * (t_[i + 1] - t_[i]);
  }
  float Normal() { return FromBits(static_cast<uint32_t>(NextU64() >> 32)); }
  /// Two normals from one 64-bit draw.
  void Normal2(float& a, float& b) {
    const uint64_t r = NextU64();
    a = FromBits(static_cast<uint32_t>(r >> 32));
    b = FromBits(static_cast<uint32_t>(r));
  }

  // Acklam's rational approximation of the inverse normal CDF (relative error 1.15e-9).
  static double InvPhi(double p) {
    static const double a[] = {-3.969683028665376e+01, 2.209460984245205e+02,
                               -2.759285104469687e+02, 1.383577518672690e+02,
                               -3.066479806614716e+01, 2.506628277459239e+00};
    static const double b[] = {-5.447609879822406e+01, 1.615858368580409e+02,
                               -1.556989798598866e+02, 6.680131188771972e+01,
                               -1.328068155288572e+01};
    static const double c[] = {-7.784894002430293e-03, -3.223964580411365e-01,
                               -2.400758277161838e+00, -2.549732539343734e+00,
                               4.374664141464968e+00,  2.938163982698783e+00};
    static const double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                               3.754408661907416e+00};
    const double pl = 0.02425;
    if (p < pl) {
      const double q = std::sqrt(-2 * std::log(p));
      return (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
             ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
    }
    if (p > 1 - pl) return -InvPhi(1 - p);
    const double q = p - 0.5, r = q * q;
    return (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
           (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1);
  }

 private:
  // Entry i is the normal quantile at the centre of the i-th of kSize equal-probability bins,
  // so interpolation within a bin spans its probability mass.
  static const std::array<float, kSize + 1>& Table() {
    static const std::array<float, kSize + 1> t = [] {
      std::array<float, kSize + 1> v{};
      for (int i = 0; i <= kSize; ++i) {
        const double p = (i + 0.5) / (kSize + 1.0);
        v[i] = static_cast<float>(InvPhi(p));
      }
      return v;
    }();
    return t;
  }

  uint64_t state_;
  const float* t_;
};

}  // namespace wayfind::sim::internal

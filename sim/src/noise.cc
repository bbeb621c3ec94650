#include "wayfind/sim/noise.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "fast_normal.h"

namespace wayfind::sim {
namespace {

uint16_t ToMm(float z) {
  const float mm = z * 1000.0f + 0.5f;
  return mm < 1.0f || mm >= 65536.0f ? 0 : static_cast<uint16_t>(mm);
}

void CheckInput(const CleanDepth& in) {
  if (!in.k || !in.depth_m) throw std::invalid_argument("noise: missing intrinsics or depth");
  const size_t n = static_cast<size_t>(in.k->width) * in.k->height;
  if (in.depth_m->size() != n) throw std::invalid_argument("noise: depth size mismatch");
  if (in.normal_C && !in.normal_C->empty() && in.normal_C->size() != 3 * n) {
    throw std::invalid_argument("noise: normal size mismatch");
  }
  if (in.cos_incidence && !in.cos_incidence->empty() && in.cos_incidence->size() != n) {
    throw std::invalid_argument("noise: incidence size mismatch");
  }
  const int s = in.projector_scale;
  if (s < 1) throw std::invalid_argument("noise: projector scale must be >= 1");
  const size_t np = static_cast<size_t>(in.k->width / s) * (in.k->height / s);
  if (in.projector_depth_m && !in.projector_depth_m->empty() &&
      in.projector_depth_m->size() != np) {
    throw std::invalid_argument("noise: projector depth size mismatch");
  }
}

// Cosine of the incidence angle at pixel i (1 when no normals are given). Kinect v2 path.
inline float CosIncidence(const CleanDepth& in, int u, int v, size_t i) {
  if (in.cos_incidence && !in.cos_incidence->empty()) return std::min(1.0f, (*in.cos_incidence)[i]);
  if (!in.normal_C || in.normal_C->empty()) return 1.0f;
  const float* n = in.normal_C->data() + 3 * i;
  const float rx = static_cast<float>((u - in.k->cx) / in.k->fx);
  const float ry = static_cast<float>((v - in.k->cy) / in.k->fy);
  const float inv = 1.0f / std::sqrt(rx * rx + ry * ry + 1.0f);
  return std::min(1.0f, std::abs(n[0] * rx + n[1] * ry + n[2]) * inv);
}

}  // namespace

NoiseKind NoiseKindFromName(const std::string& name) {
  if (name == "ideal") return NoiseKind::kIdeal;
  if (name == "kinect1") return NoiseKind::kKinectV1;
  if (name == "kinect2") return NoiseKind::kKinectV2;
  throw std::invalid_argument("unknown noise model '" + name + "' (ideal, kinect1, kinect2)");
}

double NguyenAxialSigma(double z, double theta) {
  const double base = 0.0012 + 0.0019 * (z - 0.4) * (z - 0.4);
  const double t = std::min(theta, M_PI / 2 - 1e-3);
  return base + (0.0001 / std::sqrt(z)) * t * t / ((M_PI / 2 - t) * (M_PI / 2 - t));
}

double DisparityStep(double z, double fx, const KinectV1Params& p) {
  return z * z * p.disparity_subpixel / (fx * p.baseline_m);
}

double KinectV2AxialSigma(double z, double theta) {
  const double t = std::min(theta, M_PI / 2 - 1e-3);
  return 0.0015 + 0.0004 * (z - 0.5) * (z - 0.5) +
         0.5 * (0.0001 / std::sqrt(z)) * t * t / ((M_PI / 2 - t) * (M_PI / 2 - t));
}

void ApplyIdeal(const CleanDepth& in, sensors::DepthImage& out) {
  CheckInput(in);
  out.width = in.k->width;
  out.height = in.k->height;
  out.mm.resize(in.depth_m->size());
  for (size_t i = 0; i < out.mm.size(); ++i) out.mm[i] = ToMm((*in.depth_m)[i]);
}

namespace {
inline int FloorInt(float x) { return static_cast<int>(x + 1024.0f) - 1024; }

// Keyed counter-based hash (two multiply-xorshift rounds of Wellons' lowbias32 with a key in
// each): every pixel's draws come from its index alone, so a row's draws are one vectorisable
// loop and a seed still gives identical bytes.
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

// Standard normal quantiles at the centres of 2^16 equal-probability bins (|x| <= 4.3), so a
// uniform 16-bit draw indexes a normal deviate (256 KiB, built once).
const std::vector<float>& Normal16Table() {
  static const std::vector<float> t = [] {
    std::vector<float> v(1 << 16);
    for (size_t i = 0; i < v.size(); ++i) {
      v[i] = static_cast<float>(internal::FastNormal::InvPhi((i + 0.5) / 65536.0));
    }
    return v;
  }();
  return t;
}

struct V1Frame {
  const float* depth;      // clean depth, W x H
  const float* cosi;       // W x H or null
  const float* normal;     // 3 W x H or null (used when cosi is null)
  const float* projector;  // projector depth, W x H or null
  const float* table;      // Normal16Table()
  int W, H;
  int ps, PW;  // projector scale and width
  float fb, step, inv_step, inv_fb, cos_graze, rel, zmin, zmax, sl, axial, fx_inv, cx;
  uint32_t k0, k1, k2, k3;
};

// Per-row work arrays, allocated once per thread and reused frame after frame.
struct V1Scratch {
  std::vector<float> n0, gx, gy, fx, fy, a, b, c, d, zr, cr, zq, zp;
  std::vector<int32_t> nbin, bx, by, k, inside, pu;
  void Resize(int W) {
    for (auto* x : {&n0, &gx, &gy, &fx, &fy, &a, &b, &c, &d, &zr, &cr, &zq, &zp}) x->resize(W);
    for (auto* x : {&nbin, &bx, &by, &k, &inside, &pu}) x->resize(W);
  }
};

// One row of the Kinect v1 model. The arithmetic passes are branch-free and vectorise; the
// table and image lookups (gathers) are short scalar passes of their own. The AVX2 clone is
// chosen at load time where the CPU has it; both do the same IEEE operations in the same order
// (no contraction), so the bytes do not depend on the CPU.
__attribute__((target_clones("avx2", "default"))) void KinectV1Row(const V1Frame& f, int v,
                                                                   float ry, V1Scratch& s,
                                                                   uint16_t* __restrict o) {
  // Everything the loops read is a local and the arrays are restrict, so nothing in a loop
  // may alias what it writes.
  const int W = f.W, H = f.H;
  const float* __restrict D = f.depth;
  const float* __restrict t = f.table;
  float* __restrict n0 = s.n0.data();
  float* __restrict fxa = s.fx.data();
  float* __restrict fya = s.fy.data();
  float* __restrict A = s.a.data();
  float* __restrict B = s.b.data();
  float* __restrict C = s.c.data();
  float* __restrict Dd = s.d.data();
  float* __restrict zr = s.zr.data();
  float* __restrict cr = s.cr.data();
  float* __restrict zqa = s.zq.data();
  float* __restrict zpa = s.zp.data();
  int32_t* __restrict nbin = s.nbin.data();
  int32_t* __restrict bx = s.bx.data();
  int32_t* __restrict by = s.by.data();
  float* __restrict gx = s.gx.data();
  float* __restrict gy = s.gy.data();
  int32_t* __restrict ka = s.k.data();
  int32_t* __restrict inside = s.inside.data();
  int32_t* __restrict pu = s.pu.data();
  const uint32_t k0 = f.k0, k1 = f.k1, k2 = f.k2, k3 = f.k3;
  const float sl = f.sl, rel = f.rel, cx = f.cx, fx_inv = f.fx_inv, cos_graze = f.cos_graze;
  const float fb = f.fb, inv_fb = f.inv_fb, step = f.step, inv_step = f.inv_step;
  const float axial = f.axial, zmin = f.zmin, zmax = f.zmax;
  const float vf = static_cast<float>(v);
  const uint32_t row = static_cast<uint32_t>(v) * static_cast<uint32_t>(W);
  // 0. Draws: 16 bits each pick a Gaussian deviate from the table (the lateral shift in x and
  //    y, the axial noise); then where each pixel samples, and the samples.
  for (int u = 0; u < W; ++u) {
    const uint32_t i = row + static_cast<uint32_t>(u);
    const uint32_t h = KeyedHash(i, k0, k1);
    bx[u] = static_cast<int32_t>(h >> 16);
    by[u] = static_cast<int32_t>(h & 0xffffU);
    nbin[u] = static_cast<int32_t>(KeyedHash(i, k2, k3) >> 16);
  }
  for (int u = 0; u < W; ++u) {
    gx[u] = t[bx[u]];
    gy[u] = t[by[u]];
    n0[u] = t[nbin[u]];
  }
  for (int u = 0; u < W; ++u) {
    const float x = static_cast<float>(u) + sl * gx[u];
    const float y = vf + sl * gy[u];
    const int x0 = FloorInt(x), y0 = FloorInt(y);
    inside[u] = static_cast<int32_t>(static_cast<uint32_t>(x0) < static_cast<uint32_t>(W - 1)) &
                static_cast<int32_t>(static_cast<uint32_t>(y0) < static_cast<uint32_t>(H - 1));
    const int xc = std::min(std::max(x0, 0), W - 2), yc = std::min(std::max(y0, 0), H - 2);
    ka[u] = yc * W + xc;
    fxa[u] = x - static_cast<float>(x0);
    fya[u] = y - static_cast<float>(y0);
  }
  for (int u = 0; u < W; ++u) {
    const int k = ka[u];
    A[u] = D[k];
    B[u] = D[k + 1];
    C[u] = D[k + W];
    Dd[u] = D[k + W + 1];
  }
  // 1. Bilinear resampling; no reading across a discontinuity or at a surface's edge (a
  //    neighbour sees nothing). zr = 0 marks no reading.
  for (int u = 0; u < W; ++u) {
    const float a = A[u], b = B[u], c4 = C[u], d4 = Dd[u], fx = fxa[u], fy = fya[u];
    const float lo = std::min(std::min(a, b), std::min(c4, d4));
    const float hi = std::max(std::max(a, b), std::max(c4, d4));
    const float z = (a * (1 - fx) + b * fx) * (1 - fy) + (c4 * (1 - fx) + d4 * fx) * fy;
    zr[u] = inside[u] && lo > 0 && hi - lo <= rel * lo ? z : 0.0f;
  }
  // 2. Incidence angle (cosine), given or from the normals.
  if (f.cosi) {
    const float* __restrict ci = f.cosi + row;
    for (int u = 0; u < W; ++u) cr[u] = std::min(1.0f, ci[u]);
  } else if (f.normal) {
    const float* __restrict n = f.normal + 3 * static_cast<size_t>(row);
    const float ry2 = ry * ry + 1.0f;
    for (int u = 0; u < W; ++u) {
      const float rx = (static_cast<float>(u) - cx) * fx_inv;
      const float c =
          std::abs(n[3 * u] * rx + n[3 * u + 1] * ry + n[3 * u + 2]) / std::sqrt(rx * rx + ry2);
      cr[u] = std::min(1.0f, c);
    }
  } else {
    for (int u = 0; u < W; ++u) cr[u] = 1.0f;
  }
  // 3. Axial noise added in disparity, then 1/8-px quantisation. Nguyen's sigma is the
  //    measured total, part of which is the quantisation itself (variance step^2 / 12), so
  //    only the rest is added. Angle term via acos(c) ~ sqrt(1 - c) (1.5707288 - 0.2121144 c
  //    + 0.0742610 c^2 - 0.0187293 c^3) (Abramowitz & Stegun 4.4.45, 7e-5 rad).
  for (int u = 0; u < W; ++u) {
    const float z = std::max(zr[u], 0.05f);  // no reading (0) is masked in step 4
    const float c = std::max(cr[u], cos_graze);
    const float th =
        std::sqrt(1.0f - c) * (1.5707288f + c * (-0.2121144f + c * (0.0742610f - 0.0187293f * c)));
    const float rest = 1.5707963f - th;
    const float zb = z - 0.4f;
    const float sz = 0.0012f + 0.0019f * zb * zb + 0.0001f / std::sqrt(z) * th * th / (rest * rest);
    const float dz = z * z * step * inv_fb;  // depth step of one disparity step
    const float add = axial * std::sqrt(std::max(0.0f, sz * sz - dz * dz * (1.0f / 12.0f)));
    const float nrm = n0[u];
    const float disp0 = fb / z;
    const float disp = disp0 + add * disp0 * disp0 * inv_fb * nrm;  // d(disp) = disp^2/(fb) dz
    const float dq =
        std::max(static_cast<float>(static_cast<int>(disp * inv_step + 0.5f)) * step, step);
    zqa[u] = fb / dq;
  }
  // 4. Validity: resampling, grazing angle, projector shadow, range. The projector sits at
  //    +baseline along x of C with the same orientation and intrinsics, so a point lands on
  //    its row v at u - f b / z.
  //    At projector scale s, full-resolution column x is (x + 0.5) / s - 0.5 and row v is
  //    row v / s (the nearest).
  const int PW = f.PW;
  const float pscale = 1.0f / static_cast<float>(f.ps), poff = 0.5f * pscale - 0.5f;
  const float* __restrict prow =
      f.projector ? f.projector + static_cast<size_t>(v / f.ps) * PW : nullptr;
  if (prow) {
    for (int u = 0; u < W; ++u) {
      const float xp = static_cast<float>(u) - fb / std::max(zr[u], 0.05f);
      const int u0 = FloorInt(xp * pscale + poff + 0.5f);  // nearest projector pixel
      pu[u] = u0 >= 0 && u0 < PW ? u0 : -1;
    }
    for (int u = 0; u < W; ++u) {
      const float zp = prow[std::max(pu[u], 0)];
      zpa[u] = pu[u] < 0 ? 0.0f : zp;
    }
  } else {
    for (int u = 0; u < W; ++u) zpa[u] = 0.0f;
  }
  // Bitwise & and | so the loop has no branches.
  for (int u = 0; u < W; ++u) {
    const float z = zr[u], zq = zqa[u], zp = zpa[u];
    const bool ok = (z > 0) & (cr[u] >= cos_graze) & (zq >= zmin) & (zq <= zmax);
    const bool shadowed = (zp > 0) & (z > zp + std::max(0.01f, 0.02f * z));
    const int mm = static_cast<int>(std::min(65535.0f, zq * 1000.0f + 0.5f));
    o[u] = static_cast<uint16_t>(ok & !shadowed ? mm : 0);
  }
}
}  // namespace

void ApplyKinectV1(const CleanDepth& in, const KinectV1Params& p, std::mt19937_64& rng,
                   sensors::DepthImage& out) {
  CheckInput(in);
  V1Frame f{};
  f.W = in.k->width;
  f.H = in.k->height;
  f.depth = in.depth_m->data();
  f.cosi = in.cos_incidence && !in.cos_incidence->empty() ? in.cos_incidence->data() : nullptr;
  f.normal = in.normal_C && !in.normal_C->empty() ? in.normal_C->data() : nullptr;
  f.projector = p.shadow && in.projector_depth_m && !in.projector_depth_m->empty()
                    ? in.projector_depth_m->data()
                    : nullptr;
  f.table = Normal16Table().data();
  f.ps = in.projector_scale;
  f.PW = f.W / f.ps;
  f.fb = static_cast<float>(in.k->fx * p.baseline_m);  // disparity = fb / z (px)
  f.step = static_cast<float>(p.disparity_subpixel);
  f.inv_step = 1.0f / f.step;
  f.inv_fb = 1.0f / f.fb;
  f.cos_graze = static_cast<float>(std::cos(p.grazing_max_deg * M_PI / 180.0));
  f.rel = static_cast<float>(p.discontinuity_rel);
  f.zmin = static_cast<float>(p.min_range_m);
  f.zmax = static_cast<float>(p.max_range_m);
  f.sl = static_cast<float>(p.lateral_sigma_px);
  f.axial = p.axial_noise ? 1.0f : 0.0f;
  f.fx_inv = static_cast<float>(1.0 / in.k->fx);
  f.cx = static_cast<float>(in.k->cx);
  const uint64_t r0 = rng(), r1 = rng();
  f.k0 = static_cast<uint32_t>(r0);
  f.k1 = static_cast<uint32_t>(r0 >> 32);
  f.k2 = static_cast<uint32_t>(r1);
  f.k3 = static_cast<uint32_t>(r1 >> 32);
  out.width = f.W;
  out.height = f.H;
  out.mm.resize(static_cast<size_t>(f.W) * f.H);
  thread_local V1Scratch s;
  s.Resize(f.W);
  for (int v = 0; v < f.H; ++v) {
    const float ry = static_cast<float>((v - in.k->cy) / in.k->fy);
    KinectV1Row(f, v, ry, s, out.mm.data() + static_cast<size_t>(v) * f.W);
  }
}

void ApplyKinectV2(const CleanDepth& in, const KinectV2Params& p, std::mt19937_64& rng,
                   sensors::DepthImage& out) {
  CheckInput(in);
  const int W = in.k->width, H = in.k->height;
  const std::vector<float>& D = *in.depth_m;
  const float cos_graze = static_cast<float>(std::cos(p.grazing_max_deg * M_PI / 180.0));
  internal::FastNormal g(rng());
  out.width = W;
  out.height = H;
  out.mm.resize(static_cast<size_t>(W) * H);
  for (int v = 0; v < H; ++v) {
    for (int u = 0; u < W; ++u) {
      const size_t i = static_cast<size_t>(v) * W + u;
      const float n01 = g.Normal();
      const float r = g.Uniform();
      float z = D[i];
      if (z <= 0) {
        out.mm[i] = 0;
        continue;
      }
      // Largest jump to a 4-neighbour: a time-of-flight pixel straddling it mixes both.
      float far = z;
      const int du[4] = {-1, 1, 0, 0}, dv[4] = {0, 0, -1, 1};
      for (int k = 0; k < 4; ++k) {
        const int x = u + du[k], y = v + dv[k];
        if (x < 0 || y < 0 || x >= W || y >= H) continue;
        const float o = D[static_cast<size_t>(y) * W + x];
        const float other = o > 0 ? o : z * 1.5f;
        if (std::abs(other - z) > std::abs(far - z)) far = other;
      }
      if (std::abs(far - z) > p.edge_rel * z) {
        if (r >= p.flying_pixel_prob) {
          out.mm[i] = 0;
          continue;
        }
        const float a = r / static_cast<float>(p.flying_pixel_prob);  // uniform in [0, 1)
        z = z + a * (far - z) * 0.5f;
      }
      const float c = CosIncidence(in, u, v, i);
      if (c < cos_graze) {
        out.mm[i] = 0;
        continue;
      }
      z += static_cast<float>(KinectV2AxialSigma(z, std::acos(static_cast<double>(c)))) * n01;
      out.mm[i] = (z < p.min_range_m || z > p.max_range_m) ? 0 : ToMm(z);
    }
  }
}

}  // namespace wayfind::sim

#include "wayfind/sim/noise.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "fast_normal.h"
#include "smooth_field.h"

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
  if (name == "realsense") return NoiseKind::kRealSense;
  throw std::invalid_argument("unknown noise model '" + name +
                              "' (ideal, kinect1, kinect2, realsense)");
}

const char* NoiseKindName(NoiseKind kind) {
  switch (kind) {
    case NoiseKind::kIdeal:
      return "ideal";
    case NoiseKind::kKinectV1:
      return "kinect1";
    case NoiseKind::kKinectV2:
      return "kinect2";
    case NoiseKind::kRealSense:
      return "realsense";
  }
  return "kinect1";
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
using internal::KeyedHash;
using internal::SmoothField;

// Square roots of the variance shares of CorrelatedNoise, white last.
struct NoiseMix {
  float blob = 0, fine = 0, band = 0, white = 1;
  NoiseMix() = default;
  explicit NoiseMix(const CorrelatedNoise& c)
      : blob(static_cast<float>(std::sqrt(c.blob_share))),
        fine(static_cast<float>(std::sqrt(c.fine_share))),
        band(static_cast<float>(std::sqrt(c.band_share))),
        white(static_cast<float>(
            std::sqrt(std::max(0.0, 1.0 - c.blob_share - c.fine_share - c.band_share)))) {}
};

// The three fields of a CorrelatedNoise, keyed from one generator draw each.
struct NoiseFields {
  SmoothField blob, fine, band;
  void Reset(const CorrelatedNoise& c, int W, int H, std::mt19937_64& rng) {
    const uint64_t r0 = rng(), r1 = rng(), r2 = rng();
    blob.Reset(W, H, c.blob_cell_px, c.blob_cell_px, static_cast<uint32_t>(r0),
               static_cast<uint32_t>(r0 >> 32));
    fine.Reset(W, H, c.fine_x_px, c.fine_y_px, static_cast<uint32_t>(r1),
               static_cast<uint32_t>(r1 >> 32));
    band.Reset(W, H, c.band_x_px, c.band_y_px, static_cast<uint32_t>(r2),
               static_cast<uint32_t>(r2 >> 32));
  }
  void Row(int v) {
    blob.Row(v);
    fine.Row(v);
    band.Row(v);
  }
};

// Mixes a row of white deviates n into correlated ones (same variance); t is W floats of
// scratch. Vectorised.
void MixRow(const NoiseFields& f, const NoiseMix& m, int W, const float* __restrict n,
            float* __restrict t, float* __restrict out) {
  for (int u = 0; u < W; ++u) out[u] = m.white * n[u];
  for (const auto& [field, share] :
       {std::pair{&f.blob, m.blob}, std::pair{&f.fine, m.fine}, std::pair{&f.band, m.band}}) {
    field->Expand(share, t);
    for (int u = 0; u < W; ++u) out[u] += t[u];
  }
}

// Thresholds on a standard normal field that keep the share far_valid(z) of readings, in
// steps of 1/kHoleStepsPerM m from 0 to the table's end.
constexpr float kHoleStepsPerM = 20.0f;
// The shadow of a projector (or a second imager) at +baseline b along x of C with the same
// orientation and intrinsics, for one row of depth z (0: no reading) and disparity
// d = f b / z: rows are epipolar lines and a point lands on column u - d there. A point is
// lit when no point to its right lands more than kShadowTolPx further left, so a scan from
// the right with the running minimum finds the shadow (as wide as the disparity step at the
// occluder's edge). Occluders outside the image are not seen.
constexpr float kShadowTolPx = 0.25f;
// xp is W floats of scratch.
inline void ShadowRow(const float* __restrict z, const float* __restrict d, int W,
                      float* __restrict xp, int32_t* __restrict shadowed) {
  for (int u = 0; u < W; ++u) xp[u] = z[u] > 0 ? static_cast<float>(u) - d[u] : 1e30f;
  // Where columns never fall from one pixel to the next, nothing is shadowed (most rows).
  int falls = 0;
  for (int u = 0; u + 1 < W; ++u) falls |= static_cast<int>(xp[u] > xp[u + 1] + kShadowTolPx);
  if (!falls) {
    for (int u = 0; u < W; ++u) shadowed[u] = 0;
    return;
  }
  float run = 1e30f;
  for (int u = W - 1; u >= 0; --u) {
    shadowed[u] = static_cast<int32_t>(xp[u] > run + kShadowTolPx);  // never where no reading
    run = std::min(run, xp[u]);
  }
}

std::vector<float> HoleThresholds(const std::vector<std::array<double, 2>>& t) {
  if (t.empty()) return {1e30f};
  const int n = static_cast<int>(t.back()[0] * kHoleStepsPerM) + 2;
  std::vector<float> out(n);
  for (int i = 0; i < n; ++i) {
    const double z = i / static_cast<double>(kHoleStepsPerM);
    double p = z <= t.front()[0] ? t.front()[1] : t.back()[1];
    for (size_t k = 1; k < t.size(); ++k) {
      if (z >= t[k - 1][0] && z <= t[k][0]) {
        const double a = (z - t[k - 1][0]) / std::max(1e-9, t[k][0] - t[k - 1][0]);
        p = t[k - 1][1] + a * (t[k][1] - t[k - 1][1]);
        break;
      }
    }
    out[i] = p >= 1.0 ? 1e30f
             : p <= 0 ? -1e30f
                      : static_cast<float>(internal::FastNormal::InvPhi(p));
  }
  return out;
}

struct V1Frame {
  NoiseMix mix;
  const float* depth;     // clean depth, W x H
  const float* cosi;      // W x H or null
  const float* normal;    // 3 W x H or null (used when cosi is null)
  const float* table;     // NormalTable()
  const float* hole_thr;  // HoleThresholds()
  int W, H, n_hole, dead;
  bool shadow;  // projector shadow
  float fb, step, inv_step, inv_fb, cos_graze, rel, zmin, zmax, sl, axial, fx_inv, cx, wander;
  float drop_below;  // dropout where the edge field is below InvPhi(edge_dropout_share)
  float gap_share, gap_min, gap_max;
  float far_start;  // readings nearer than this are all kept
  uint32_t k0, k1, k2, k3;
};

// Per-row work arrays, allocated once per thread and reused frame after frame.
struct V1Scratch {
  std::vector<float> n0, cn, gx, gy, fx, fy, a, b, c, d, zw, zr, cr, zq, zp, wx, wy, hole;
  std::vector<int32_t> nbin, k, kw, inside, pu, edge, shade;
  std::vector<uint16_t> mm;  // readings with the shadow ignored
  NoiseFields noise;
  SmoothField wander_x, wander_y, holes, edges, gaps;
  void Resize(int W) {
    for (auto* x :
         {&n0, &cn, &gx, &gy, &fx, &fy, &a, &b, &c, &d, &zw, &zr, &cr, &zq, &zp, &wx, &wy, &hole}) {
      x->resize(W);
    }
    for (auto* x : {&nbin, &k, &kw, &inside, &pu, &edge, &shade}) x->resize(W);
    mm.resize(W);
  }
};

// One row of the Kinect v1 model. The arithmetic passes are branch-free and vectorise; the
// table and image lookups (gathers) are short scalar passes of their own; edges and shadows
// (a few per cent of a row) are settled in a scalar pass at the end. The AVX2 clone is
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
  float* __restrict cn = s.cn.data();
  float* __restrict fxa = s.fx.data();
  float* __restrict fya = s.fy.data();
  float* __restrict A = s.a.data();
  float* __restrict B = s.b.data();
  float* __restrict C = s.c.data();
  float* __restrict Dd = s.d.data();
  float* __restrict Zw = s.zw.data();
  float* __restrict zr = s.zr.data();
  float* __restrict cr = s.cr.data();
  float* __restrict zqa = s.zq.data();
  float* __restrict zpa = s.zp.data();
  float* __restrict wxa = s.wx.data();
  float* __restrict wya = s.wy.data();
  float* __restrict hole = s.hole.data();
  int32_t* __restrict nbin = s.nbin.data();
  float* __restrict gx = s.gx.data();
  float* __restrict gy = s.gy.data();
  int32_t* __restrict ka = s.k.data();
  int32_t* __restrict kwa = s.kw.data();
  int32_t* __restrict inside = s.inside.data();
  int32_t* __restrict pu = s.pu.data();
  int32_t* __restrict edge = s.edge.data();
  int32_t* __restrict shade = s.shade.data();
  uint16_t* __restrict mmr = s.mm.data();
  const uint32_t k0 = f.k0, k1 = f.k1, k2 = f.k2, k3 = f.k3;
  const float sl = f.sl, rel = f.rel, cx = f.cx, fx_inv = f.fx_inv, cos_graze = f.cos_graze;
  const float fb = f.fb, inv_fb = f.inv_fb, step = f.step, inv_step = f.inv_step;
  const float axial = f.axial, zmin = f.zmin, zmax = f.zmax, wander = f.wander;
  const float vf = static_cast<float>(v);
  const uint32_t row = static_cast<uint32_t>(v) * static_cast<uint32_t>(W);
  // 0. Draws: the axial deviate from the table (the top bits of a hash); the lateral shifts in x
  //    and y as Irwin-Hall sums of a hash's four bytes (variance 1, |x| <= 3.45; arithmetic,
  //    so it vectorises); the smooth fields' values; then where each pixel samples, and the
  //    samples.
  constexpr float kByteSumMean = 510.0f, kByteSumInvSd = 1.0f / 147.80167f;
  auto byte_sum_deviate = [](uint32_t h) {
    const uint32_t pairs = (h & 0x00ff00ffU) + ((h >> 8) & 0x00ff00ffU);
    const uint32_t sum = (pairs & 0xffffU) + (pairs >> 16);
    return (static_cast<float>(static_cast<int32_t>(sum)) - kByteSumMean) * kByteSumInvSd;
  };
  for (int u = 0; u < W; ++u) {
    const uint32_t i = row + static_cast<uint32_t>(u);
    const uint32_t h = KeyedHash(i, k0, k1);
    gx[u] = byte_sum_deviate(h);
    gy[u] = byte_sum_deviate(KeyedHash(h, k1, k0));
    nbin[u] = static_cast<int32_t>(internal::NormalIndex(KeyedHash(i, k2, k3)));
  }
  for (int u = 0; u < W; ++u) n0[u] = t[nbin[u]];
  s.noise.Row(v);
  MixRow(s.noise, f.mix, W, n0, hole, cn);
  s.wander_x.Row(v);
  s.wander_y.Row(v);
  s.wander_x.Expand(wander, wxa);
  s.wander_y.Expand(wander, wya);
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
  // The wandered position, read at its nearest pixel.
  for (int u = 0; u < W; ++u) {
    const float x = static_cast<float>(u) + sl * gx[u] + wxa[u];
    const float y = vf + sl * gy[u] + wya[u];
    const int xw = std::min(std::max(FloorInt(x + 0.5f), 0), W - 1);
    const int yw = std::min(std::max(FloorInt(y + 0.5f), 0), H - 1);
    kwa[u] = yw * W + xw;
  }
  for (int u = 0; u < W; ++u) {
    const int k = ka[u];
    A[u] = D[k];
    B[u] = D[k + 1];
    C[u] = D[k + W];
    Dd[u] = D[k + W + 1];
    Zw[u] = D[kwa[u]];
  }
  // 1. Bilinear resampling on a continuous surface. Where the 2x2 straddles an edge, or the
  //    wandered position lies across one, the pixel reads the wandered position (the edge
  //    moves) and is marked as an edge pixel (settled in step 5). zr = 0: no reading.
  for (int u = 0; u < W; ++u) {
    const float a = A[u], b = B[u], c4 = C[u], d4 = Dd[u], fx = fxa[u], fy = fya[u];
    const float lo = std::min(std::min(a, b), std::min(c4, d4));
    const float hi = std::max(std::max(a, b), std::max(c4, d4));
    const float z = (a * (1 - fx) + b * fx) * (1 - fy) + (c4 * (1 - fx) + d4 * fx) * fy;
    const bool smooth = inside[u] && lo > 0 && hi - lo <= rel * lo;
    const bool across = std::abs(Zw[u] - z) > rel * z;
    const bool on_edge = !smooth || across;
    edge[u] = static_cast<int32_t>(on_edge);
    zr[u] = on_edge ? Zw[u] : z;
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
    const float nrm = cn[u];
    const float disp0 = fb / z;
    zpa[u] = disp0;                                                 // for the shadow
    const float disp = disp0 + add * disp0 * disp0 * inv_fb * nrm;  // d(disp) = disp^2/(fb) dz
    const float dq =
        std::max(static_cast<float>(static_cast<int>(disp * inv_step + 0.5f)) * step, step);
    zqa[u] = fb / dq;
  }
  // 4. Validity: resampling, grazing angle, range and far-range holes, the dead band, the
  //    projector shadow (ShadowRow, from the depth this camera reads).
  if (f.shadow) {
    ShadowRow(zr, zpa, W, hole, pu);
  } else {
    for (int u = 0; u < W; ++u) pu[u] = 0;
  }
  for (int u = 0; u < W; ++u) zpa[u] = 0.0f;
  const float* __restrict thr = f.hole_thr;
  const int n_hole = f.n_hole, live = W - f.dead;
  // Far-range holes: the field is only needed in rows that read beyond where they start.
  const float far_from = f.far_start / 1.1f;
  int far = 0;
  for (int u = 0; u < W; ++u) far |= static_cast<int>(zr[u] >= far_from);
  if (far) {
    s.holes.Row(v);
    s.holes.Expand(1.0f, hole);
    for (int u = 0; u < W; ++u) {
      const int hi = std::min(static_cast<int>(zqa[u] * kHoleStepsPerM + 0.5f), n_hole - 1);
      const float keep = static_cast<float>(hole[u] < thr[std::max(hi, 0)]);
      zpa[u] = keep * zpa[u] + (keep - 1.0f);  // -1: a far-range hole
    }
  }
  // Bitwise & and | so the loop has no branches.
  int any = 0;
  for (int u = 0; u < W; ++u) {
    const float z = zr[u], zq = zqa[u], zp = zpa[u];
    const bool ok =
        (z > 0) & (cr[u] >= cos_graze) & (zq >= zmin) & (zq <= zmax) & (zp >= 0) & (u < live);
    const bool shadowed = pu[u] != 0;
    const int mm = static_cast<int>(std::min(65535.0f, zq * 1000.0f + 0.5f));
    mmr[u] = static_cast<uint16_t>(ok ? mm : 0);
    shade[u] = static_cast<int32_t>(ok & shadowed);
    edge[u] &= static_cast<int32_t>(ok);
    o[u] = static_cast<uint16_t>((ok & !shadowed) ? mm : 0);
    any |= shade[u] | edge[u];
  }
  if (!any) return;
  // 5. Edges and shadows. An edge pixel (away from the shadow) has no reading where the
  //    smooth dropout field says so, so dropouts come in runs along an edge. A run of
  //    shadowed pixels keeps a gap (next to the occluder) on the share shadow_gap_share of
  //    edges, as wide as a share of the run; the rest read the background.
  s.edges.Row(v);
  s.gaps.Row(v);
  for (int u = 0; u < W; ++u) {
    if (edge[u] && !shade[u] && s.edges.At(u) < f.drop_below) o[u] = 0;
  }
  for (int u = 0; u < W;) {
    if (!shade[u]) {
      ++u;
      continue;
    }
    int e = u;
    while (e < W && shade[e]) ++e;  // run [u, e)
    const int len = e - u;
    const float g = internal::Phi(s.gaps.At(std::min(e, W - 1)));
    int gap = 0;
    if (g < f.gap_share) {
      const float share = f.gap_min + (f.gap_max - f.gap_min) * (g / f.gap_share);
      gap = std::max(1, static_cast<int>(share * static_cast<float>(len) + 0.5f));
    }
    // The occluder is on the run's right (the projector is at +x) unless the left is nearer.
    const bool right = e >= W || u == 0 || zr[e] <= zr[u - 1];
    for (int x = u; x < e; ++x) {
      const bool in_gap = right ? x >= e - gap : x < u + gap;
      o[x] = in_gap ? 0 : mmr[x];
    }
    u = e;
  }
}
}  // namespace

KinectV1Params KinectV1Params::Analytic() {
  KinectV1Params p;
  p.max_range_m = 4.5;
  p.correlated = CorrelatedNoise{};
  p.far_valid.clear();
  p.dead_band_right_px = 0;
  p.edge_wander_px = 0;
  p.edge_dropout_share = 1.0;
  p.shadow_gap_share = 1.0;
  p.shadow_gap_min = p.shadow_gap_max = 1.0;
  return p;
}

std::string CorrelatedNoise::Validate() const {
  for (double s : {blob_share, fine_share, band_share}) {
    if (!(s >= 0 && s <= 1)) return "correlated noise shares must be in [0, 1]";
  }
  if (blob_share + fine_share + band_share > 1 + 1e-9) {
    return "correlated noise shares must sum to at most 1";
  }
  for (int c : {blob_cell_px, fine_x_px, fine_y_px, band_x_px, band_y_px}) {
    if (c < 1 || c > 4096) return "correlated noise cells must be 1-4096 px";
  }
  return {};
}

std::string KinectV1Params::Validate() const {
  if (!(min_range_m > 0 && max_range_m > min_range_m && max_range_m <= 60)) {
    return "kinect1: need 0 < min_range_m < max_range_m <= 60";
  }
  if (!(baseline_m > 0 && disparity_subpixel > 0 && lateral_sigma_px >= 0 && grazing_max_deg > 0 &&
        grazing_max_deg <= 90 && discontinuity_rel > 0)) {
    return "kinect1: baseline, disparity step, lateral sigma, grazing angle or discontinuity "
           "out of range";
  }
  if (std::string e = correlated.Validate(); !e.empty()) return "kinect1: " + e;
  for (size_t i = 0; i < far_valid.size(); ++i) {
    const auto& k = far_valid[i];
    if (!(k[0] >= 0 && k[0] <= 60 && k[1] >= 0 && k[1] <= 1) ||
        (i > 0 && !(k[0] > far_valid[i - 1][0]))) {
      return "kinect1: far_valid needs increasing depths with shares in [0, 1]";
    }
  }
  if (dead_band_right_px < 0 || dead_band_right_px > 512 || hole_cell_px < 1 ||
      edge_wander_cell_px < 1 || edge_cell_px < 1) {
    return "kinect1: dead band or cell sizes out of range";
  }
  if (!(edge_wander_px >= 0 && edge_wander_px <= 20)) return "kinect1: edge_wander_px 0-20";
  for (double s : {edge_dropout_share, shadow_gap_share, shadow_gap_min, shadow_gap_max}) {
    if (!(s >= 0 && s <= 1)) return "kinect1: edge and shadow shares must be in [0, 1]";
  }
  if (shadow_gap_min > shadow_gap_max) return "kinect1: shadow_gap_min > shadow_gap_max";
  return {};
}

void ApplyKinectV1(const CleanDepth& in, const KinectV1Params& p, std::mt19937_64& rng,
                   sensors::DepthImage& out) {
  CheckInput(in);
  if (const std::string e = p.Validate(); !e.empty()) throw std::invalid_argument(e);
  V1Frame f{};
  f.mix = NoiseMix(p.correlated);
  f.W = in.k->width;
  f.H = in.k->height;
  f.depth = in.depth_m->data();
  f.cosi = in.cos_incidence && !in.cos_incidence->empty() ? in.cos_incidence->data() : nullptr;
  f.normal = in.normal_C && !in.normal_C->empty() ? in.normal_C->data() : nullptr;
  f.shadow = p.shadow;
  f.table = internal::NormalTable().data();
  thread_local std::vector<std::array<double, 2>> hole_key;
  thread_local std::vector<float> hole_thr;
  if (hole_thr.empty() || hole_key != p.far_valid) {
    hole_key = p.far_valid;
    hole_thr = HoleThresholds(p.far_valid);
  }
  f.hole_thr = hole_thr.data();
  f.n_hole = static_cast<int>(hole_thr.size());
  f.far_start = 1e30f;
  for (int i = 0; i < f.n_hole; ++i) {
    if (hole_thr[i] < 1e29f) {
      f.far_start = static_cast<float>(i) / kHoleStepsPerM;
      break;
    }
  }
  f.dead = std::min(p.dead_band_right_px, f.W);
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
  f.wander = static_cast<float>(p.edge_wander_px);
  f.drop_below = p.edge_dropout_share <= 0 ? -1e30f
                 : p.edge_dropout_share >= 1
                     ? 1e30f
                     : static_cast<float>(internal::FastNormal::InvPhi(p.edge_dropout_share));
  f.gap_share = static_cast<float>(p.shadow_gap_share);
  f.gap_min = static_cast<float>(p.shadow_gap_min);
  f.gap_max = static_cast<float>(p.shadow_gap_max);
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
  s.noise.Reset(p.correlated, f.W, f.H, rng);
  auto keyed = [&](SmoothField& field, int cx, int cy) {
    const uint64_t r = rng();
    field.Reset(f.W, f.H, cx, cy, static_cast<uint32_t>(r), static_cast<uint32_t>(r >> 32));
  };
  keyed(s.wander_x, p.edge_wander_cell_px, p.edge_wander_cell_px);
  keyed(s.wander_y, p.edge_wander_cell_px, p.edge_wander_cell_px);
  keyed(s.holes, p.hole_cell_px, p.hole_cell_px);
  keyed(s.edges, p.edge_cell_px, p.edge_cell_px);
  keyed(s.gaps, p.edge_cell_px, p.edge_cell_px);
  for (int v = 0; v < f.H; ++v) {
    const float ry = static_cast<float>((v - in.k->cy) / in.k->fy);
    KinectV1Row(f, v, ry, s, out.mm.data() + static_cast<size_t>(v) * f.W);
  }
}

KinectV2Params KinectV2Params::Analytic() {
  KinectV2Params p;
  p.flying_pixel_prob = 0.5;
  p.flying_radius_px = 1;
  p.correlated = CorrelatedNoise{};
  return p;
}

std::string KinectV2Params::Validate() const {
  if (!(min_range_m > 0 && max_range_m > min_range_m && max_range_m <= 60)) {
    return "kinect2: need 0 < min_range_m < max_range_m <= 60";
  }
  if (!(grazing_max_deg > 0 && grazing_max_deg <= 90 && edge_rel > 0)) {
    return "kinect2: grazing angle or edge threshold out of range";
  }
  if (!(flying_pixel_prob >= 0 && flying_pixel_prob <= 1) || flying_radius_px < 1 ||
      flying_radius_px > 16) {
    return "kinect2: flying_pixel_prob in [0, 1], flying_radius_px 1-16";
  }
  if (std::string e = correlated.Validate(); !e.empty()) return "kinect2: " + e;
  return {};
}

RealSenseParams RealSenseParams::Analytic() {
  RealSenseParams p;
  p.correlated = CorrelatedNoise{};
  p.spatial_filter = false;
  p.hole_filling = false;
  return p;
}

std::string RealSenseParams::Validate() const {
  if (!(min_range_m > 0 && max_range_m > min_range_m && max_range_m <= 60)) {
    return "realsense: need 0 < min_range_m < max_range_m <= 60";
  }
  if (!(baseline_m > 0 && subpixel >= 0 && grazing_max_deg > 0 && grazing_max_deg <= 90)) {
    return "realsense: baseline, subpixel or grazing angle out of range";
  }
  if (!(spatial_alpha > 0 && spatial_alpha <= 1 && spatial_delta >= 0) || spatial_iterations < 0 ||
      spatial_iterations > 5 || hole_fill_max_px < 0) {
    return "realsense: spatial filter or hole filling parameters out of range";
  }
  if (std::string e = correlated.Validate(); !e.empty()) return "realsense: " + e;
  return {};
}

double RealSenseAxialSigma(double z, double fx, const RealSenseParams& p) {
  return z * z * p.subpixel / (fx * p.baseline_m);
}

namespace {
// Fills `cn` (W x H) with correlated standard normal deviates; white ones from `g`.
void CorrelatedDeviates(const CorrelatedNoise& c, int W, int H, std::mt19937_64& rng,
                        std::vector<float>& cn) {
  thread_local NoiseFields fields;
  thread_local std::vector<float> white, scratch;
  fields.Reset(c, W, H, rng);
  internal::FastNormal g(rng());
  const NoiseMix mix(c);
  cn.resize(static_cast<size_t>(W) * H);
  white.resize(W);
  scratch.resize(W);
  for (int v = 0; v < H; ++v) {
    for (int u = 0; u < W; ++u) white[u] = g.Normal();
    fields.Row(v);
    MixRow(fields, mix, W, white.data(), scratch.data(), cn.data() + static_cast<size_t>(v) * W);
  }
}
}  // namespace

void ApplyKinectV2(const CleanDepth& in, const KinectV2Params& p, std::mt19937_64& rng,
                   sensors::DepthImage& out) {
  CheckInput(in);
  if (const std::string e = p.Validate(); !e.empty()) throw std::invalid_argument(e);
  const int W = in.k->width, H = in.k->height, R = p.flying_radius_px;
  const std::vector<float>& D = *in.depth_m;
  const float cos_graze = static_cast<float>(std::cos(p.grazing_max_deg * M_PI / 180.0));
  thread_local std::vector<float> cn;
  CorrelatedDeviates(p.correlated, W, H, rng, cn);
  internal::FastNormal g(rng());
  out.width = W;
  out.height = H;
  out.mm.resize(static_cast<size_t>(W) * H);
  for (int v = 0; v < H; ++v) {
    for (int u = 0; u < W; ++u) {
      const size_t i = static_cast<size_t>(v) * W + u;
      const float r = g.Uniform();
      float z = D[i];
      if (z <= 0) {
        out.mm[i] = 0;
        continue;
      }
      // The nearest depth jump within R pixels along the row or the column: a time-of-flight
      // pixel that near an edge mixes both sides, the more the nearer it is.
      float far = z;
      int dist = 0;
      for (int d = 1; d <= R && dist == 0; ++d) {
        const int du[4] = {-d, d, 0, 0}, dv[4] = {0, 0, -d, d};
        for (int k = 0; k < 4; ++k) {
          const int x = u + du[k], y = v + dv[k];
          if (x < 0 || y < 0 || x >= W || y >= H) continue;
          const float o = D[static_cast<size_t>(y) * W + x];
          const float other = o > 0 ? o : z * 1.5f;
          if (std::abs(other - z) > p.edge_rel * z && std::abs(other - z) > std::abs(far - z)) {
            far = other;
            dist = d;
          }
        }
      }
      if (dist > 0) {
        if (r >= p.flying_pixel_prob) {
          out.mm[i] = 0;
          continue;
        }
        const float a = r / static_cast<float>(p.flying_pixel_prob);  // uniform in [0, 1)
        const float reach = 1.0f - static_cast<float>(dist - 1) / static_cast<float>(R + 1);
        z = z + (0.05f + 0.45f * a) * reach * (far - z);
      }
      const float c = CosIncidence(in, u, v, i);
      if (c < cos_graze) {
        out.mm[i] = 0;
        continue;
      }
      z += static_cast<float>(KinectV2AxialSigma(z, std::acos(static_cast<double>(c)))) * cn[i];
      out.mm[i] = (z < p.min_range_m || z > p.max_range_m) ? 0 : ToMm(z);
    }
  }
}

namespace {
// librealsense's spatial filter: recursive exponential smoothing along rows and columns in
// both directions, not across a disparity step larger than delta (disparity d in px).
void SpatialFilter(std::vector<float>& d, int W, int H, float alpha, float delta) {
  auto pass = [&](size_t start, ptrdiff_t stride, int n) {
    float prev = 0;
    for (int k = 0; k < n; ++k) {
      float& x = d[start + static_cast<size_t>(k * stride)];
      if (x > 0 && prev > 0 && std::abs(x - prev) < delta) x = alpha * x + (1 - alpha) * prev;
      prev = x;
    }
  };
  for (int v = 0; v < H; ++v) {
    pass(static_cast<size_t>(v) * W, 1, W);
    pass(static_cast<size_t>(v) * W + W - 1, -1, W);
  }
  for (int u = 0; u < W; ++u) {
    pass(u, W, H);
    pass(static_cast<size_t>(H - 1) * W + u, -static_cast<ptrdiff_t>(W), H);
  }
}
}  // namespace

void ApplyRealSense(const CleanDepth& in, const RealSenseParams& p, std::mt19937_64& rng,
                    sensors::DepthImage& out) {
  CheckInput(in);
  if (const std::string e = p.Validate(); !e.empty()) throw std::invalid_argument(e);
  const int W = in.k->width, H = in.k->height;
  const std::vector<float>& D = *in.depth_m;
  const float cos_graze = static_cast<float>(std::cos(p.grazing_max_deg * M_PI / 180.0));
  const float fb = static_cast<float>(in.k->fx * p.baseline_m);
  thread_local std::vector<float> cn, disp;
  CorrelatedDeviates(p.correlated, W, H, rng, cn);
  disp.assign(static_cast<size_t>(W) * H, 0.0f);
  thread_local std::vector<float> d_row, xp_row;
  thread_local std::vector<int32_t> occluded;
  d_row.resize(W);
  xp_row.resize(W);
  occluded.assign(W, 0);
  for (int v = 0; v < H; ++v) {
    if (p.shadow) {
      const float* z = D.data() + static_cast<size_t>(v) * W;
      for (int u = 0; u < W; ++u) d_row[u] = fb / std::max(z[u], 0.05f);
      ShadowRow(z, d_row.data(), W, xp_row.data(), occluded.data());
    }
    for (int u = 0; u < W; ++u) {
      const size_t i = static_cast<size_t>(v) * W + u;
      const float z = D[i];
      if (!(z > 0) || CosIncidence(in, u, v, i) < cos_graze) continue;
      const float d0 = fb / z;
      if (static_cast<float>(u) < d0) continue;  // left band: the right imager does not see it
      if (occluded[u]) continue;                 // the right imager does not see it
      // Disparity noise, resolved to 1/32 px.
      const float d = d0 + static_cast<float>(p.subpixel) * cn[i];
      disp[i] = std::max(std::round(d * 32.0f) / 32.0f, 1.0f / 32.0f);
    }
  }
  if (p.spatial_filter) {
    for (int it = 0; it < p.spatial_iterations; ++it) {
      SpatialFilter(disp, W, H, static_cast<float>(p.spatial_alpha),
                    static_cast<float>(p.spatial_delta / 32.0));
    }
  }
  out.width = W;
  out.height = H;
  out.mm.resize(static_cast<size_t>(W) * H);
  for (size_t i = 0; i < disp.size(); ++i) {
    const float z = disp[i] > 0 ? fb / disp[i] : 0.0f;
    out.mm[i] = z >= p.min_range_m && z <= p.max_range_m ? ToMm(z) : 0;
  }
  if (!p.hole_filling) return;
  // Hole filling ("farest from around"): a hole bounded on both sides within a row takes
  // the farther of its left and upper neighbours.
  for (int v = 0; v < H; ++v) {
    uint16_t* o = out.mm.data() + static_cast<size_t>(v) * W;
    const uint16_t* up = v > 0 ? o - W : nullptr;
    for (int u = 1; u < W;) {
      if (o[u] != 0 || o[u - 1] == 0) {
        ++u;
        continue;
      }
      int e = u;
      while (e < W && o[e] == 0) ++e;
      if (e < W && e - u <= p.hole_fill_max_px) {
        for (int x = u; x < e; ++x) o[x] = std::max(o[x - 1], up ? up[x] : uint16_t{0});
      }
      u = e;
    }
  }
}

}  // namespace wayfind::sim

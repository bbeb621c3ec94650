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
  if (in.projector_depth_m && !in.projector_depth_m->empty() && in.projector_depth_m->size() != n) {
    throw std::invalid_argument("noise: projector depth size mismatch");
  }
}

// Cosine of the incidence angle at pixel i (1 when no normals are given). Kinect v2 path.
inline float CosIncidence(const CleanDepth& in, int u, int v, size_t i) {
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
}  // namespace

void ApplyKinectV1(const CleanDepth& in, const KinectV1Params& p, std::mt19937_64& rng,
                   sensors::DepthImage& out) {
  CheckInput(in);
  const int W = in.k->width, H = in.k->height;
  const std::vector<float>& D = *in.depth_m;
  const bool shadow = p.shadow && in.projector_depth_m && !in.projector_depth_m->empty();
  const bool normals = in.normal_C && !in.normal_C->empty();
  const float fb = static_cast<float>(in.k->fx * p.baseline_m);  // disparity = fb / z (px)
  const float step = static_cast<float>(p.disparity_subpixel);
  const float inv_step = 1.0f / step;
  const float inv_fb = 1.0f / fb;
  const float cos_graze = static_cast<float>(std::cos(p.grazing_max_deg * M_PI / 180.0));
  const float rel = static_cast<float>(p.discontinuity_rel);
  const float zmin = static_cast<float>(p.min_range_m), zmax = static_cast<float>(p.max_range_m);
  const float sl = static_cast<float>(p.lateral_sigma_px);
  const float axial = p.axial_noise ? 1.0f : 0.0f;
  const float fx_inv = static_cast<float>(1.0 / in.k->fx);
  const float cx = static_cast<float>(in.k->cx);
  internal::FastNormal g(rng());
  out.width = W;
  out.height = H;
  out.mm.resize(static_cast<size_t>(W) * H);
  // Per-row work arrays: the first pass is scalar (random draws, resampling), the second is
  // branch-free arithmetic the compiler vectorises.
  std::vector<float> zr(W), nr(W), cr(W), zq(W);
  for (int v = 0; v < H; ++v) {
    const float ry = static_cast<float>((v - in.k->cy) / in.k->fy);
    const float ry2 = ry * ry + 1.0f;
    const size_t row = static_cast<size_t>(v) * W;
    // 1. Lateral shift with bilinear resampling; no reading across a discontinuity or at a
    //    surface's edge (a neighbour sees nothing). zr = 0 marks no reading.
    for (int u = 0; u < W; ++u) {
      float du, dv;
      g.Normal2(du, dv);
      nr[u] = g.Normal();
      const float x = u + sl * du, y = v + sl * dv;
      const int x0 = FloorInt(x), y0 = FloorInt(y);
      float z = 0;
      if (x0 >= 0 && y0 >= 0 && x0 + 1 < W && y0 + 1 < H) {
        const float* r0 = D.data() + static_cast<size_t>(y0) * W + x0;
        const float* r1 = r0 + W;
        const float a = r0[0], b = r0[1], c4 = r1[0], d4 = r1[1];
        const float lo = std::min(std::min(a, b), std::min(c4, d4));
        const float hi = std::max(std::max(a, b), std::max(c4, d4));
        if (lo > 0 && hi - lo <= rel * lo) {
          const float fx = x - x0, fy = y - y0;
          z = (a * (1 - fx) + b * fx) * (1 - fy) + (c4 * (1 - fx) + d4 * fx) * fy;
        }
      }
      zr[u] = z;
    }
    // 2. Incidence angle (cosine) from the normals.
    if (normals) {
      const float* n = in.normal_C->data() + 3 * row;
      for (int u = 0; u < W; ++u) {
        const float rx = (static_cast<float>(u) - cx) * fx_inv;
        const float c =
            std::abs(n[3 * u] * rx + n[3 * u + 1] * ry + n[3 * u + 2]) / std::sqrt(rx * rx + ry2);
        cr[u] = std::min(1.0f, c);
      }
    } else {
      std::fill(cr.begin(), cr.end(), 1.0f);
    }
    // 3. Axial noise added in disparity, then 1/8-px quantisation. Nguyen's sigma is the
    //    measured total, part of which is the quantisation itself (variance step^2 / 12), so
    //    only the rest is added. Angle term via acos(c) ~ sqrt(1 - c) (1.5707288 - 0.2121144 c
    //    + 0.0742610 c^2 - 0.0187293 c^3) (Abramowitz & Stegun 4.4.45, 7e-5 rad).
    for (int u = 0; u < W; ++u) {
      const float z = std::max(zr[u], 0.05f);  // no reading (0) is masked in step 4
      const float c = std::max(cr[u], cos_graze);
      const float th = std::sqrt(1.0f - c) *
                       (1.5707288f + c * (-0.2121144f + c * (0.0742610f - 0.0187293f * c)));
      const float rest = 1.5707963f - th;
      const float zb = z - 0.4f;
      const float sz =
          0.0012f + 0.0019f * zb * zb + 0.0001f / std::sqrt(z) * th * th / (rest * rest);
      const float dz = z * z * step * inv_fb;  // depth step of one disparity step
      const float add = axial * std::sqrt(std::max(0.0f, sz * sz - dz * dz * (1.0f / 12.0f)));
      const float disp0 = fb / z;
      const float disp = disp0 + add * disp0 * disp0 * inv_fb * nr[u];  // d(disp) = disp^2/(fb) dz
      const float dq =
          std::max(static_cast<float>(static_cast<int>(disp * inv_step + 0.5f)) * step, step);
      zq[u] = fb / dq;
    }
    // 4. Validity: resampling, grazing angle, projector shadow, range.
    const float* prow = shadow ? in.projector_depth_m->data() + row : nullptr;
    uint16_t* o = out.mm.data() + row;
    for (int u = 0; u < W; ++u) {
      o[u] = 0;
      const float z = zr[u];
      if (!(z > 0) || cr[u] < cos_graze || zq[u] < zmin || zq[u] > zmax) continue;
      if (shadow) {
        // The projector sits at +baseline along x of C with the same orientation and
        // intrinsics, so this point lands on its row v at u - f b / z.
        const int u0 = FloorInt(u - fb / z);
        if (u0 >= 0 && u0 + 1 < W) {
          const float zp = std::max(prow[u0], prow[u0 + 1]);
          if (zp > 0 && z > zp + std::max(0.01f, 0.02f * z)) continue;
        }
      }
      o[u] = static_cast<uint16_t>(std::min(65535.0f, zq[u] * 1000.0f + 0.5f));
    }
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

#include "wayfind/sim/noise.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "fast_normal.h"

namespace wayfind::sim {
namespace {

uint16_t ToMm(double z) {
  const double mm = std::round(z * 1000.0);
  return mm <= 0 || mm > 65535 ? 0 : static_cast<uint16_t>(mm);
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

// Cosine of the incidence angle at pixel i (1 when no normals are given).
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

void ApplyKinectV1(const CleanDepth& in, const KinectV1Params& p, std::mt19937_64& rng,
                   sensors::DepthImage& out, std::vector<float>& scratch) {
  CheckInput(in);
  const int W = in.k->width, H = in.k->height;
  const std::vector<float>& D = *in.depth_m;
  const bool shadow = p.shadow && in.projector_depth_m && !in.projector_depth_m->empty();
  const float fb = static_cast<float>(in.k->fx * p.baseline_m);  // disparity = fb / z (px)
  const float step = static_cast<float>(p.disparity_subpixel);
  const float cos_graze = static_cast<float>(std::cos(p.grazing_max_deg * M_PI / 180.0));
  const float rel = static_cast<float>(p.discontinuity_rel);
  const float zmin = static_cast<float>(p.min_range_m), zmax = static_cast<float>(p.max_range_m);
  const float sl = static_cast<float>(p.lateral_sigma_px);
  internal::FastNormal g(rng());
  out.width = W;
  out.height = H;
  out.mm.resize(static_cast<size_t>(W) * H);
  scratch.resize(static_cast<size_t>(W) * H);  // clean depth after lateral shift (0 = none)

  // 1. Lateral shift with bilinear resampling; dropout at discontinuities and surface edges.
  for (int v = 0; v < H; ++v) {
    for (int u = 0; u < W; ++u) {
      float du, dv;
      g.Normal2(du, dv);
      const float x = u + sl * du, y = v + sl * dv;
      const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
      float z = 0;
      if (x0 >= 0 && y0 >= 0 && x0 + 1 < W && y0 + 1 < H) {
        const float* r0 = D.data() + static_cast<size_t>(y0) * W + x0;
        const float* r1 = r0 + W;
        const float a = r0[0], b = r0[1], c = r1[0], d = r1[1];
        const float lo = std::min(std::min(a, b), std::min(c, d));
        const float hi = std::max(std::max(a, b), std::max(c, d));
        if (lo > 0 && hi - lo <= rel * lo) {
          const float fx = x - x0, fy = y - y0;
          z = (a * (1 - fx) + b * fx) * (1 - fy) + (c * (1 - fx) + d * fx) * fy;
        }
      }
      scratch[static_cast<size_t>(v) * W + u] = z;
    }
  }
  // 2. Shadow, grazing angle, axial noise in disparity, 1/8-px quantisation, range.
  for (int v = 0; v < H; ++v) {
    for (int u = 0; u < W; ++u) {
      const size_t i = static_cast<size_t>(v) * W + u;
      float z = scratch[i];
      const float n01 = g.Normal();
      if (z <= 0) {
        out.mm[i] = 0;
        continue;
      }
      if (shadow) {
        // The projector sits at +baseline along x of C with the same orientation and
        // intrinsics: this point lands on the projector's row v at u - f b / z.
        const float zc = D[i] > 0 ? D[i] : z;
        const float up = u - fb / zc;
        const int u0 = static_cast<int>(std::floor(up));
        bool lit = true;
        if (u0 >= 0 && u0 + 1 < W) {
          const float* pr = in.projector_depth_m->data() + static_cast<size_t>(v) * W;
          const float zp = std::max(pr[u0], pr[u0 + 1]);
          lit = zp <= 0 || zc <= zp + std::max(0.01f, 0.02f * zc);
        }
        if (!lit) {
          out.mm[i] = 0;
          continue;
        }
      }
      const float c = CosIncidence(in, u, v, i);
      if (c < cos_graze) {
        out.mm[i] = 0;
        continue;
      }
      if (p.axial_noise) {
        // Nguyen's sigma is the measured total; part of it is the quantisation itself
        // (variance step^2 / 12), so only the rest is added before quantising.
        const double theta = std::acos(static_cast<double>(c));
        const double sz = NguyenAxialSigma(z, theta);
        const double dz = DisparityStep(z, in.k->fx, p);
        const double add = std::sqrt(std::max(0.0, sz * sz - dz * dz / 12.0));
        z += static_cast<float>(add) * n01;
      }
      if (z <= 0) {
        out.mm[i] = 0;
        continue;
      }
      const float disp = std::round(fb / z / step) * step;
      z = disp > 0 ? fb / disp : 0;
      out.mm[i] = (z < zmin || z > zmax) ? 0 : ToMm(z);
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

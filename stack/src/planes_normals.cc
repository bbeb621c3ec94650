// Plane method: the guide paper's plane segmentation (its Section 3.3-3.4): per-point normals by
// PCA over a 0.03 m neighbourhood, levelled; the vertical component against an adaptive threshold
// finds floor and ceiling; the horizontal components (the direction a vertical surface faces) part
// the walls; what is left (tilted) goes on as ramps or stair pieces. Regions are then grown in
// the image among pixels of one kind, so downstream stages see planes as from the other
// methods.
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "stages.h"

namespace wayfind::stack::internal {
namespace {

// Otsu's threshold on values in [0, 1]: the cut that maximises the between-class variance.
double Otsu(const std::vector<double>& hist) {
  const int n = static_cast<int>(hist.size());
  double total = 0, sum = 0;
  for (int i = 0; i < n; ++i) {
    total += hist[i];
    sum += hist[i] * (i + 0.5);
  }
  double w0 = 0, s0 = 0, best = -1, cut = 0.5;
  for (int i = 0; i + 1 < n; ++i) {
    w0 += hist[i];
    s0 += hist[i] * (i + 0.5);
    const double w1 = total - w0;
    if (w0 <= 0 || w1 <= 0) continue;
    const double m0 = s0 / w0, m1 = (sum - s0) / w1;
    const double between = w0 * w1 * (m0 - m1) * (m0 - m1);
    if (between > best) {
      best = between;
      cut = (i + 1.0) / n;
    }
  }
  return cut;
}

}  // namespace

void SegmentNormals(const OrganizedCloud& cloud, const PlaneParams& p,
                    const Eigen::Vector3d* up_hint_C, NormalsWork& w, Segmentation& seg) {
  const int W = cloud.width, H = cloud.height;
  const size_t N = cloud.points_C.size();
  seg.regions.clear();
  seg.pixel_region.assign(N, -1);
  w.up_C = Eigen::Vector3d::Zero();
  w.threshold = 0;
  // 1. Integral images of the point sums (PCL's covariance integral image, organized fast
  //    path): count, x, y, z, xx, xy, xz, yy, yz, zz.
  const int IW = W + 1;
  w.integral.assign(static_cast<size_t>(IW) * (H + 1), {});
  for (int v = 0; v < H; ++v) {
    std::array<double, 10> row{};
    for (int u = 0; u < W; ++u) {
      const Eigen::Vector3f& q = cloud.points_C[static_cast<size_t>(v) * W + u];
      if (std::isfinite(q.z())) {
        const double x = q.x(), y = q.y(), z = q.z();
        const double add[10] = {1, x, y, z, x * x, x * y, x * z, y * y, y * z, z * z};
        for (int k = 0; k < 10; ++k) row[k] += add[k];
      }
      auto& dst = w.integral[static_cast<size_t>(v + 1) * IW + u + 1];
      const auto& above = w.integral[static_cast<size_t>(v) * IW + u + 1];
      for (int k = 0; k < 10; ++k) dst[k] = above[k] + row[k];
    }
  }
  // 2. Normals: the covariance over a window of about the search radius, smallest
  //    eigenvector, facing the camera. Curved or torn neighbourhoods (edges) get none.
  w.normal_C.assign(N, Eigen::Vector3f::Zero());
  w.kind.assign(N, 0);
  const double fx = cloud.intrinsics.fx;
  for (int v = 0; v < H; ++v) {
    for (int u = 0; u < W; ++u) {
      const size_t i = static_cast<size_t>(v) * W + u;
      const Eigen::Vector3f& q = cloud.points_C[i];
      if (!std::isfinite(q.z())) continue;
      const int r = std::clamp(static_cast<int>(std::lround(p.normal_radius_m * fx / q.z())), 1, 6);
      const int u0 = std::max(0, u - r), u1 = std::min(W, u + r + 1);
      const int v0 = std::max(0, v - r), v1 = std::min(H, v + r + 1);
      const auto& a = w.integral[static_cast<size_t>(v0) * IW + u0];
      const auto& b = w.integral[static_cast<size_t>(v0) * IW + u1];
      const auto& c = w.integral[static_cast<size_t>(v1) * IW + u0];
      const auto& d = w.integral[static_cast<size_t>(v1) * IW + u1];
      double s[10];
      for (int k = 0; k < 10; ++k) s[k] = d[k] - b[k] - c[k] + a[k];
      if (s[0] < 6) continue;
      const Eigen::Vector3d m(s[1] / s[0], s[2] / s[0], s[3] / s[0]);
      Eigen::Matrix3d C;
      C << s[4] / s[0], s[5] / s[0], s[6] / s[0], 0, s[7] / s[0], s[8] / s[0], 0, 0, s[9] / s[0];
      C(1, 0) = C(0, 1);
      C(2, 0) = C(0, 2);
      C(2, 1) = C(1, 2);
      C -= m * m.transpose();
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
      es.computeDirect(C);
      const Eigen::Vector3d ev = es.eigenvalues();
      if (ev.sum() <= 0 || ev(0) / ev.sum() > p.normal_max_curvature) continue;
      Eigen::Vector3d n = es.eigenvectors().col(0);
      if (n.dot(q.cast<double>()) > 0) n = -n;
      w.normal_C[i] = n.cast<float>();
      w.kind[i] = 255;  // has a normal; its kind is set below
    }
  }
  // 3. Up: from the attitude sensor, else the mean of the normals near the image's up (-y of
  //    C), refined once.
  Eigen::Vector3d up = up_hint_C ? *up_hint_C : Eigen::Vector3d(0, -1, 0);
  if (!up_hint_C) {
    for (int pass = 0; pass < 2; ++pass) {
      Eigen::Vector3d acc = Eigen::Vector3d::Zero();
      const double cmin = pass == 0 ? std::cos(30 * M_PI / 180) : std::cos(10 * M_PI / 180);
      for (size_t i = 0; i < N; ++i) {
        if (w.kind[i] && w.normal_C[i].cast<double>().dot(up) > cmin)
          acc += w.normal_C[i].cast<double>();
      }
      if (acc.norm() < 1e-9) return;  // nothing faces up: tilt unknown downstream
      up = acc.normalized();
    }
  }
  w.up_C = up;
  // 4. The vertical component |n . up| against an adaptive threshold (Otsu between the level
  //    surfaces and the rest, kept within 5..25 deg of level); vertical within vertical_deg.
  std::vector<double> hist(100, 0.0);
  for (size_t i = 0; i < N; ++i) {
    if (!w.kind[i]) continue;
    const double c = std::abs(w.normal_C[i].cast<double>().dot(up));
    hist[std::min(99, static_cast<int>(c * 100))] += 1;
  }
  const double t_h = std::clamp(Otsu(hist), std::cos(25 * M_PI / 180), std::cos(5 * M_PI / 180));
  const double t_v = std::sin(p.normal_vertical_deg * M_PI / 180);
  w.threshold = t_h;
  for (size_t i = 0; i < N; ++i) {
    if (!w.kind[i]) continue;
    const double c = std::abs(w.normal_C[i].cast<double>().dot(up));
    w.kind[i] = c >= t_h ? 1 : c <= t_v ? 2 : 3;  // level, vertical, tilted
  }
  // 4b. The guide paper's wall step (normal_wall_products): vertical pixels parted by the
  //     product of their normal's forward and sideways components in the levelled frame,
  //     n_f n_s = sin(2a) / 2 for a wall facing a: facing one diagonal (> 0.25), the other
  //     (< -0.25), else the camera (|n_f| > |n_s|) or the side. Walls then grow by plane
  //     alone within one part.
  if (p.normal_wall_products) {
    Eigen::Vector3d fwd = Eigen::Vector3d::UnitZ() - up * up.z();
    if (fwd.norm() < 1e-6) fwd = Eigen::Vector3d::UnitX() - up * up.x();
    fwd.normalize();
    const Eigen::Vector3d side = up.cross(fwd);
    for (size_t i = 0; i < N; ++i) {
      if (w.kind[i] != 2) continue;
      const Eigen::Vector3d n = w.normal_C[i].cast<double>();
      const double nf = n.dot(fwd), ns = n.dot(side), h = std::hypot(nf, ns);
      if (h < 1e-6) continue;
      const double prod = nf * ns / (h * h);
      w.kind[i] = prod > 0.25 ? 4 : prod < -0.25 ? 5 : std::abs(nf) > std::abs(ns) ? 6 : 2;
    }
  }
  // 5. Regions grown in the image among pixels of one kind: level ones at one height, vertical
  //    ones facing one way on one plane, tilted ones with one normal.
  const double cos_wall = std::cos(15 * M_PI / 180), cos_tilt = std::cos(8 * M_PI / 180);
  const size_t min_px = std::max<size_t>(30, N / 2000);
  w.stack.clear();
  w.members.clear();
  for (size_t s0 = 0; s0 < N; ++s0) {
    if (w.kind[s0] == 0 || seg.pixel_region[s0] != -1) continue;
    const int id = static_cast<int>(seg.regions.size());
    const uint8_t kind = w.kind[s0];
    Sums sums;
    Eigen::Vector3d nsum = Eigen::Vector3d::Zero();
    w.members.clear();
    w.stack.assign(1, static_cast<int>(s0));
    seg.pixel_region[s0] = id;
    while (!w.stack.empty()) {
      const int i = w.stack.back();
      w.stack.pop_back();
      const Eigen::Vector3d q = cloud.points_C[i].cast<double>();
      sums.Add(q);
      nsum += w.normal_C[i].cast<double>();
      w.members.push_back(i);
      const Eigen::Vector3d nm = nsum.normalized();
      const Eigen::Vector3d mean = sums.s / sums.n;
      const int u = i % W, v = i / W;
      const int nb[4] = {u > 0 ? i - 1 : -1, u + 1 < W ? i + 1 : -1, v > 0 ? i - W : -1,
                         v + 1 < H ? i + W : -1};
      for (int j : nb) {
        if (j < 0 || w.kind[j] != kind || seg.pixel_region[j] != -1) continue;
        const Eigen::Vector3d qj = cloud.points_C[j].cast<double>();
        const Eigen::Vector3d nj = w.normal_C[j].cast<double>();
        const double tol = std::max(0.02, 3 * SensorSigma(qj.z()));
        bool ok = false;
        if (kind == 1) {
          ok = std::abs((qj - mean).dot(up)) < tol;  // one height
        } else if (kind == 2 && !p.normal_wall_products) {
          ok = nj.dot(nm) > cos_wall && std::abs((qj - mean).dot(nm)) < tol;  // one wall
        } else if (kind == 2 || kind >= 4) {
          ok = std::abs((qj - mean).dot(nm)) < tol;  // one wall of one product part
        } else {
          ok = nj.dot(nm) > cos_tilt && std::abs((qj - mean).dot(nm)) < tol;
        }
        if (!ok) continue;
        seg.pixel_region[j] = id;
        w.stack.push_back(j);
      }
    }
    if (w.members.size() < min_px) {
      for (int i : w.members) seg.pixel_region[i] = -2;  // tried: too small, no region
      continue;
    }
    seg.regions.push_back(sums);
  }
  for (auto& r : seg.pixel_region) r = std::max(r, -1);
}

namespace {

class NormalsSegmenter final : public PlaneSegmenter {
 public:
  explicit NormalsSegmenter(const PlaneParams& p) : p_(p) {}
  void Segment(const OrganizedCloud& cloud, const Eigen::Vector3d* up_C,
               Segmentation& seg) override {
    SegmentNormals(cloud, p_, up_C, work_, seg);
  }

 private:
  PlaneParams p_;
  NormalsWork work_;
};

}  // namespace

std::unique_ptr<PlaneSegmenter> MakeNormalsSegmenter(const PlaneParams& p) {
  return std::make_unique<NormalsSegmenter>(p);
}

}  // namespace wayfind::stack::internal

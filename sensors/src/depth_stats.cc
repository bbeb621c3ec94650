#include "wayfind/sensors/depth_stats.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <sstream>
#include <vector>

namespace wayfind::sensors {
namespace {

double Z(const DepthImage& d, int u, int v) { return d.at(u, v) * 1e-3; }

void Residuals(const DepthImage& d, int P, DepthStats& s) {
  double sxx = 0, sx = 0, sy = 0, nres = 0;
  double bm2 = 0;
  int nb = 0;
  std::vector<double> r(static_cast<size_t>(P) * P);
  for (int v0 = 0; v0 + P <= d.height; v0 += P) {
    for (int u0 = 0; u0 + P <= d.width; u0 += P) {
      Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
      Eigen::Vector3d b = Eigen::Vector3d::Zero();
      int n = 0;
      for (int v = v0; v < v0 + P; ++v) {
        for (int u = u0; u < u0 + P; ++u) {
          const double z = Z(d, u, v);
          if (z <= 0) continue;
          const Eigen::Vector3d x(u - u0, v - v0, 1.0);
          A += x * x.transpose();
          b += x / z;
          ++n;
        }
      }
      if (n < P * P) continue;  // every pixel read
      const Eigen::Vector3d c = A.ldlt().solve(b);
      bool ok = true;
      double ss = 0;
      for (int v = 0; v < P && ok; ++v) {
        for (int u = 0; u < P; ++u) {
          const double w = c[0] * u + c[1] * v + c[2];
          const double z = Z(d, u0 + u, v0 + v);
          if (!(w > 0)) {
            ok = false;
            break;
          }
          const double e = z - 1.0 / w;
          if (std::abs(e) > 0.05 * z) ok = false;
          r[static_cast<size_t>(v) * P + u] = e;
          ss += e * e;
        }
      }
      if (!ok || ss <= 0) continue;
      // No outlier either (a mixed pixel at an edge): every residual within 6 times the rms.
      const double rms = std::sqrt(ss / (P * P));
      for (int i = 0; i < P * P && ok; ++i) ok = std::abs(r[i]) <= 6 * rms;
      if (!ok) continue;
      ++s.patches;
      for (int v = 0; v < P; ++v) {
        for (int u = 0; u < P; ++u) {
          const double e = r[static_cast<size_t>(v) * P + u];
          sxx += e * e;
          if (u + 1 < P) sx += e * r[static_cast<size_t>(v) * P + u + 1];
          if (v + 1 < P) sy += e * r[static_cast<size_t>(v + 1) * P + u];
        }
      }
      nres += P * P;
      for (int bv = 0; bv + 8 <= P; bv += 8) {
        for (int bu = 0; bu + 8 <= P; bu += 8) {
          double m = 0;
          for (int v = bv; v < bv + 8; ++v) {
            for (int u = bu; u < bu + 8; ++u) m += r[static_cast<size_t>(v) * P + u];
          }
          m /= 64;
          bm2 += m * m;
          ++nb;
        }
      }
    }
  }
  if (s.patches == 0 || sxx <= 0) return;
  const double per_row = static_cast<double>(P - 1) / P;
  s.corr_x = sx / (sxx * per_row);
  s.corr_y = sy / (sxx * per_row);
  s.share_8x8 = std::sqrt((bm2 / nb) / (sxx / nres));
}

void FloorReach(const DepthImage& d, const Intrinsics& k, uint64_t seed, DepthStats& s) {
  std::vector<Eigen::Vector3d> pts;
  for (int v = d.height / 2; v < d.height; v += 2) {
    for (int u = 0; u < d.width; u += 2) {
      const double z = Z(d, u, v);
      if (z > 0 && z < 4.0) pts.emplace_back((u - k.cx) / k.fx * z, (v - k.cy) / k.fy * z, z);
    }
  }
  if (pts.size() < 100) return;
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<size_t> pick(0, pts.size() - 1);
  Eigen::Vector3d best_n = Eigen::Vector3d::Zero();
  double best_d = 0;
  size_t best = 0;
  for (int it = 0; it < 300; ++it) {
    const Eigen::Vector3d &a = pts[pick(rng)], &b = pts[pick(rng)], &c = pts[pick(rng)];
    Eigen::Vector3d n = (b - a).cross(c - a);
    if (n.norm() < 1e-9) continue;
    n.normalize();
    if (n.y() > 0) n = -n;  // facing the camera's up (-y)
    if (-n.y() < std::cos(M_PI / 4)) continue;
    const double off = -n.dot(a);  // n.p + off = 0; camera above: off > 0
    if (off <= 0.2) continue;
    size_t in = 0;
    for (const auto& p : pts) in += std::abs(n.dot(p) + off) < 0.02 + 0.01 * p.z();
    if (in > best) {
      best = in;
      best_n = n;
      best_d = off;
    }
  }
  if (best < pts.size() / 10) return;
  s.floor_found = true;
  std::array<int, 5> hit{};
  for (int v = 0; v < d.height; ++v) {
    for (int u = 0; u < d.width; ++u) {
      const Eigen::Vector3d ray((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
      const double den = best_n.dot(ray);
      if (den >= -1e-6) continue;  // the ray never meets the floor
      const double zf = best_d / -den;
      const auto& B = DepthStats::kFloorBins;
      if (zf < B.front() || zf >= B.back()) continue;
      const double z = Z(d, u, v);
      const bool on = z > 0 && std::abs(z - zf) < std::max(0.05, 0.06 * zf);
      if (z > 0 && !on) continue;  // something else in the way (or beyond): not the floor
      int bin = 0;
      while (zf >= B[bin + 1]) ++bin;
      ++s.floor_pixels[bin];
      hit[bin] += on;
    }
  }
  for (int i = 0; i < 5; ++i) {
    s.floor_valid[i] = s.floor_pixels[i] ? static_cast<double>(hit[i]) / s.floor_pixels[i] : 0;
  }
}

void DeadBands(const DepthImage& d, DepthStats& s) {
  auto dead = [&](int u) {
    int n = 0;
    for (int v = 0; v < d.height; ++v) n += d.at(u, v) > 0;
    return n < d.height / 100 + 1;
  };
  while (s.dead_left_px < d.width / 4 && dead(s.dead_left_px)) ++s.dead_left_px;
  while (s.dead_right_px < d.width / 4 && dead(d.width - 1 - s.dead_right_px)) ++s.dead_right_px;
}

struct Crossing {
  int col;      // the column of the near side's boundary pixel
  bool shadow;  // far on the left, near on the right (the shadow side)
};

void Edges(const DepthImage& d, const Intrinsics& k, double baseline, DepthStats& s) {
  const int W = d.width;
  int gaps = 0, drops = 0, mixed = 0, crossings = 0;
  double width_sum = 0;
  int width_n = 0;
  std::vector<std::vector<Crossing>> rows(d.height);
  std::vector<double> z(W);
  std::vector<char> stable(W);
  for (int v = 0; v < d.height; ++v) {
    for (int u = 0; u < W; ++u) z[u] = Z(d, u, v);
    for (int u = 0; u < W; ++u) {
      const bool l = u > 0 && z[u - 1] > 0 && std::abs(z[u] - z[u - 1]) < 0.02 * z[u];
      const bool r = u + 1 < W && z[u + 1] > 0 && std::abs(z[u + 1] - z[u]) < 0.02 * z[u];
      stable[u] = z[u] > 0 && l && r;
    }
    int prev = -1;
    for (int u = s.dead_left_px; u < W - s.dead_right_px; ++u) {
      if (!stable[u]) continue;
      if (prev >= 0 && u - prev > 1 && u - prev <= 40) {
        const double z1 = z[prev], z2 = z[u];
        const double jump = std::abs(z2 - z1);
        if (jump > 0.1 * std::max(z1, z2)) {
          int zeros = 0, mid = 0;
          const double lo = std::min(z1, z2) + 0.05 * jump, hi = std::max(z1, z2) - 0.05 * jump;
          for (int x = prev + 1; x < u; ++x) {
            zeros += z[x] <= 0;
            mid += z[x] > lo && z[x] < hi;
          }
          const bool shadow = z1 > z2;
          ++crossings;
          mixed += mid;
          if (shadow) {
            ++s.shadow_edges;
            if (zeros > 0) {
              ++gaps;
              const double geo = k.fx * baseline * (1.0 / z2 - 1.0 / z1);
              if (geo >= 2) {
                width_sum += zeros / geo;
                ++width_n;
              }
            }
          } else {
            ++s.right_edges;
            drops += zeros > 0;
          }
          rows[v].push_back({shadow ? u : prev, shadow});
        }
      }
      prev = u;
    }
  }
  s.shadow_gap_share = s.shadow_edges ? static_cast<double>(gaps) / s.shadow_edges : 0;
  s.shadow_gap_width = width_n ? width_sum / width_n : 0;
  s.right_dropout_share = s.right_edges ? static_cast<double>(drops) / s.right_edges : 0;
  s.mixed_per_crossing = crossings ? static_cast<double>(mixed) / crossings : 0;
  // Chains of crossings of one kind from row to row (within 3 px), at least 20 rows long.
  std::vector<std::vector<char>> used(d.height);
  for (int v = 0; v < d.height; ++v) used[v].assign(rows[v].size(), 0);
  double var_sum = 0, cov_sum = 0, var_n = 0, cov_n = 0;
  for (int v = 0; v < d.height; ++v) {
    for (size_t i = 0; i < rows[v].size(); ++i) {
      if (used[v][i]) continue;
      std::vector<double> col{static_cast<double>(rows[v][i].col)};
      used[v][i] = 1;
      const bool kind = rows[v][i].shadow;
      int c = rows[v][i].col;
      for (int y = v + 1; y < d.height; ++y) {
        int found = -1;
        for (size_t j = 0; j < rows[y].size(); ++j) {
          if (!used[y][j] && rows[y][j].shadow == kind && std::abs(rows[y][j].col - c) <= 3) {
            found = static_cast<int>(j);
            break;
          }
        }
        if (found < 0) break;
        used[y][found] = 1;
        c = rows[y][found].col;
        col.push_back(c);
      }
      if (col.size() < 20) continue;
      // Line fit c = a t + b, then the residuals' spread and lag-1 correlation.
      const double n = static_cast<double>(col.size());
      double st = 0, sc = 0, stt = 0, stc = 0;
      for (size_t t = 0; t < col.size(); ++t) {
        st += t;
        sc += col[t];
        stt += static_cast<double>(t) * t;
        stc += t * col[t];
      }
      const double a = (n * stc - st * sc) / (n * stt - st * st), b = (sc - a * st) / n;
      std::vector<double> e(col.size());
      for (size_t t = 0; t < col.size(); ++t) e[t] = col[t] - (a * t + b);
      for (size_t t = 0; t < e.size(); ++t) {
        var_sum += e[t] * e[t];
        var_n += 1;
        if (t + 1 < e.size()) {
          cov_sum += e[t] * e[t + 1];
          cov_n += 1;
        }
      }
      ++s.edge_chains;
    }
  }
  if (var_n > 0 && var_sum > 0) {
    s.wander_px = std::sqrt(var_sum / var_n);
    s.wander_corr = (cov_sum / cov_n) / (var_sum / var_n);
  }
}

}  // namespace

DepthStats MeasureDepthStats(const DepthImage& depth, const Intrinsics& k,
                             const DepthStatsOptions& o) {
  DepthStats s;
  if (depth.empty() || depth.width < 16 || depth.height < 16) return s;
  size_t valid = 0, far = 0;
  for (uint16_t mm : depth.mm) {
    valid += mm > 0;
    far += mm > 4500;
    s.max_depth_m = std::max(s.max_depth_m, mm * 1e-3);
  }
  s.valid_share = static_cast<double>(valid) / depth.mm.size();
  s.beyond_4_5m = valid ? static_cast<double>(far) / valid : 0;
  Residuals(depth, std::max(8, o.patch_px / 8 * 8), s);
  FloorReach(depth, k, o.seed, s);
  DeadBands(depth, s);
  Edges(depth, k, o.baseline_m, s);
  return s;
}

std::string DepthStatsJson(const DepthStats& s) {
  std::ostringstream j;
  char buf[64];
  auto num = [&](double x) {
    std::snprintf(buf, sizeof(buf), "%.4f", std::isfinite(x) ? x : 0.0);
    return std::string(buf);
  };
  j << "{\"patches\": " << s.patches << ", \"corr_x\": " << num(s.corr_x)
    << ", \"corr_y\": " << num(s.corr_y) << ", \"share_8x8\": " << num(s.share_8x8)
    << ", \"valid_share\": " << num(s.valid_share) << ", \"beyond_4_5m\": " << num(s.beyond_4_5m)
    << ", \"max_depth_m\": " << num(s.max_depth_m)
    << ", \"floor_found\": " << (s.floor_found ? "true" : "false") << ", \"floor_valid\": {";
  for (int i = 0; i < 5; ++i) {
    std::snprintf(buf, sizeof(buf), "\"%g-%g\"", DepthStats::kFloorBins[i],
                  DepthStats::kFloorBins[i + 1]);
    j << (i ? ", " : "") << buf << ": ";
    if (s.floor_pixels[i] > 0) {
      j << num(s.floor_valid[i]);
    } else {
      j << "null";
    }
  }
  j << "}, \"dead_left_px\": " << s.dead_left_px << ", \"dead_right_px\": " << s.dead_right_px
    << ", \"shadow_edges\": " << s.shadow_edges << ", \"right_edges\": " << s.right_edges
    << ", \"shadow_gap_share\": " << num(s.shadow_gap_share)
    << ", \"shadow_gap_width\": " << num(s.shadow_gap_width)
    << ", \"right_dropout_share\": " << num(s.right_dropout_share)
    << ", \"mixed_per_crossing\": " << num(s.mixed_per_crossing)
    << ", \"edge_chains\": " << s.edge_chains << ", \"wander_px\": " << num(s.wander_px)
    << ", \"wander_corr\": " << num(s.wander_corr) << "}";
  return j.str();
}

std::string DepthStatsText(const DepthStats& s) {
  std::ostringstream t;
  t.setf(std::ios::fixed);
  t.precision(3);
  t << "residual noise   " << s.patches << " patches: neighbour correlation x " << s.corr_x << " y "
    << s.corr_y << ", 8x8 means keep " << s.share_8x8 << " of the sigma\n";
  t << "readings         " << s.valid_share << " of pixels, " << s.beyond_4_5m
    << " of them beyond 4.5 m, farthest " << s.max_depth_m << " m\n";
  t << "floor reach      ";
  if (!s.floor_found) {
    t << "no floor plane found\n";
  } else {
    for (int i = 0; i < 5; ++i) {
      t << DepthStats::kFloorBins[i] << "-" << DepthStats::kFloorBins[i + 1] << " m: ";
      if (s.floor_pixels[i] > 0) {
        t << s.floor_valid[i];
      } else {
        t << "-";
      }
      t << (i < 4 ? ", " : "\n");
    }
  }
  t << "dead bands       left " << s.dead_left_px << " px, right " << s.dead_right_px << " px\n";
  t << "edges            shadow side " << s.shadow_edges << " (gap in " << s.shadow_gap_share
    << ", gap width " << s.shadow_gap_width << " of geometric), other side " << s.right_edges
    << " (dropout in " << s.right_dropout_share << "), mixed pixels per crossing "
    << s.mixed_per_crossing << "\n";
  t << "edge wander      " << s.edge_chains << " edges over 20+ rows: " << s.wander_px
    << " px, row-to-row correlation " << s.wander_corr << "\n";
  return t.str();
}

}  // namespace wayfind::sensors

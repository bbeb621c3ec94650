#include "color_floor.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "wayfind/stack/report.h"

namespace wayfind::stack {
namespace {

// The infinite line through a segment, clipped to the image rectangle.
bool ExtendToBorders(const cv::Vec4i& l, int w, int h, cv::Point& a, cv::Point& b) {
  const double x1 = l[0], y1 = l[1], dx = l[2] - l[0], dy = l[3] - l[1];
  if (dx == 0 && dy == 0) return false;
  std::vector<cv::Point2d> pts;
  auto add = [&](double x, double y) {
    if (x >= -0.5 && x <= w - 0.5 && y >= -0.5 && y <= h - 0.5) pts.emplace_back(x, y);
  };
  if (dx != 0) {
    add(0, y1 + (0 - x1) * dy / dx);
    add(w - 1, y1 + (w - 1 - x1) * dy / dx);
  }
  if (dy != 0) {
    add(x1 + (0 - y1) * dx / dy, 0);
    add(x1 + (h - 1 - y1) * dx / dy, h - 1);
  }
  if (pts.size() < 2) return false;
  auto far = std::max_element(pts.begin(), pts.end(), [&](const auto& p, const auto& q) {
    return cv::norm(p - pts[0]) < cv::norm(q - pts[0]);
  });
  a = cv::Point(cvRound(pts[0].x), cvRound(pts[0].y));
  b = cv::Point(cvRound(far->x), cvRound(far->y));
  return true;
}

}  // namespace

struct ColorFloorOutput::Work {
  cv::Mat seed, obstacle, below, rgb, filt, hsv, gray, seed_v, seed_hs, backproj, image_seed, tmp,
      edges, regions, cuts, flat, marks, bgr, region_mask, h, m;
  cv::Mat close_kernel = cv::getStructuringElement(cv::MORPH_RECT, {3, 3});
  std::vector<cv::Vec4i> lines;
  std::vector<uint8_t> range_floor, layout_floor;
  struct Acc {
    int px = 0, range_seed = 0, image_seed = 0, obst = 0, below = 0;
  };
  std::vector<Acc> acc;
  std::vector<uint8_t> is_floor;
};

// d) Regions: polygons from Canny + probabilistic Hough lines extended to the borders, or
//    watershed from the Canny marks when the lines are too few, too many or bunched. Returns
//    the number of regions in w.regions (ids 1..n; <= 0 boundary).
namespace {

// The intensity histogram of the lighting test (formula 3) and its hue-saturation partner.
constexpr int vbins = 32, hbins = 30, sbins = 32;
constexpr float vr[] = {0, 256};
constexpr int v_ch[] = {2};

int Regions(const ColorFloorParams& p, int lw, int lh, ColorFloorOutput::Work& w,
            ColorFloorOutput& out) {
  const cv::Mat& gray = w.gray;
  const cv::Mat& filt = w.filt;
  cv::Mat& edges = w.edges;
  cv::Canny(gray, edges, p.canny_low, p.canny_high);
  std::vector<cv::Vec4i>& lines = w.lines;
  cv::HoughLinesP(edges, lines, 1, CV_PI / 180, p.hough_votes,
                  std::max(8.0, p.hough_min_length_frac * lw), 3);
  int blocks[16] = {};
  for (const auto& l : lines) {
    for (int e = 0; e < 3; ++e) {  // ends and middle
      const double x = e == 2 ? 0.5 * (l[0] + l[2]) : l[2 * e];
      const double y = e == 2 ? 0.5 * (l[1] + l[3]) : l[2 * e + 1];
      blocks[std::clamp(static_cast<int>(4 * y / lh), 0, 3) * 4 +
             std::clamp(static_cast<int>(4 * x / lw), 0, 3)] = 1;
    }
  }
  out.lines = static_cast<int>(lines.size());
  for (int b : blocks) out.spread += b / 16.0;
  cv::Mat& regions = w.regions;  // CV_32S region ids, <= 0 = boundary
  int nregions = 0;
  if (out.lines >= p.min_lines && out.lines <= p.max_lines && out.spread >= p.min_spread) {
    out.method = "polygonal";
    cv::Mat& cuts = w.cuts;
    cuts.create(lh, lw, CV_8U);
    cuts.setTo(0);
    for (const auto& l : lines) {
      cv::Point a, b;
      if (ExtendToBorders(l, lw, lh, a, b)) cv::line(cuts, a, b, 255, 1, cv::LINE_8);
    }
    cv::compare(cuts, 0, w.flat, cv::CMP_EQ);
    nregions = cv::connectedComponents(w.flat, regions, 4, CV_32S);
    // Pixels on a cut belong to no polygon: give them id 0 (boundary).
  } else {
    out.method = "watershed";
    cv::compare(edges, 0, w.flat, cv::CMP_EQ);
    cv::erode(w.flat, w.flat, cv::Mat(), cv::Point(-1, -1), 2);
    nregions = cv::connectedComponents(w.flat, regions, 8, CV_32S);
    cv::cvtColor(filt, w.bgr, cv::COLOR_RGB2BGR);
    cv::watershed(w.bgr, regions);
  }

  return nregions;
}

// Regions holding floor seeds (range, or colour seeds whose region passes the lighting test)
// and no range obstacle become floor: w.is_floor per region.
void FloorRegions(const ColorFloorParams& p, int nregions, ColorFloorOutput::Work& w) {
  const cv::Mat &regions = w.regions, &seed = w.seed, &image_seed = w.image_seed,
                &obstacle = w.obstacle, &below = w.below, &hsv = w.hsv, &seed_v = w.seed_v;
  const int lh = regions.rows, lw = regions.cols;
  using Acc = ColorFloorOutput::Work::Acc;
  std::vector<Acc>& acc = w.acc;
  acc.assign(static_cast<size_t>(nregions) + 1, Acc{});
  for (int v = 0; v < lh; ++v) {
    const int* rr = regions.ptr<int>(v);
    for (int u = 0; u < lw; ++u) {
      const int r = rr[u];
      if (r <= 0 || r > nregions) continue;
      Acc& a = acc[r];
      ++a.px;
      a.range_seed += seed.at<uint8_t>(v, u) != 0;
      a.image_seed += image_seed.at<uint8_t>(v, u) != 0;
      a.obst += obstacle.at<uint8_t>(v, u) != 0;
      a.below += below.at<uint8_t>(v, u) != 0;
    }
  }
  std::vector<uint8_t>& is_floor = w.is_floor;
  is_floor.assign(acc.size(), 0);
  for (int r = 1; r <= nregions; ++r) {
    const Acc& a = acc[r];
    if (a.px == 0 || a.obst > p.max_obstacle_share * a.px || a.below < 0.9 * a.px) continue;
    bool floor = a.range_seed >= 1;
    if (!floor && a.image_seed >= std::max(3.0, p.min_image_seed_share * a.px)) {
      cv::compare(regions, r, w.region_mask, cv::CMP_EQ);
      const float* v_ranges[] = {vr};
      cv::calcHist(&hsv, 1, v_ch, w.region_mask, w.h, 1, &vbins, v_ranges);
      floor = cv::compareHist(w.h, seed_v, cv::HISTCMP_CORREL) >= p.lighting_min;  // formula 3
    }
    is_floor[r] = floor;
  }
}

}  // namespace

namespace {

// The floor's layout on the ground: in bins of 0.25 m ahead, how far it reaches to either
// side. A side opens (a junction, a doorway left open) where the floor reaches 0.25 m (plus
// 3 cm a metre ahead) or more beyond that side's wall line in two of the next bins: the opening
// starts where it first passed the line. The wall line is the farthest of the range's wall planes
// along that side; without one the side is not judged (a hall). Seen down the middle of a corridor,
// an opening's floor hides behind the wall ends and barely passes the line: only an off-centre view
// or a wide opening shows it. Also how far the floor runs unbroken down a lane 0.8 m wide straight
// ahead (`lane_m`): to two bins running of the lane where half of what is seen is not floor (bins
// the view does not reach are skipped).
void FindJunction(const std::vector<uint8_t>& floor, const std::vector<float>& gx,
                  const std::vector<float>& gy, const float wall_line[2], double& junction_m,
                  int& sides, double& lane_m) {
  constexpr double kBin = 0.25;
  constexpr int kBins = 48;  // 12 m
  constexpr float kWiden = 0.25f, kLane = 0.4f;
  std::array<float, kBins> ext[2], view[2];
  std::array<int, kBins> lane_seen, lane_floor;
  lane_seen.fill(0);
  lane_floor.fill(0);
  for (int k = 0; k < 2; ++k) {
    ext[k].fill(-1.0f);
    view[k].fill(-1.0f);
  }
  for (size_t i = 0; i < floor.size(); ++i) {
    if (std::isnan(gx[i]) || gx[i] <= 0) continue;
    const int b = static_cast<int>(gx[i] / kBin);
    if (b >= kBins) continue;
    const int k = gy[i] > 0 ? 0 : 1;
    const float y = std::abs(gy[i]);
    view[k][b] = std::max(view[k][b], y);
    if (floor[i]) ext[k][b] = std::max(ext[k][b], y);
    if (y < kLane) {
      ++lane_seen[b];
      lane_floor[b] += floor[i] != 0;
    }
  }
  lane_m = 0;
  int gap = 0;
  for (int b = 0; b < kBins; ++b) {
    if (lane_seen[b] == 0) continue;
    if (lane_floor[b] * 2 < lane_seen[b]) {  // half the lane there is not floor
      // Nearer than 1 m the floor may be out of the view's bottom; one bin alone is a gap in
      // the segmentation, two running are something across the way.
      if (b * kBin >= 1.0 && ++gap == 2) break;
      continue;
    }
    gap = 0;
    lane_m = (b + 1) * kBin;
  }
  junction_m = -1;
  sides = 0;
  for (int b = 0; b < kBins; ++b) {
    int found = 0;
    double at = 1e9;
    for (int k = 0; k < 2; ++k) {
      const float run = wall_line[k];  // the side's wall line (< 0: no wall seen there)
      if (run < 0) continue;
      // Farther, a little of a wall's foot taken for floor projects well past its line: the
      // margin grows with the distance.
      const float widen = kWiden + 0.03f * static_cast<float>(b * kBin);
      if (ext[k][b] < run + widen) continue;
      bool again = false;
      for (int q = b + 1; q <= b + 2 && q < kBins; ++q) again = again || ext[k][q] >= run + widen;
      if (!again) continue;
      int start = b;
      while (start > 0 && start > b - 3 && ext[k][start - 1] > run + 0.05f) --start;
      found |= 1 << k;
      at = std::min(at, start * kBin);
    }
    if (found) {
      junction_m = at;
      sides = found;
      return;
    }
  }
}

}  // namespace

void ExpandFloorByColor(const sensors::ColorImage& color, const std::vector<uint8_t>& labels,
                        int lw, int lh, int s, const sensors::Intrinsics& k,
                        const Eigen::Matrix3d& R_GC, double camera_height_m,
                        const std::vector<Plane>& planes, const ColorFloorParams& p,
                        ColorFloorOutput& out) {
  const size_t n = static_cast<size_t>(lw) * lh;
  out.mask.assign(n, 0);
  out.reach.assign(n, -1.0);
  out.gx.assign(n, std::numeric_limits<float>::quiet_NaN());
  out.gy.assign(n, std::numeric_limits<float>::quiet_NaN());
  out.method.clear();
  out.lines = 0;
  out.spread = 0;
  if (!out.work) out.work = std::make_shared<ColorFloorOutput::Work>();
  ColorFloorOutput::Work& w = *out.work;
  auto finish = [&] {
    out.far_m = out.range_far_m = 0;
    for (size_t i = 0; i < n; ++i) {
      if (!out.mask[i] || out.reach[i] < 0) continue;
      out.far_m = std::max(out.far_m, out.reach[i]);
      if (labels[i] == static_cast<uint8_t>(Label::kFloor))
        out.range_far_m = std::max(out.range_far_m, out.reach[i]);
    }
    // Each side's wall line: the farthest range wall plane along it (facing across, 0.8 m or
    // more long, within 3 m).
    float wall_line[2] = {-1.0f, -1.0f};
    for (const auto& pl : planes) {
      if (pl.cls != Label::kWall || std::abs(pl.normal_G.y()) < 0.9 ||
          pl.max_G.x() - pl.min_G.x() < 0.8 || std::abs(pl.centroid_G.y()) > 3.0)
        continue;
      const int k = pl.centroid_G.y() > 0 ? 0 : 1;
      wall_line[k] = std::max(wall_line[k], static_cast<float>(std::abs(pl.centroid_G.y())));
    }
    // The layout from the range floor and the colour's where the range has no reading (a
    // region may hold a few range obstacle pixels: the foot of a wall must not widen it).
    w.range_floor.resize(n);
    w.layout_floor.resize(n);
    for (size_t i = 0; i < n; ++i) {
      w.range_floor[i] = labels[i] == static_cast<uint8_t>(Label::kFloor);
      w.layout_floor[i] =
          w.range_floor[i] || (out.mask[i] && labels[i] == static_cast<uint8_t>(Label::kUnknown));
    }
    FindJunction(w.layout_floor, out.gx, out.gy, wall_line, out.junction_m, out.junction_sides,
                 out.lane_m);
    FindJunction(w.range_floor, out.gx, out.gy, wall_line, out.range_junction_m,
                 out.range_junction_sides, out.range_lane_m);
  };
  // Range seeds and range obstacles (anything the range labelled that is not floor).
  cv::Mat &seed = w.seed, &obstacle = w.obstacle, &below = w.below;
  seed.create(lh, lw, CV_8U);
  obstacle.create(lh, lw, CV_8U);
  below.create(lh, lw, CV_8U);
  int seeds = 0;
  for (int v = 0; v < lh; ++v) {
    for (int u = 0; u < lw; ++u) {
      const uint8_t l = labels[static_cast<size_t>(v) * lw + u];
      seed.at<uint8_t>(v, u) = l == static_cast<uint8_t>(Label::kFloor) ? 255 : 0;
      obstacle.at<uint8_t>(v, u) =
          l != static_cast<uint8_t>(Label::kFloor) && l != static_cast<uint8_t>(Label::kUnknown)
              ? 255
              : 0;
      seeds += l == static_cast<uint8_t>(Label::kFloor);
      const Eigen::Vector2d ray = k.PixelRay(u * s, v * s);
      const Eigen::Vector3d d_G = R_GC * Eigen::Vector3d(ray.x(), ray.y(), 1.0);
      below.at<uint8_t>(v, u) =
          d_G.z() < -std::sin(p.horizon_margin_deg * M_PI / 180) * d_G.norm() ? 255 : 0;
      // Near the horizon the distance is ill-conditioned: capped.
      if (below.at<uint8_t>(v, u)) {
        const double t = camera_height_m / -d_G.z();
        out.gx[static_cast<size_t>(v) * lw + u] = static_cast<float>(t * d_G.x());
        out.gy[static_cast<size_t>(v) * lw + u] = static_cast<float>(t * d_G.y());
      }
      if (d_G.z() < 0 && std::abs(std::atan2(d_G.y(), d_G.x())) <= 15 * M_PI / 180) {
        out.reach[static_cast<size_t>(v) * lw + u] =
            std::min(p.max_reach_m, camera_height_m * std::hypot(d_G.x(), d_G.y()) / -d_G.z());
      }
    }
  }
  for (size_t i = 0; i < n; ++i) out.mask[i] = seed.data[i] ? 1 : 0;
  if (seeds < p.min_seed_px || color.empty()) {
    finish();
    return;
  }

  // a) Pyramid mean-shift filtering of the image at the grid's size.
  const cv::Mat rgb_full(color.height, color.width, CV_8UC3,
                         const_cast<uint8_t*>(color.rgb.data()));
  cv::Mat &rgb = w.rgb, &filt = w.filt, &hsv = w.hsv, &gray = w.gray;
  cv::resize(rgb_full, rgb, cv::Size(lw, lh), 0, 0, cv::INTER_AREA);
  cv::pyrMeanShiftFiltering(rgb, filt, p.mean_shift_spatial, p.mean_shift_color,
                            p.mean_shift_levels);
  cv::cvtColor(filt, hsv, cv::COLOR_RGB2HSV);
  cv::cvtColor(filt, gray, cv::COLOR_RGB2GRAY);

  // b) Lighting: the seed's histogram of the intensity channel, compared with formula 3
  //    (correlation) region by region below.
  const float hr[] = {0, 180}, sr[] = {0, 256};
  const float* hs_ranges[] = {hr, sr};
  const int hs_ch[] = {0, 1};
  cv::Mat &seed_v = w.seed_v, &seed_hs = w.seed_hs, &backproj = w.backproj;
  const float* v_ranges[] = {vr};
  cv::calcHist(&hsv, 1, v_ch, seed, seed_v, 1, &vbins, v_ranges);
  // c) Hue: back-projection of the seed's hue-saturation histogram. Intensity is left out, so
  //    shadows and reflections (which change intensity, not hue) do not break the floor.
  const int hs_bins[] = {hbins, sbins};
  cv::calcHist(&hsv, 1, hs_ch, seed, seed_hs, 2, hs_bins, hs_ranges);
  cv::normalize(seed_hs, seed_hs, 0, 255, cv::NORM_MINMAX);
  cv::calcBackProject(&hsv, 1, hs_ch, seed_hs, backproj, hs_ranges);
  cv::Mat& image_seed = w.image_seed;  // hue fits, below the horizon, not range-labelled
  cv::compare(backproj, p.hue_min, image_seed, cv::CMP_GE);
  cv::bitwise_and(image_seed, below, image_seed);
  cv::bitwise_or(obstacle, seed, w.tmp);
  cv::bitwise_not(w.tmp, w.tmp);
  cv::bitwise_and(image_seed, w.tmp, image_seed);

  const int nregions = Regions(p, lw, lh, w, out);
  FloorRegions(p, nregions, w);
  const cv::Mat& regions = w.regions;
  const std::vector<uint8_t>& is_floor = w.is_floor;
  cv::Mat& m = w.m;
  m.create(lh, lw, CV_8U);
  for (int v = 0; v < lh; ++v) {
    const int* rr = regions.ptr<int>(v);
    for (int u = 0; u < lw; ++u) {
      const int r = rr[u];
      m.at<uint8_t>(v, u) =
          (r > 0 && r <= nregions && is_floor[r]) || seed.at<uint8_t>(v, u) ? 255 : 0;
    }
  }
  // Close the one-pixel cuts and boundaries between floor regions.
  cv::morphologyEx(m, m, cv::MORPH_CLOSE, w.close_kernel);
  cv::bitwise_or(below, seed, w.tmp);
  cv::bitwise_and(m, w.tmp, m);
  cv::bitwise_not(obstacle, w.tmp);
  cv::bitwise_and(m, w.tmp, m);
  for (size_t i = 0; i < n; ++i) out.mask[i] = m.data[i] ? 1 : 0;
  finish();
}

}  // namespace wayfind::stack

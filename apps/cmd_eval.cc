// wayfind eval: runs the stack on a dataset folder with labels and truth; prints a table and
// writes JSON and pseudo-coloured segmentation images.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <sstream>

#include "commands.h"
#include "wayfind/sensors/image_io.h"
#include "wayfind/sensors/recording.h"
#include "wayfind/sensors/visualize.h"
#include "wayfind/stack/stack.h"

namespace wayfind::apps {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct EvalArgs {
  std::vector<std::string> datasets;
  std::string method = "cells";
  std::string params;
  std::string json_out;
  std::string images;
  int images_every = 30;
  bool verbose = false;
  bool no_imu = false;
  double within_m = 4.0;
  double camera_height_m = -1;
  bool no_color_floor = false;
};

struct Pose {
  sensors::TimestampNs t;
  Eigen::Isometry3d X_WC;
};

std::vector<Pose> ReadGroundTruth(const std::string& path) {
  std::vector<Pose> out;
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    std::string ts;
    double tx, ty, tz, qx, qy, qz, qw;
    if (!(ss >> ts >> tx >> ty >> tz >> qx >> qy >> qz >> qw))
      throw std::runtime_error(path + ": bad line: " + line);
    const auto dot = ts.find('.');
    std::string frac = dot == std::string::npos ? "" : ts.substr(dot + 1);
    frac.resize(9, '0');
    Pose p;
    p.t = std::stoll(ts.substr(0, dot)) * 1000000000LL + std::stoll(frac);
    p.X_WC = Eigen::Isometry3d::Identity();
    p.X_WC.linear() = Eigen::Quaterniond(qw, qx, qy, qz).normalized().toRotationMatrix();
    p.X_WC.translation() = Eigen::Vector3d(tx, ty, tz);
    out.push_back(p);
  }
  return out;
}

Eigen::Vector3d V(const json& j) {
  return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()};
}

struct Stats {
  std::vector<double> v;
  void Add(double x) { v.push_back(x); }
  double Quantile(double q) const {
    if (v.empty()) return std::nan("");
    std::vector<double> s = v;
    std::sort(s.begin(), s.end());
    return s[std::min(s.size() - 1, static_cast<size_t>(q * (s.size() - 1) + 0.5))];
  }
  double Mean() const {
    if (v.empty()) return std::nan("");
    double a = 0;
    for (double x : v) a += x;
    return a / v.size();
  }
  double Max() const { return v.empty() ? std::nan("") : *std::max_element(v.begin(), v.end()); }
};

struct Counter {
  int hit = 0, total = 0;
  double Rate() const { return total ? static_cast<double>(hit) / total : std::nan(""); }
};

struct Totals {
  // Pixel confusion per class id 0..11 (truth x predicted).
  std::map<std::pair<int, int>, long> confusion;
  Counter stairs_detect, stairs_count_visible, stairs_direction, ramps_detect, obstacles_recall,
      obstacles_precision, bumps_as_bumps, bumps_precision, cable_not_obstacle, dropoffs_detect,
      frames_valid;
  Stats riser_err, tread_err, stair_dist_err, slope_err, obstacle_pos_err, dropoff_dist_err;
  std::map<std::string, Stats> stage_ms;
  int frames = 0;
  // Floor over the whole image (no depth needed), range only vs range + colour, by the
  // horizontal distance of each pixel's ray on the world floor plane: [0,3), [3,8), >= 8 m
  // (or above the horizon), and beyond 4 m.
  struct FloorBin {
    long truth = 0, range_pred = 0, range_tp = 0, color_pred = 0, color_tp = 0;
  };
  FloorBin by_dist[4];  // 0-3, 3-8, beyond, >4
  long color_only_tp = 0;
  std::map<std::string, int> color_methods;
};

// Truth label id of docs/labels.md -> the stack's label id space (same ids; rough counts as
// floor-like ground, door as wall).
int TruthToStack(int c) {
  if (c == 9) return 2;
  if (c == 10) return 1;
  return c;
}

int Run(const EvalArgs& a) {
  stack::StackParams params;
  try {
    if (!a.params.empty()) params = stack::LoadStackParams(a.params);
    params.planes.method = stack::PlaneMethodFromName(a.method);
    if (!a.no_color_floor) params.color_floor.enabled = true;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  }
  std::unique_ptr<stack::Stack> st;
  try {
    st = std::make_unique<stack::Stack>(params);
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  }
  Totals T;
  json per_seq = json::array();
  for (const auto& ds : a.datasets) {
    std::vector<std::string> seqs;
    if (fs::exists(fs::path(ds) / "associations.txt")) {
      seqs.push_back(ds);
    } else if (fs::is_directory(ds)) {
      for (const auto& e : fs::directory_iterator(ds)) {
        if (fs::exists(e.path() / "associations.txt")) seqs.push_back(e.path().string());
      }
      std::sort(seqs.begin(), seqs.end());
    }
    if (seqs.empty()) {
      std::cerr << "error: " << ds << ": no dataset sequence (associations.txt) found\n";
      return 1;
    }
    for (const auto& seq_dir : seqs) {
      std::unique_ptr<sensors::TumSequence> seq;
      std::vector<Pose> gt;
      json truth;
      try {
        seq = std::make_unique<sensors::TumSequence>(seq_dir);
        gt = ReadGroundTruth((fs::path(seq_dir) / "groundtruth.txt").string());
        std::ifstream tf(fs::path(seq_dir) / "truth.json");
        if (!tf) throw std::runtime_error(seq_dir + "/truth.json: cannot open");
        tf >> truth;
      } catch (const std::exception& e) {
        std::cerr << "error: " << e.what() << "\n";
        return 1;
      }
      // The expected camera height of the walker (the scenario's, else the walker's default).
      {
        stack::StackParams sp = params;
        if (a.camera_height_m >= 0) {
          sp.camera.height_m = a.camera_height_m;
        } else {
          std::ifstream sf(fs::path(seq_dir) / "scenario.yaml");
          std::string line;
          double h = 1.3;
          bool chair = false, given = false;
          while (std::getline(sf, line)) {
            if (line.find("wheelchair") != std::string::npos) chair = true;
            const auto pos = line.find("camera_height:");
            if (pos != std::string::npos) {
              try {
                h = std::stod(line.substr(pos + 14));
                given = true;
              } catch (const std::exception&) {
              }
            }
          }
          sp.camera.height_m = given ? h : (chair ? 1.0 : 1.3);
        }
        st = std::make_unique<stack::Stack>(sp);
      }
      const auto& imu = seq->imu_samples();
      size_t imu_i = 0;
      sensors::RgbdFrame frame;
      size_t fi = 0;
      const std::string name = fs::path(seq_dir).filename().string();
      Counter seq_stairs;
      std::map<std::pair<int, int>, long> frame_floor_err;  // --verbose: this frame's floor errors
      while (seq->Next(frame)) {
        if (fi >= gt.size()) break;
        const Pose& pose = gt[fi++];
        std::optional<sensors::ImuSample> att;
        while (imu_i < imu.size() && imu[imu_i].stamp_ns <= frame.stamp_ns + 1000)
          att = imu[imu_i++];
        if (a.no_imu) att.reset();
        const stack::SceneReport& r = st->Process(frame, att);
        ++T.frames;
        T.frames_valid.total++;
        if (r.valid) T.frames_valid.hit++;
        for (const auto& e : r.times.Entries()) {
          if (std::string(e.name) != "color_floor" || r.color_floor) T.stage_ms[e.name].Add(e.ms);
        }
        // Truth labels at the processed resolution.
        const std::string stamp = sensors::TumStamp(frame.stamp_ns);
        const sensors::ColorImage lab_rgb =
            sensors::ReadColorPng((fs::path(seq_dir) / "labels" / (stamp + ".png")).string());
        const int s = params.preprocess.downsample;
        const sensors::Intrinsics& k = frame.intrinsics;
        // World -> G: origin at the camera, yaw of the optical axis.
        const Eigen::Vector3d c_W = pose.X_WC.translation();
        const Eigen::Vector3d ax = pose.X_WC.linear().col(2);
        const double yaw = std::atan2(ax.y(), ax.x());
        const Eigen::Matrix3d R_GW =
            Eigen::AngleAxisd(-yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
        auto toG = [&](const Eigen::Vector3d& p) { return Eigen::Vector3d(R_GW * (p - c_W)); };
        for (int v = 0; v < r.label_height; ++v) {
          for (int u = 0; u < r.label_width; ++u) {
            const int us = u * s, vs = v * s;
            const uint16_t mm = frame.depth.at(us, vs);
            if (mm == 0 || mm > a.within_m * 1000) continue;
            const int tc = TruthToStack(lab_rgb.rgb[3 * (static_cast<size_t>(vs) * k.width + us)]);
            const int pc = r.labels[static_cast<size_t>(v) * r.label_width + u];
            T.confusion[{tc, pc}]++;
            if (a.verbose && (tc == 1) != (pc == 1)) frame_floor_err[{tc, pc}]++;
          }
        }
        if (a.verbose && !frame_floor_err.empty()) {
          std::cout << name << " " << stamp << " floor errors (truth>pred px):";
          for (const auto& [kk, n] : frame_floor_err)
            if (n >= 500)
              std::cout << " " << stack::LabelName(static_cast<stack::Label>(kk.first)) << ">"
                        << stack::LabelName(static_cast<stack::Label>(kk.second)) << " " << n;
          std::cout << "\n";
          frame_floor_err.clear();
        }
        if (r.color_floor) {
          T.color_methods[r.color_method]++;
          const Eigen::Matrix3d R_WC = pose.X_WC.linear();
          for (int v = 0; v < r.label_height; ++v) {
            for (int u = 0; u < r.label_width; ++u) {
              const int us = u * s, vs = v * s;
              const size_t i = static_cast<size_t>(v) * r.label_width + u;
              const bool truth_floor =
                  TruthToStack(lab_rgb.rgb[3 * (static_cast<size_t>(vs) * k.width + us)]) == 1;
              const bool range = r.labels[i] == 1, colour = r.floor_expanded[i] != 0;
              if (!truth_floor && !range && !colour) continue;
              const Eigen::Vector3d d =
                  R_WC * Eigen::Vector3d((us - k.cx) / k.fx, (vs - k.cy) / k.fy, 1.0);
              const double dist = d.z() < 0 ? c_W.z() / -d.z() * std::hypot(d.x(), d.y()) : 1e9;
              const int bin = dist < 3 ? 0 : dist < 8 ? 1 : 2;
              for (int b : {bin, dist > 4 ? 3 : -1}) {
                if (b < 0) continue;
                auto& B = T.by_dist[b];
                B.truth += truth_floor;
                B.range_pred += range;
                B.range_tp += range && truth_floor;
                B.color_pred += colour;
                B.color_tp += colour && truth_floor;
              }
              T.color_only_tp += colour && !range && truth_floor;
            }
          }
        }
        // Stairs: levels visible within 3 m, from the truth labels back-projected.
        for (const auto& stj : truth["stairs"]) {
          const double riser = stj["riser_m"].get<double>();
          const bool up = stj["direction"] == "up";
          const Eigen::Vector3d edge_G = toG(V(stj["first_edge_W"]));
          std::map<int, int> level_px;
          const double base_z = V(stj["first_edge_W"]).z();
          for (int v = 0; v < k.height; v += 2) {
            for (int u = 0; u < k.width; u += 2) {
              const size_t i = static_cast<size_t>(v) * k.width + u;
              const int tc = lab_rgb.rgb[3 * i];
              if (tc != 5 && tc != 1) continue;
              const double z = frame.depth.mm[i] * 1e-3;
              if (z <= 0) continue;
              const Eigen::Vector3d p_W =
                  pose.X_WC * Eigen::Vector3d((u - k.cx) / k.fx * z, (v - k.cy) / k.fy * z, z);
              const Eigen::Vector3d pg = toG(p_W);
              const double dist = std::hypot(pg.x(), pg.y());
              if (dist > 4.0) continue;
              const int lvl = static_cast<int>(std::lround((p_W.z() - base_z) / riser));
              if ((up && lvl >= 1) || (!up && lvl <= -1))
                level_px[lvl * 2 + (dist <= 3.0 ? 1 : 0)]++;
            }
          }
          // Levels seen within 4 m (what the stack should count), and within 3 m (which
          // frames count for detection).
          std::map<int, int> within4, within3;
          for (const auto& [key, px] : level_px) {
            const int lvl = key >= 0 ? key / 2 : -((-key + 1) / 2);
            within4[lvl] += px;
            if (key & 1) within3[lvl] += px;
          }
          // Steps up to the farthest level seen (a first step below the image still counts).
          int visible = 0, visible3 = 0;
          for (const auto& [lvl, px] : within4) {
            if (px >= 40) visible = std::max(visible, std::abs(lvl));
          }
          for (const auto& [lvl, px] : within3) visible3 += px >= 40;
          const double truth_dist = edge_G.x();
          if (visible3 >= 2 && truth_dist > 0) {
            T.stairs_detect.total++;
            if (r.stairs.found) {
              T.stairs_detect.hit++;
              T.stairs_direction.total++;
              T.stairs_direction.hit += r.stairs.up == up;
              T.stairs_count_visible.total++;
              T.stairs_count_visible.hit += r.stairs.steps == visible;
              T.riser_err.Add(std::abs(r.stairs.riser_m - riser));
              if (r.stairs.tread_m > 0)
                T.tread_err.Add(std::abs(r.stairs.tread_m - stj["tread_m"].get<double>()));
              T.stair_dist_err.Add(std::abs(r.stairs.distance_m - truth_dist));
            }
            seq_stairs.total++;
            seq_stairs.hit += r.stairs.found;
          }
          if (a.verbose) {
            std::cout << name << " " << stamp << " stairs truth " << visible << " visible "
                      << (up ? "up" : "down") << " at " << truth_dist << " m; found "
                      << r.stairs.found << " " << r.stairs.steps << " "
                      << (r.stairs.up ? "up" : "down") << " riser " << r.stairs.riser_m << " tread "
                      << r.stairs.tread_m << " at " << r.stairs.distance_m << " m\n";
          }
        }
        // Ramps within 3 m with ramp pixels in view.
        long ramp_px = 0;
        for (size_t i = 0; i < frame.depth.mm.size(); i += 4)
          ramp_px += lab_rgb.rgb[3 * i] == 4 && frame.depth.mm[i] > 0;
        // A frame counts when a ramp reaches within 3 m ahead; the slope is compared with the
        // true ramp the report lies on (nearest along the walk), which may be another one.
        bool ramp_ahead = false;
        const json* ramp_match = nullptr;
        double ramp_gap = 1e9;
        for (const auto& rj : truth["ramps"]) {
          const Eigen::Vector3d s0 = toG(V(rj["start_W"])), s1 = toG(V(rj["end_W"]));
          const double near = std::min(s0.x(), s1.x()), far = std::max(s0.x(), s1.x());
          if (near < 3.0 && far > 0.3 && ramp_px > 300) ramp_ahead = true;
          const double gap = r.ramp.distance_m < near  ? near - r.ramp.distance_m
                             : r.ramp.distance_m > far ? r.ramp.distance_m - far
                                                       : 0.0;
          if (gap < ramp_gap) {
            ramp_gap = gap;
            ramp_match = &rj;
          }
        }
        if (ramp_ahead) {
          T.ramps_detect.total++;
          const double truth_deg = ramp_match ? (*ramp_match)["slope_deg"].get<double>() : 0.0;
          if (r.ramp.found) {
            T.ramps_detect.hit++;
            T.slope_err.Add(std::abs(r.ramp.slope_deg - truth_deg));
          }
          if (a.verbose) {
            std::cout << name << " " << stamp << " ramp truth " << truth_deg << " deg; found "
                      << r.ramp.found << " " << r.ramp.slope_deg << " deg "
                      << (r.ramp.up ? "up" : "down") << " at " << r.ramp.distance_m << " m\n";
          }
        }
        // Obstacles and bumps within 3 m, centre in the image.
        std::vector<bool> matched(r.obstacles.size(), false);
        std::vector<bool> bump_matched(r.bumps.size(), false);
        for (const auto& oj : truth["obstacles"]) {
          const Eigen::Vector3d c_G = toG(V(oj["center_W"]));
          const Eigen::Vector3d size = V(oj["size_m"]);
          // Nearest point ahead: the box's corners (a cable across the way is near all along).
          const double yaw_o = oj.value("yaw_rad", 0.0);
          const Eigen::Vector3d ax_o(std::cos(yaw_o), std::sin(yaw_o), 0),
              ay_o(-std::sin(yaw_o), std::cos(yaw_o), 0);
          Eigen::Vector2d foot_lo = Eigen::Vector2d::Constant(1e9), foot_hi = -foot_lo;
          for (int cx = -1; cx <= 1; cx += 2) {
            for (int cy = -1; cy <= 1; cy += 2) {
              const Eigen::Vector2d corner =
                  toG(V(oj["center_W"]) + cx * size.x() / 2 * ax_o + cy * size.y() / 2 * ay_o)
                      .head<2>();
              foot_lo = foot_lo.cwiseMin(corner);
              foot_hi = foot_hi.cwiseMax(corner);
            }
          }
          const double near = foot_lo.x();
          // A bump report anywhere on a true object's footprint (within 0.3 m) is true.
          for (size_t q = 0; q < r.bumps.size(); ++q) {
            const auto& b = r.bumps[q];
            if (b.max_G.x() > foot_lo.x() - 0.3 && b.min_G.x() < foot_hi.x() + 0.3 &&
                b.max_G.y() > foot_lo.y() - 0.3 && b.min_G.y() < foot_hi.y() + 0.3)
              bump_matched[q] = true;
          }
          const Eigen::Vector3d c_C = pose.X_WC.inverse() * V(oj["center_W"]);
          const double u = k.fx * c_C.x() / c_C.z() + k.cx, v = k.fy * c_C.y() / c_C.z() + k.cy;
          const bool bump = oj["traversable"].get<bool>();
          auto hits = [&](const stack::ObstacleReport& o) {
            return c_G.x() > o.min_G.x() - 0.3 && c_G.x() < o.max_G.x() + 0.3 &&
                   c_G.y() > o.min_G.y() - 0.3 && c_G.y() < o.max_G.y() + 0.3;
          };
          // Any report on a true obstacle is a true positive, seen whole or not.
          for (size_t q = 0; q < r.obstacles.size(); ++q) {
            if (hits(r.obstacles[q])) matched[q] = true;
          }
          if (near > 3.0 || near < 0.3 || c_C.z() <= 0 || u < 0 || v < 0 || u >= k.width ||
              v >= k.height)
            continue;
          bool as_obstacle = false;
          for (size_t q = 0; q < r.obstacles.size(); ++q) {
            if (hits(r.obstacles[q])) {
              as_obstacle = true;
              matched[q] = true;
              if (!bump)
                T.obstacle_pos_err.Add((r.obstacles[q].center_G.head<2>() - c_G.head<2>()).norm());
            }
          }
          bool as_bump = std::any_of(r.bumps.begin(), r.bumps.end(), hits);
          if (bump) {
            T.bumps_as_bumps.total++;
            T.bumps_as_bumps.hit += as_bump;
            T.cable_not_obstacle.total++;
            T.cable_not_obstacle.hit += !as_obstacle;
          } else if (oj["height_m"].get<double>() >= 0.1) {
            T.obstacles_recall.total++;
            T.obstacles_recall.hit += as_obstacle;
          }
          if (a.verbose) {
            std::cout << name << " " << stamp << " " << oj["kind"].get<std::string>() << " h "
                      << oj["height_m"].get<double>() << " at " << c_G.transpose() << ": obstacle "
                      << as_obstacle << " bump " << as_bump << "\n";
          }
        }
        // Precision of the reports within 3 m; --verbose names the ones matching no truth.
        auto precision = [&](const std::vector<stack::ObstacleReport>& reports,
                             const std::vector<bool>& hit, Counter& counter, const char* what) {
          for (size_t q = 0; q < reports.size(); ++q) {
            const stack::ObstacleReport& o = reports[q];
            if (o.distance_m > 3.0) continue;
            counter.total++;
            counter.hit += hit[q];
            if (a.verbose && !hit[q]) {
              std::cout << name << " " << stamp << " unmatched " << what << " at "
                        << o.center_G.transpose() << " h " << o.height_m << " w " << o.width_m
                        << " pts " << o.points << "\n";
            }
          }
        };
        precision(r.obstacles, matched, T.obstacles_precision, "obstacle");
        precision(r.bumps, bump_matched, T.bumps_precision, "bump");
        // Drop-offs (platform edges, and stairs going down) ahead within 3 m.
        for (const auto& dj : truth["dropoffs"]) {
          const Eigen::Vector3d e_W = (V(dj["edge_a_W"]) + V(dj["edge_b_W"])) / 2;
          const Eigen::Vector3d e = toG(e_W);
          // Only while the edge is in the image (a down-looking camera sees 2 m or less).
          const Eigen::Vector3d e_C = pose.X_WC.inverse() * e_W;
          const double eu = k.fx * e_C.x() / e_C.z() + k.cx, ev = k.fy * e_C.y() / e_C.z() + k.cy;
          const bool in_view = e_C.z() > 0 && eu >= 0 && ev >= 0 && eu < k.width && ev < k.height;
          if (in_view && e.x() > 0.3 && e.x() < 3.0 && std::abs(e.y()) < 1.0) {
            T.dropoffs_detect.total++;
            T.dropoffs_detect.hit += r.dropoff.found;
            if (r.dropoff.found) T.dropoff_dist_err.Add(std::abs(r.dropoff.distance_m - e.x()));
            if (a.verbose) {
              std::cout << name << " " << stamp << " drop-off truth " << e.x() << " m; found "
                        << r.dropoff.found << " at " << r.dropoff.distance_m << " m, "
                        << r.dropoff.drop_m << " m down\n";
            }
          }
        }
        if (!a.images.empty() && (fi - 1) % a.images_every == 0) {
          fs::create_directories(a.images);
          const sensors::ColorImage pred =
              sensors::ColorizeLabels(r.label_width, r.label_height, r.labels);
          std::vector<uint8_t> tl(static_cast<size_t>(r.label_width) * r.label_height);
          for (int v = 0; v < r.label_height; ++v)
            for (int u = 0; u < r.label_width; ++u)
              tl[static_cast<size_t>(v) * r.label_width + u] = static_cast<uint8_t>(
                  TruthToStack(lab_rgb.rgb[3 * (static_cast<size_t>(v * s) * k.width + u * s)]));
          const sensors::ColorImage tru =
              sensors::ColorizeLabels(r.label_width, r.label_height, tl);
          sensors::ColorImage both;
          both.Resize(2 * r.label_width, r.label_height);
          for (int v = 0; v < r.label_height; ++v) {
            std::copy_n(tru.rgb.begin() + 3 * v * r.label_width, 3 * r.label_width,
                        both.rgb.begin() + 3 * (2 * v * r.label_width));
            std::copy_n(pred.rgb.begin() + 3 * v * r.label_width, 3 * r.label_width,
                        both.rgb.begin() + 3 * (2 * v * r.label_width + r.label_width));
          }
          sensors::WriteColorPng((fs::path(a.images) / (name + "_" + stamp + ".png")).string(),
                                 both);
        }
      }
      per_seq.push_back({{"sequence", name},
                         {"frames", fi},
                         {"stair_frames", seq_stairs.total},
                         {"stairs_found", seq_stairs.hit}});
    }
  }
  // Metrics.
  auto tp = [&](int c) {
    const auto it = T.confusion.find({c, c});
    return it == T.confusion.end() ? 0L : it->second;
  };
  auto row = [&](int c) {
    long s = 0;
    for (const auto& [kk, n] : T.confusion)
      if (kk.first == c) s += n;
    return s;
  };
  auto col = [&](int c) {
    long s = 0;
    for (const auto& [kk, n] : T.confusion)
      if (kk.second == c) s += n;
    return s;
  };
  const double fp = col(1) ? static_cast<double>(tp(1)) / col(1) : std::nan("");
  const double fr = row(1) ? static_cast<double>(tp(1)) / row(1) : std::nan("");
  json out;
  out["method"] = a.method;
  out["frames"] = T.frames;
  out["frames_valid"] = T.frames_valid.Rate();
  out["floor"] = {{"precision", fp},
                  {"recall", fr},
                  {"f1", 2 * fp * fr / (fp + fr)},
                  {"iou", static_cast<double>(tp(1)) / std::max(1L, row(1) + col(1) - tp(1))}};
  json iou;
  for (int c = 1; c <= 8; ++c) {
    const long u = row(c) + col(c) - tp(c);
    if (u > 0) iou[stack::LabelName(static_cast<stack::Label>(c))] = static_cast<double>(tp(c)) / u;
  }
  out["iou"] = iou;
  // Pixel confusion: truth class -> predicted class -> pixels.
  json conf = json::object();
  for (const auto& [kk, n] : T.confusion)
    conf[stack::LabelName(static_cast<stack::Label>(kk.first))]
        [stack::LabelName(static_cast<stack::Label>(kk.second))] = n;
  out["confusion"] = conf;
  out["stairs"] = {{"frames_with_2_steps_within_3m", T.stairs_detect.total},
                   {"detection_rate", T.stairs_detect.Rate()},
                   {"step_count_exact_rate", T.stairs_count_visible.Rate()},
                   {"direction_right_rate", T.stairs_direction.Rate()},
                   {"riser_error_m_mean", T.riser_err.Mean()},
                   {"riser_error_m_p95", T.riser_err.Quantile(0.95)},
                   {"tread_error_m_mean", T.tread_err.Mean()},
                   {"distance_error_m_mean", T.stair_dist_err.Mean()}};
  out["ramps"] = {{"frames_within_3m", T.ramps_detect.total},
                  {"detection_rate", T.ramps_detect.Rate()},
                  {"slope_error_deg_mean", T.slope_err.Mean()},
                  {"slope_error_deg_p95", T.slope_err.Quantile(0.95)}};
  out["obstacles"] = {{"cases_within_3m", T.obstacles_recall.total},
                      {"recall", T.obstacles_recall.Rate()},
                      {"precision", T.obstacles_precision.Rate()},
                      {"position_error_m_mean", T.obstacle_pos_err.Mean()},
                      {"bumps_reported_as_bumps", T.bumps_as_bumps.Rate()},
                      {"bump_reports_within_3m", T.bumps_precision.total},
                      {"bump_precision", T.bumps_precision.Rate()},
                      {"bumps_not_obstacles", T.cable_not_obstacle.Rate()},
                      {"bump_cases", T.bumps_as_bumps.total}};
  out["dropoffs"] = {{"cases_within_3m", T.dropoffs_detect.total},
                     {"detection_rate", T.dropoffs_detect.Rate()},
                     {"distance_error_m_mean", T.dropoff_dist_err.Mean()}};
  if (!a.no_color_floor) {  // whole-image floor figures need the colour floor's pass
    Totals::FloorBin all;
    for (int b = 0; b < 3; ++b) {
      all.truth += T.by_dist[b].truth;
      all.range_pred += T.by_dist[b].range_pred;
      all.range_tp += T.by_dist[b].range_tp;
      all.color_pred += T.by_dist[b].color_pred;
      all.color_tp += T.by_dist[b].color_tp;
    }
    auto ratio = [](long a, long b) { return b ? static_cast<double>(a) / b : std::nan(""); };
    auto bin_json = [&](const Totals::FloorBin& B) {
      return json{{"truth_px", B.truth},
                  {"range_precision", ratio(B.range_tp, B.range_pred)},
                  {"range_recall", ratio(B.range_tp, B.truth)},
                  {"color_precision", ratio(B.color_tp, B.color_pred)},
                  {"color_recall", ratio(B.color_tp, B.truth)}};
    };
    json cf = bin_json(all);
    cf["0_3m"] = bin_json(T.by_dist[0]);
    cf["3_8m"] = bin_json(T.by_dist[1]);
    cf["beyond_8m"] = bin_json(T.by_dist[2]);
    cf["beyond_4m"] = bin_json(T.by_dist[3]);
    cf["share_from_range"] = ratio(all.color_tp - T.color_only_tp, all.color_tp);
    cf["share_from_color"] = ratio(T.color_only_tp, all.color_tp);
    cf["methods"] = T.color_methods;
    out["floor_whole_image"] = cf;
  }
  json times;
  for (const auto& [kname, s] : T.stage_ms)
    times[kname] = {{"median_ms", s.Quantile(0.5)}, {"p95_ms", s.Quantile(0.95)}};
  out["stage_times"] = times;
  out["sequences"] = per_seq;
  std::cout << std::fixed << std::setprecision(3);
  std::cout << "frames " << T.frames << " (method " << a.method << ", within " << a.within_m
            << " m)\n"
            << "floor      precision " << fp << "  recall " << fr << "  IoU "
            << out["floor"]["iou"].get<double>() << "\n"
            << "stairs     detected " << T.stairs_detect.Rate() << " of " << T.stairs_detect.total
            << " frames, count exact " << T.stairs_count_visible.Rate() << ", direction "
            << T.stairs_direction.Rate() << ", riser err " << T.riser_err.Mean() << " m (p95 "
            << T.riser_err.Quantile(0.95) << "), tread err " << T.tread_err.Mean()
            << " m, distance err " << T.stair_dist_err.Mean() << " m\n"
            << "ramps      detected " << T.ramps_detect.Rate() << " of " << T.ramps_detect.total
            << ", slope err " << T.slope_err.Mean() << " deg (p95 " << T.slope_err.Quantile(0.95)
            << ")\n"
            << "obstacles  recall " << T.obstacles_recall.Rate() << " of "
            << T.obstacles_recall.total << ", precision " << T.obstacles_precision.Rate()
            << ", position err " << T.obstacle_pos_err.Mean() << " m\n"
            << "bumps      as bumps " << T.bumps_as_bumps.Rate() << ", not obstacles "
            << T.cable_not_obstacle.Rate() << " of " << T.bumps_as_bumps.total << ", precision "
            << T.bumps_precision.Rate() << " of " << T.bumps_precision.total << " reports\n"
            << "drop-offs  detected " << T.dropoffs_detect.Rate() << " of "
            << T.dropoffs_detect.total << ", distance err " << T.dropoff_dist_err.Mean() << " m\n"
            << "time       total median " << T.stage_ms["total"].Quantile(0.5) << " ms, p95 "
            << T.stage_ms["total"].Quantile(0.95) << " ms\n";
  if (out.contains("floor_whole_image")) {
    const json& cf = out["floor_whole_image"];
    auto pr = [&](const json& b, const char* what) {
      std::cout << b[std::string(what) + "_precision"].get<double>() << " / "
                << b[std::string(what) + "_recall"].get<double>();
    };
    std::cout << "floor, whole image (precision / recall): range ";
    pr(cf, "range");
    std::cout << ", range + colour ";
    pr(cf, "color");
    std::cout << "\n";
    for (const char* bin : {"0_3m", "3_8m", "beyond_8m", "beyond_4m"}) {
      std::cout << "  " << bin << ": range ";
      pr(cf[bin], "range");
      std::cout << ", range + colour ";
      pr(cf[bin], "color");
      std::cout << " (" << cf[bin]["truth_px"].get<long>() << " floor px)\n";
    }
    std::cout << "  found floor from range " << cf["share_from_range"].get<double>()
              << ", from colour " << cf["share_from_color"].get<double>() << "; methods";
    for (auto it = cf["methods"].begin(); it != cf["methods"].end(); ++it)
      std::cout << " " << it.key() << " " << it.value().get<int>();
    std::cout << "; colour median " << T.stage_ms["color_floor"].Quantile(0.5) << " ms\n";
  }
  std::cout << "IoU       ";
  for (auto it = iou.begin(); it != iou.end(); ++it)
    std::cout << " " << it.key() << " " << it.value().get<double>();
  std::cout << "\n";
  if (!a.json_out.empty()) {
    try {
      sensors::WriteFileAtomic(a.json_out, out.dump(2) + "\n");
    } catch (const std::exception& e) {
      std::cerr << "error: " << e.what() << "\n";
      return 3;
    }
  }
  return 0;
}

}  // namespace

void RegisterEval(CLI::App& app) {
  static EvalArgs args;
  auto* cmd = app.add_subcommand(
      "eval", "Run the stack on datasets with labels and truth; report accuracy and timing");
  cmd->add_option("DATASET", args.datasets,
                  "Dataset folders (a sequence, or a folder of sequences)")
      ->required();
  cmd->add_option("--method", args.method, "Plane segmentation: cells, ransac, normals")
      ->capture_default_str();
  cmd->add_option("--params", args.params, "Stack parameters (YAML)");
  cmd->add_option("--json", args.json_out, "Write the metrics as JSON");
  cmd->add_option("--images", args.images, "Write truth | prediction label images to this folder");
  cmd->add_option("--images-every", args.images_every, "Write an image every N frames")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--within", args.within_m, "Pixel metrics only within this depth (m)")
      ->capture_default_str();
  cmd->add_option(
      "--camera-height", args.camera_height_m,
      "Expected camera height above the floor (m); default: the sequence's scenario, 0 = unknown");
  cmd->add_flag("--no-imu", args.no_imu, "Ignore the attitude sensor (gravity from the floor)");
  cmd->add_flag("--no-color-floor", args.no_color_floor,
                "Skip the colour floor expansion (and its whole-image floor metrics)");
  cmd->add_flag("--verbose", args.verbose, "Print per-frame findings");
  cmd->callback([] { SetExitCode(Run(args)); });
}

}  // namespace wayfind::apps

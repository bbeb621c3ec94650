#include "wayfind/sensors/recording.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include "wayfind/sensors/image_io.h"

namespace wayfind::sensors {
namespace fs = std::filesystem;
namespace {

[[noreturn]] void Fail(const std::string& path, int line, const std::string& what) {
  throw std::runtime_error(path + ":" + std::to_string(line) + ": " + what);
}

TimestampNs SecondsToNs(const std::string& s, const std::string& path, int line) {
  // Exact for "sec.frac" strings: no floating point on the integer part.
  const auto dot = s.find('.');
  try {
    const long long sec = std::stoll(s.substr(0, dot));
    long long frac = 0;
    if (dot != std::string::npos) {
      std::string f = s.substr(dot + 1, 9);
      if (!f.empty() && !std::all_of(f.begin(), f.end(), ::isdigit)) throw std::invalid_argument(s);
      f.resize(9, '0');
      frac = std::stoll(f);
    }
    return sec * 1000000000LL + frac;
  } catch (const std::exception&) {
    Fail(path, line, "bad time stamp '" + s + "'");
  }
}

// Lines of a "timestamp ..." text file, without comments.
std::vector<std::pair<int, std::vector<std::string>>> ReadTable(const std::string& path, char sep) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::vector<std::pair<int, std::vector<std::string>>> rows;
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> cols;
    std::string item;
    std::istringstream ss(line);
    if (sep == ' ') {
      while (ss >> item) cols.push_back(item);
    } else {
      while (std::getline(ss, item, sep)) cols.push_back(item);
    }
    rows.emplace_back(n, std::move(cols));
  }
  return rows;
}

double Num(const std::string& s, const std::string& path, int line) {
  try {
    size_t used = 0;
    const double v = std::stod(s, &used);
    if (used != s.size()) throw std::invalid_argument(s);
    return v;
  } catch (const std::exception&) {
    Fail(path, line, "bad number '" + s + "'");
  }
}

}  // namespace

std::string CameraYamlText(const std::string& comment, const Intrinsics& k, double depth_scale,
                           const std::vector<std::pair<std::string, std::string>>& extra,
                           const std::string& tail) {
  std::ostringstream o;
  o.precision(10);
  o << "# " << comment << "\n";
  for (const auto& [key, value] : extra) o << key << ": " << value << "\n";
  o << "width: " << k.width << "\nheight: " << k.height << "\nfx: " << k.fx << "\nfy: " << k.fy
    << "\ncx: " << k.cx << "\ncy: " << k.cy << "\n";
  if (k.distorted()) {
    o << "k1: " << k.k1 << "\nk2: " << k.k2 << "\np1: " << k.p1 << "\np2: " << k.p2 << "\n";
  }
  if (depth_scale > 0) o << "depth_scale: " << depth_scale << "\n";
  o << tail;
  return o.str();
}

Intrinsics ReadCameraYaml(const std::string& path, double* depth_scale) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::map<std::string, std::pair<int, std::string>> kv;
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    const auto colon = line.find(':');
    if (colon == std::string::npos) continue;
    auto trim = [](std::string s) {
      s.erase(0, s.find_first_not_of(" \t"));
      s.erase(s.find_last_not_of(" \t\r") + 1);
      return s;
    };
    kv[trim(line.substr(0, colon))] = {n, trim(line.substr(colon + 1))};
  }
  Intrinsics k;
  auto get = [&](const char* key) {
    const auto it = kv.find(key);
    if (it == kv.end()) Fail(path, n, std::string("missing field '") + key + "'");
    return Num(it->second.second, path, it->second.first);
  };
  k.width = static_cast<int>(get("width"));
  k.height = static_cast<int>(get("height"));
  k.fx = get("fx");
  k.fy = get("fy");
  k.cx = get("cx");
  k.cy = get("cy");
  // Lens distortion (OpenCV's k1, k2, p1, p2): each optional, zero when absent.
  for (auto [key, dst] : {std::pair{"k1", &k.k1}, std::pair{"k2", &k.k2}, std::pair{"p1", &k.p1},
                          std::pair{"p2", &k.p2}}) {
    if (kv.count(key)) *dst = get(key);
  }
  if (const std::string err = k.Validate(); !err.empty())
    throw std::runtime_error(path + ": " + err);
  if (depth_scale && kv.count("depth_scale")) {
    const double v = get("depth_scale");
    if (!(v > 0)) Fail(path, kv["depth_scale"].first, "depth_scale must be positive");
    *depth_scale = v;
  }
  return k;
}

TumSequence::TumSequence(const std::string& dir, std::optional<Intrinsics> intrinsics) : dir_(dir) {
  const fs::path d(dir);
  if (!fs::is_directory(d)) throw std::runtime_error(dir + ": not a folder");
  if (intrinsics) {
    k_ = *intrinsics;
  } else if (fs::exists(d / "camera.yaml")) {
    k_ = ReadCameraYaml((d / "camera.yaml").string());
  } else {
    throw std::runtime_error(dir + ": no camera.yaml and no intrinsics given");
  }
  if (fs::exists(d / "associations.txt")) {
    const std::string p = (d / "associations.txt").string();
    for (const auto& [line, c] : ReadTable(p, ' ')) {
      if (c.size() != 2 && c.size() < 4) Fail(p, line, "expected: timestamp depth [timestamp rgb]");
      frames_.push_back({SecondsToNs(c[0], p, line), (d / c[1]).string(),
                         c.size() >= 4 ? (d / c[3]).string() : ""});
    }
  } else {
    const std::string p = (d / "depth.txt").string();
    for (const auto& [line, c] : ReadTable(p, ' ')) {
      if (c.size() < 2) Fail(p, line, "expected: timestamp filename");
      frames_.push_back({SecondsToNs(c[0], p, line), (d / c[1]).string(), ""});
    }
    if (fs::exists(d / "rgb.txt")) {
      const std::string rp = (d / "rgb.txt").string();
      std::vector<std::pair<TimestampNs, std::string>> rgb;
      for (const auto& [line, c] : ReadTable(rp, ' ')) {
        if (c.size() < 2) Fail(rp, line, "expected: timestamp filename");
        rgb.emplace_back(SecondsToNs(c[0], rp, line), (d / c[1]).string());
      }
      for (auto& f : frames_) {
        const auto it = std::min_element(rgb.begin(), rgb.end(), [&](const auto& a, const auto& b) {
          return std::llabs(a.first - f.stamp_ns) < std::llabs(b.first - f.stamp_ns);
        });
        if (it != rgb.end() && std::llabs(it->first - f.stamp_ns) < 20'000'000)
          f.rgb_path = it->second;
      }
    }
  }
  if (fs::exists(d / "imu0" / "data.csv")) {
    const std::string p = (d / "imu0" / "data.csv").string();
    std::map<TimestampNs, Eigen::Vector3d> att;
    if (fs::exists(d / "imu0" / "attitude.csv")) {
      const std::string ap = (d / "imu0" / "attitude.csv").string();
      for (const auto& [line, c] : ReadTable(ap, ',')) {
        if (c.size() < 4) Fail(ap, line, "expected 4 columns");
        att[std::stoll(c[0])] = {Num(c[1], ap, line), Num(c[2], ap, line), Num(c[3], ap, line)};
      }
    }
    for (const auto& [line, c] : ReadTable(p, ',')) {
      if (c.size() < 7) Fail(p, line, "expected 7 columns (EuRoC imu0/data.csv)");
      ImuSample s;
      try {
        s.stamp_ns = std::stoll(c[0]);
      } catch (const std::exception&) {
        Fail(p, line, "bad time stamp");
      }
      s.gyro_radps = {Num(c[1], p, line), Num(c[2], p, line), Num(c[3], p, line)};
      s.accel_mps2 = {Num(c[4], p, line), Num(c[5], p, line), Num(c[6], p, line)};
      if (auto it = att.find(s.stamp_ns); it != att.end()) s.rpy_rad = it->second;
      imu_.push_back(s);
    }
  } else if (fs::exists(d / "accelerometer.txt")) {
    const std::string p = (d / "accelerometer.txt").string();
    for (const auto& [line, c] : ReadTable(p, ' ')) {
      if (c.size() < 4) Fail(p, line, "expected: timestamp ax ay az");
      ImuSample s;
      s.stamp_ns = SecondsToNs(c[0], p, line);
      s.accel_mps2 = {Num(c[1], p, line), Num(c[2], p, line), Num(c[3], p, line)};
      imu_.push_back(s);
    }
  }
}

bool TumSequence::Next(RgbdFrame& frame) {
  if (next_ >= frames_.size()) return false;
  const TumFrameEntry& e = frames_[next_];
  frame = ReadRealFrame(e.depth_path, depth_per_metre_, k_, e.rgb_path);
  frame.stamp_ns = e.stamp_ns;
  frame.sequence = next_++;
  return true;
}

RgbdFrame ReadRealFrame(const std::string& depth_png, double depth_per_metre, const Intrinsics& k,
                        const std::string& color_png) {
  if (!(depth_per_metre > 0)) throw std::invalid_argument("depth_per_metre must be positive");
  RgbdFrame f;
  f.intrinsics = k;
  f.depth = ReadDepthPng(depth_png);
  if (f.depth.width != k.width || f.depth.height != k.height) {
    throw std::runtime_error(depth_png + ": size " + std::to_string(f.depth.width) + "x" +
                             std::to_string(f.depth.height) + " does not match the intrinsics");
  }
  const double to_mm = 1000.0 / depth_per_metre;
  if (to_mm != 1.0) {
    for (auto& v : f.depth.mm) {
      v = static_cast<uint16_t>(std::min(65535.0, std::round(v * to_mm)));
    }
  }
  if (!color_png.empty()) {
    f.color = ReadColorPng(color_png);
    if (f.color.width != k.width || f.color.height != k.height) f.color = {};  // not registered
  }
  return f;
}

}  // namespace wayfind::sensors

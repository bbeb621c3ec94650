#include "wayfind/sensors/recording.h"

#include <algorithm>
#include <charconv>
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
  throw std::runtime_error(Printable(path) + ":" + std::to_string(line) + ": " + Printable(what));
}

// Time stamps are int64 nanoseconds: up to about 292 years either side of the epoch.
constexpr long long kMaxSeconds = 9'000'000'000LL;

TimestampNs SecondsToNs(const std::string& s, const std::string& path, int line) {
  // Exact for "sec.frac" strings: no floating point on the integer part.
  const auto dot = s.find('.');
  const std::string whole = s.substr(0, dot);
  long long sec = 0;
  const auto [end, ec] = std::from_chars(whole.data(), whole.data() + whole.size(), sec);
  if (ec != std::errc() || end != whole.data() + whole.size() || whole.empty()) {
    Fail(path, line, "bad time stamp '" + s + "' (seconds expected)");
  }
  if (sec > kMaxSeconds || sec < -kMaxSeconds) Fail(path, line, "time stamp out of range: " + s);
  long long frac = 0;
  if (dot != std::string::npos) {
    std::string f = s.substr(dot + 1, 9);
    if (f.empty() || !std::all_of(f.begin(), f.end(), ::isdigit)) {
      Fail(path, line, "bad time stamp '" + s + "'");
    }
    f.resize(9, '0');
    frac = std::stoll(f);
  }
  return sec * 1000000000LL + (sec < 0 ? -frac : frac);
}

// An integer nanosecond stamp (EuRoC CSV).
TimestampNs ParseNs(const std::string& s, const std::string& path, int line) {
  long long v = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size() || s.empty()) {
    Fail(path, line, "bad time stamp '" + s + "' (integer nanoseconds expected)");
  }
  return v;
}

// Stamps of one file must rise: otherwise frames and truth would pair up by position.
void CheckRising(TimestampNs prev, TimestampNs now, bool first, const std::string& path, int line) {
  if (!first && now <= prev) {
    Fail(path, line,
         "time stamp " + std::to_string(now) + " ns is not after the previous line's " +
             std::to_string(prev) + " ns");
  }
}

// Lines of a "timestamp ..." text file, without comments.
std::vector<std::pair<int, std::vector<std::string>>> ReadTable(const std::string& path, char sep) {
  RequireRegularFile(path);
  std::ifstream in(path);
  if (!in) throw std::runtime_error(Printable(path) + ": cannot open");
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
  double v = 0;
  try {
    size_t used = 0;
    v = std::stod(s, &used);
    if (used != s.size()) throw std::invalid_argument(s);
  } catch (const std::exception&) {
    Fail(path, line, "bad number '" + s + "'");
  }
  if (!std::isfinite(v)) Fail(path, line, "number must be finite, got '" + s + "'");
  return v;
}

// A file named in a listing, inside the sequence's folder.
std::string Member(const fs::path& dir, const std::string& name, const std::string& path,
                   int line) {
  try {
    return ContainedPath(dir, name, "listed file").string();
  } catch (const std::exception& e) {
    Fail(path, line, e.what());
  }
}

}  // namespace

std::string CameraYamlText(const std::string& comment, const Intrinsics& k, double depth_scale,
                           const std::vector<std::pair<std::string, std::string>>& extra,
                           const std::string& tail) {
  std::ostringstream o;
  o.precision(10);
  o << "# " << comment << "\n";
  // Values with YAML syntax in them (a device description "..., Kinect v1 assumed: ...")
  // are double-quoted, so any YAML parser reads the file.
  auto scalar = [](const std::string& v) {
    if (v.find_first_of(":#\"'{}[],&*!|>%@`\\") == std::string::npos && !v.empty() &&
        v.front() != ' ' && v.back() != ' ') {
      return v;
    }
    std::string q = "\"";
    for (char c : v) {
      if (c == '"' || c == '\\') q += '\\';
      q += c;
    }
    return q + "\"";
  };
  for (const auto& [key, value] : extra) o << key << ": " << scalar(Printable(value)) << "\n";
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
  RequireRegularFile(path, 1 << 20);
  std::ifstream file(path, std::ios::binary);
  if (!file) throw std::runtime_error(Printable(path) + ": cannot open");
  std::stringstream text;
  text << file.rdbuf();
  return ParseCameraYaml(text.str(), path, depth_scale);
}

Intrinsics ParseCameraYaml(const std::string& text, const std::string& path, double* depth_scale) {
  std::istringstream in(text);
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
  // Sizes are whole pixels within Validate's bound, checked before the cast (a double beyond
  // int's range cast to int is undefined; the fuzzer found 2.9e14).
  auto get_size = [&](const char* key) {
    const double v = get(key);
    if (!(v >= 1 && v <= 8192) || v != std::floor(v)) {
      Fail(path, kv[key].first, std::string(key) + " must be a whole number of pixels in 1..8192");
    }
    return static_cast<int>(v);
  };
  k.width = get_size("width");
  k.height = get_size("height");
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
    throw std::runtime_error(Printable(path) + ": " + err);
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
      // TUM's associate.py writes the file given first first: rgb first is as common.
      const bool rgb_first =
          c.size() >= 4 && c[1].rfind("rgb", 0) == 0 && c[3].rfind("depth", 0) == 0;
      const size_t di = rgb_first ? 3 : 1, ri = rgb_first ? 1 : 3;
      const TimestampNs t = SecondsToNs(c[di - 1], p, line);
      CheckRising(frames_.empty() ? 0 : frames_.back().stamp_ns, t, frames_.empty(), p, line);
      frames_.push_back(
          {t, Member(d, c[di], p, line), c.size() >= 4 ? Member(d, c[ri], p, line) : ""});
    }
  } else {
    const std::string p = (d / "depth.txt").string();
    for (const auto& [line, c] : ReadTable(p, ' ')) {
      if (c.size() < 2) Fail(p, line, "expected: timestamp filename");
      const TimestampNs t = SecondsToNs(c[0], p, line);
      CheckRising(frames_.empty() ? 0 : frames_.back().stamp_ns, t, frames_.empty(), p, line);
      frames_.push_back({t, Member(d, c[1], p, line), ""});
    }
    if (fs::exists(d / "rgb.txt")) {
      const std::string rp = (d / "rgb.txt").string();
      std::vector<std::pair<TimestampNs, std::string>> rgb;
      for (const auto& [line, c] : ReadTable(rp, ' ')) {
        if (c.size() < 2) Fail(rp, line, "expected: timestamp filename");
        const TimestampNs t = SecondsToNs(c[0], rp, line);
        CheckRising(rgb.empty() ? 0 : rgb.back().first, t, rgb.empty(), rp, line);
        rgb.emplace_back(t, Member(d, c[1], rp, line));
      }
      // The nearest colour frame within 20 ms of each depth frame (both lists rise).
      for (auto& f : frames_) {
        auto it = std::lower_bound(rgb.begin(), rgb.end(), f.stamp_ns,
                                   [](const auto& a, TimestampNs t) { return a.first < t; });
        if (it != rgb.begin() &&
            (it == rgb.end() || f.stamp_ns - std::prev(it)->first < it->first - f.stamp_ns)) {
          --it;
        }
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
        att[ParseNs(c[0], ap, line)] = {Num(c[1], ap, line), Num(c[2], ap, line),
                                        Num(c[3], ap, line)};
      }
    }
    for (const auto& [line, c] : ReadTable(p, ',')) {
      if (c.size() < 7) Fail(p, line, "expected 7 columns (EuRoC imu0/data.csv)");
      ImuSample s;
      s.stamp_ns = ParseNs(c[0], p, line);
      CheckRising(imu_.empty() ? 0 : imu_.back().stamp_ns, s.stamp_ns, imu_.empty(), p, line);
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
      CheckRising(imu_.empty() ? 0 : imu_.back().stamp_ns, s.stamp_ns, imu_.empty(), p, line);
      s.accel_mps2 = {Num(c[1], p, line), Num(c[2], p, line), Num(c[3], p, line)};
      imu_.push_back(s);
    }
  }
}

bool TumSequence::Next(RgbdFrame& frame) {
  if (next_ >= frames_.size()) return false;
  const TumFrameEntry& e = frames_[next_];
  frame = ReadRealFrame(e.depth_path, depth_per_metre_, k_, e.rgb_path, format_);
  frame.stamp_ns = e.stamp_ns;
  frame.sequence = next_++;
  return true;
}

DepthFormat DepthFormatFromName(const std::string& name) {
  if (name == "depth") return DepthFormat::kScaled;
  if (name == "disparity11") return DepthFormat::kDisparity11;
  throw std::invalid_argument("unknown depth format '" + name + "' (depth, disparity11)");
}

void DisparityToMillimetres(DepthImage& d) {
  for (auto& v : d.mm) {
    const double inv_m = -0.0030711016 * v + 3.3309495161;  // 1 / z
    v = v >= 2047 || inv_m <= 1.0 / 65.535 ? 0 : static_cast<uint16_t>(std::lround(1000.0 / inv_m));
  }
}

RgbdFrame ReadRealFrame(const std::string& depth_png, double depth_per_metre, const Intrinsics& k,
                        const std::string& color_png, DepthFormat format) {
  if (!(depth_per_metre > 0)) throw std::invalid_argument("depth_per_metre must be positive");
  RgbdFrame f;
  f.intrinsics = k;
  f.depth = ReadDepthPng(depth_png);
  if (f.depth.width != k.width || f.depth.height != k.height) {
    throw std::runtime_error(depth_png + ": size " + std::to_string(f.depth.width) + "x" +
                             std::to_string(f.depth.height) + " does not match the intrinsics");
  }
  const double to_mm = 1000.0 / depth_per_metre;
  if (format == DepthFormat::kDisparity11) {
    DisparityToMillimetres(f.depth);
  } else if (to_mm != 1.0) {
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

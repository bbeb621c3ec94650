// Options and openings shared by several subcommands.
#include <unistd.h>
#include <chrono>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <sstream>

#include "commands.h"
#include "wayfind/sensors/image_io.h"
#include "wayfind/sensors/recording.h"
#include "wayfind/sim/dataset.h"

namespace wayfind::apps {

sensors::ColorImage SmoothnessImage(const stack::SmoothnessMap& m) {
  constexpr int kPx = 4, kGap = 4;
  sensors::ColorImage img;
  if (m.width <= 0 || m.height <= 0) return img;
  const int pw = m.width * kPx;
  img.Resize(4 * pw + 3 * kGap, m.height * kPx);
  std::fill(img.rgb.begin(), img.rgb.end(), uint8_t{255});
  auto ramp = [](double v, uint8_t* c) {  // 0 blue .. 1 red
    v = std::clamp(v, 0.0, 1.0);
    c[0] = static_cast<uint8_t>(255 * v);
    c[1] = static_cast<uint8_t>(255 * (1 - std::abs(2 * v - 1)));
    c[2] = static_cast<uint8_t>(255 * (1 - v));
  };
  for (int cy = 0; cy < m.height; ++cy) {
    for (int cx = 0; cx < m.width; ++cx) {
      const size_t c = static_cast<size_t>(cy) * m.width + cx;
      uint8_t col[4][3];
      const bool judged = std::isfinite(m.upd[c]);
      for (auto& k : col) k[0] = k[1] = k[2] = 60;
      if (judged) {
        ramp((1.0 - m.upd[c]) / (1.0 - std::sqrt(0.5)), col[0]);
        ramp(std::sqrt(std::max(0.0f, m.var[c])) / 0.02, col[1]);
        ramp(m.dnv[c] / 0.3, col[2]);
        const uint8_t rough[3] = {230, 0, 230}, ground[3] = {40, 170, 60};
        std::copy(m.rough[c] ? rough : ground, (m.rough[c] ? rough : ground) + 3, col[3]);
      }
      for (int panel = 0; panel < 4; ++panel) {
        for (int y = 0; y < kPx; ++y) {
          for (int x = 0; x < kPx; ++x) {
            const size_t px = (static_cast<size_t>(cy * kPx + y) * img.width) +
                              panel * (pw + kGap) + cx * kPx + x;
            std::copy(col[panel], col[panel] + 3, &img.rgb[3 * px]);
          }
        }
      }
    }
  }
  return img;
}

void AddStackOptions(CLI::App* cmd, StackArgs& a) {
  cmd->add_option("--method", a.method,
                  "Plane segmentation: cells (default), ransac (NAVI) or normals (the guide "
                  "paper)");
  cmd->add_option("--params", a.params,
                  "Stack parameters (YAML: one section per stage, as the README shows)");
}

bool LoadStackArgs(const StackArgs& a, stack::StackParams& p) {
  try {
    p = a.params.empty() ? stack::StackParams{} : stack::LoadStackParams(a.params);
    if (!a.method.empty()) p.planes.method = stack::PlaneMethodFromName(a.method);
    if (const std::string e = p.Validate(); !e.empty())
      throw std::invalid_argument("stack parameters: " + e);
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return false;
  }
  return true;
}

CLI::Validator FiniteRange(double lo, double hi) {
  return CLI::Validator(
      [lo, hi](std::string& s) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(s.c_str(), &end);
        if (end == s.c_str() || *end != '\0' || !std::isfinite(v) || v < lo || v > hi) {
          std::ostringstream m;
          m << "'" << s << "' is not a number in [" << lo << ", " << hi << "]";
          return m.str();
        }
        return {};
      },
      "FINITE in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
}

void AddCameraOverrideOptions(CLI::App* cmd, std::string& camera, std::string& noise) {
  cmd->add_option("--camera", camera,
                  "Replace the scenario's camera: kinect1, kinect2, realsense, realsense424 or "
                  "an intrinsics YAML file (width, height, fx, fy, cx, cy; optional lens "
                  "distortion k1, k2, p1, p2)");
  cmd->add_option("--noise", noise,
                  "Replace the noise model: ideal, kinect1, kinect2 or realsense (default: the "
                  "camera's own)");
}

void AddDepthFileOptions(CLI::App* cmd, DepthFileArgs& a) {
  cmd->add_option("DEPTH", a.depth, "16-bit depth PNG")->required();
  cmd->add_option("--intrinsics", a.intrinsics, "kinect1, kinect2 or a camera.yaml")
      ->capture_default_str();
  cmd->add_option("--fx", a.fx, "Focal length (px), instead of --intrinsics")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--fy", a.fy, "Focal length y (px); default fx")->check(CLI::PositiveNumber);
  cmd->add_option("--cx", a.cx, "Principal point x (px); default the centre");
  cmd->add_option("--cy", a.cy, "Principal point y (px); default the centre");
  cmd->add_option("--depth-per-metre", a.depth_per_metre,
                  "PNG units per metre: 1000 (mm) or 5000 (TUM); default the camera.yaml's "
                  "depth_scale, else 1000")
      ->check(CLI::PositiveNumber);
  AddDepthFormatOption(cmd, a.depth_format);
}

void AddDepthFormatOption(CLI::App* cmd, std::string& format) {
  cmd->add_option("--depth-format", format,
                  "depth (PNG units per --depth-per-metre) or disparity11 (raw 11-bit Kinect v1 "
                  "disparity, as libfreenect gives it: z = 1/(-0.0030711016 d + 3.3309495161) m)")
      ->check(CLI::IsMember({"depth", "disparity11"}))
      ->capture_default_str();
}

sensors::RgbdFrame ReadDepthFile(const DepthFileArgs& a, const std::string& color) {
  sensors::Intrinsics k;
  double yaml_scale = 1000;
  if (a.fx > 0) {
    const sensors::DepthImage d = sensors::ReadDepthPng(a.depth);
    k.width = d.width;
    k.height = d.height;
    k.fx = a.fx;
    k.fy = a.fy > 0 ? a.fy : a.fx;
    k.cx = a.cx > 0 ? a.cx : 0.5 * (d.width - 1);
    k.cy = a.cy > 0 ? a.cy : 0.5 * (d.height - 1);
  } else if (a.intrinsics == "kinect1") {
    k = sensors::Intrinsics::KinectV1();
  } else if (a.intrinsics == "kinect2") {
    k = sensors::Intrinsics::KinectV2();
  } else {
    k = sensors::ReadCameraYaml(a.intrinsics, &yaml_scale);
  }
  const double per_metre = a.depth_per_metre > 0 ? a.depth_per_metre : yaml_scale;
  return sensors::ReadRealFrame(a.depth, per_metre, k, color,
                                sensors::DepthFormatFromName(a.depth_format));
}

void AddBeltOption(CLI::App* cmd, std::string& path) {
  cmd->add_option("--belt", path,
                  "Send the belt's patterns to this serial device, FIFO or file (docs/belt.md)");
}

bool OpenBelt(const std::string& path, int baud, std::unique_ptr<feedback::BeltLink>& belt) {
  if (path.empty()) return true;
  try {
    belt = std::make_unique<feedback::BeltLink>(path, baud);
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return false;
  }
  return true;
}

void AddAudioOption(CLI::App* cmd, std::string& target, const std::string& what) {
  cmd->add_option("--audio", target,
                  "Where the guide's speech and beeps go: default (the machine's sound), none, "
                  "an ALSA device (hw:1,0, plughw:CARD=Headset, null) or FILE.wav" +
                      what)
      ->capture_default_str();
}

bool OpenAudio(const std::string& target, std::unique_ptr<feedback::AudioOut>& audio) {
  if (target.empty() || target == "none") return true;
  try {
    audio = std::make_unique<feedback::AudioOut>(target);
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return false;
  }
  if (audio->ok()) {
    std::cout << "audio: " << audio->status() << "\n";
  } else {
    std::cout << "audio: " << audio->status()
              << "; going on without sound (the console and the belt still work)\n";
    audio.reset();
  }
  return true;
}

namespace {
bool g_progress_shown = false;
std::chrono::steady_clock::time_point g_progress_last;
}  // namespace

void PrintProgress(const std::string& name, size_t seq, size_t nseq, uint64_t done, uint64_t total,
                   double fps) {
  static const bool tty = isatty(2);
  if (!tty) return;
  const auto now = std::chrono::steady_clock::now();
  if (g_progress_shown && done < total && now - g_progress_last < std::chrono::milliseconds(100))
    return;
  g_progress_last = now;
  g_progress_shown = true;
  const int width = 30;
  const int fill = total ? static_cast<int>(width * std::min(done, total) / total) : width;
  std::cerr << "\r[" << seq << "/" << nseq << "] " << name << " [" << std::string(fill, '=')
            << std::string(width - fill, ' ') << "] " << done << "/" << total << " frames, "
            << static_cast<int>(fps) << " fps\033[K" << std::flush;
}

void ClearProgress() {
  if (!g_progress_shown) return;
  g_progress_shown = false;
  std::cerr << "\r\033[K" << std::flush;
}

bool ApplyShard(const std::string& shard, std::vector<std::string>& names) {
  if (shard.empty()) return true;
  int i = 0, n = 0;
  char slash = 0;
  std::istringstream ss(shard);
  if (!(ss >> i >> slash >> n) || slash != '/' || !ss.eof() || n < 1 || i < 0 || i >= n) {
    std::cerr << "error: --shard must be i/N with 0 <= i < N, got '" << shard << "'\n";
    return false;
  }
  names = sim::ShardOf(names, i, n);
  return true;
}

}  // namespace wayfind::apps

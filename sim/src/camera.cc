#include "wayfind/sim/camera.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <filesystem>
#include <stdexcept>

namespace wayfind::sim {

sensors::Intrinsics IntrinsicsFor(const std::string& camera) {
  if (camera == "kinect1") return sensors::Intrinsics::KinectV1();
  if (camera == "kinect2") return sensors::Intrinsics::KinectV2();
  if (camera == "realsense") return sensors::Intrinsics{640, 480, 385.0, 385.0, 319.5, 239.5};
  if (camera == "realsense424") return sensors::Intrinsics{424, 240, 213.0, 213.0, 211.5, 119.5};
  if (!std::filesystem::is_regular_file(camera)) {
    throw std::invalid_argument(
        "unknown camera '" + camera +
        "': use kinect1, kinect2, realsense, realsense424 or an intrinsics YAML file");
  }
  sensors::Intrinsics k;
  try {
    const YAML::Node n = YAML::LoadFile(camera);
    for (const char* key : {"width", "height", "fx", "fy", "cx", "cy"}) {
      if (!n[key]) throw std::invalid_argument(camera + ": missing field '" + key + "'");
    }
    k.width = n["width"].as<int>();
    k.height = n["height"].as<int>();
    k.fx = n["fx"].as<double>();
    k.fy = n["fy"].as<double>();
    k.cx = n["cx"].as<double>();
    k.cy = n["cy"].as<double>();
    for (auto [key, dst] : {std::pair{"k1", &k.k1}, std::pair{"k2", &k.k2}, std::pair{"p1", &k.p1},
                            std::pair{"p2", &k.p2}}) {
      if (n[key]) *dst = n[key].as<double>();
    }
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(camera + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  if (const std::string err = k.Validate(); !err.empty()) {
    throw std::invalid_argument(camera + ": " + err);
  }
  return k;
}

NoiseKind DefaultNoiseFor(const std::string& camera) {
  if (camera == "kinect2") return NoiseKind::kKinectV2;
  if (camera.rfind("realsense", 0) == 0) return NoiseKind::kRealSense;
  return NoiseKind::kKinectV1;
}

SimCamera::SimCamera(Renderer& renderer, const CameraConfig& config, uint64_t seed)
    : renderer_(renderer), config_(config), seed_(seed), rng_(seed) {
  if (const std::string err = config.intrinsics.Validate(); !err.empty()) {
    throw std::invalid_argument("camera intrinsics: " + err);
  }
}

sensors::Intrinsics ScaledIntrinsics(const sensors::Intrinsics& k, int factor) {
  if (factor < 1) throw std::invalid_argument("ScaledIntrinsics: factor must be >= 1");
  sensors::Intrinsics s = k;
  s.width = k.width / factor;
  s.height = k.height / factor;
  s.fx = k.fx / factor;
  s.fy = k.fy / factor;
  s.cx = (k.cx + 0.5) / factor - 0.5;
  s.cy = (k.cy + 0.5) / factor - 0.5;
  return s;
}

void SimCamera::CaptureFrame(const Eigen::Isometry3d& X_WC, sensors::TimestampNs stamp_ns,
                             uint64_t index, sensors::RgbdFrame& frame) {
  std::seed_seq seq{static_cast<uint32_t>(seed_), static_cast<uint32_t>(seed_ >> 32),
                    static_cast<uint32_t>(index), static_cast<uint32_t>(index >> 32)};
  rng_.seed(seq);
  sequence_ = index;
  Capture(X_WC, stamp_ns, frame);
}

void SimCamera::Capture(const Eigen::Isometry3d& X_WC, sensors::TimestampNs stamp_ns,
                        sensors::RgbdFrame& frame) {
  const sensors::Intrinsics& k = config_.intrinsics;
  RenderRequest req;
  req.color = config_.color;
  req.labels = true;
  req.incidence = config_.noise != NoiseKind::kIdeal;
  renderer_.Render(X_WC, k, req, view_);
  CleanDepth in;
  in.k = &k;
  in.depth_m = &view_.depth_m;
  in.cos_incidence = &view_.cos_incidence;
  switch (config_.noise) {
    case NoiseKind::kIdeal:
      ApplyIdeal(in, frame.depth);
      break;
    case NoiseKind::kKinectV1:
      ApplyKinectV1(in, config_.kinect1, rng_, frame.depth);
      break;
    case NoiseKind::kKinectV2:
      ApplyKinectV2(in, config_.kinect2, rng_, frame.depth);
      break;
    case NoiseKind::kRealSense:
      ApplyRealSense(in, config_.realsense, rng_, frame.depth);
      break;
  }
  frame.stamp_ns = stamp_ns;
  frame.sequence = sequence_++;
  frame.intrinsics = k;
  if (config_.color) {
    frame.color.width = k.width;
    frame.color.height = k.height;
    frame.color.rgb = view_.rgb;
  } else {
    frame.color = {};
  }
}

void SimCamera::RenderColor(const Eigen::Isometry3d& X_WC, sensors::ColorImage& color) {
  RenderRequest req;
  req.color = true;
  req.labels = false;
  renderer_.Render(X_WC, config_.intrinsics, req, color_view_);
  color.width = config_.intrinsics.width;
  color.height = config_.intrinsics.height;
  color.rgb = color_view_.rgb;
}

}  // namespace wayfind::sim

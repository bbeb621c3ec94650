// A simulated RGB-D camera: the renderer plus a noise model, producing the same
// sensors::RgbdFrame a real camera does, and the ground-truth labels beside it.
#pragma once

#include <cstdint>
#include <random>
#include <string>

#include "wayfind/sim/noise.h"
#include "wayfind/sim/renderer.h"

namespace wayfind::sim {

struct CameraConfig {
  std::string model = "kinect1";  // name for reports
  sensors::Intrinsics intrinsics = sensors::Intrinsics::KinectV1();
  NoiseKind noise = NoiseKind::kKinectV1;
  KinectV1Params kinect1;
  KinectV2Params kinect2;
  RealSenseParams realsense;
  bool color = true;
};

/// "kinect1" (640x480, fx = fy = 576, as the real IR camera is calibrated), "kinect2"
/// (512x424, 70.6 x 60 deg), "realsense" (D435-class depth, 640x480, fx = fy = 385),
/// "realsense424" (424x240, fx = fy = 213), or a YAML file with width, height, fx, fy, cx,
/// cy (and optionally k1, k2, p1, p2). Throws std::invalid_argument with the reason.
sensors::Intrinsics IntrinsicsFor(const std::string& camera);
/// The noise model that goes with a camera name: kinect2 for "kinect2", realsense for
/// "realsense*", else kinect1.
NoiseKind DefaultNoiseFor(const std::string& camera);

/// The same camera with an image `factor` times smaller in each direction (pixel centres
/// kept: cx' = (cx + 0.5) / factor - 0.5).
sensors::Intrinsics ScaledIntrinsics(const sensors::Intrinsics& k, int factor);

class SimCamera {
 public:
  /// `renderer` must outlive the camera and hold the scene already uploaded.
  SimCamera(Renderer& renderer, const CameraConfig& config, uint64_t seed);

  /// Renders and applies noise at camera pose X_WC (optical frame C in world W).
  /// `frame` buffers are reused. Labels of the clean view are in view() afterwards.
  void Capture(const Eigen::Isometry3d& X_WC, sensors::TimestampNs stamp_ns,
               sensors::RgbdFrame& frame);
  /// The same for frame number `index`: its noise comes from a generator seeded with
  /// (seed, index) alone, so any frame can be made again without the frames before it.
  void CaptureFrame(const Eigen::Isometry3d& X_WC, sensors::TimestampNs stamp_ns, uint64_t index,
                    sensors::RgbdFrame& frame);

  /// The clean rendering of the last capture (depth, colour, class and instance ids).
  const RenderedView& view() const { return view_; }
  /// Whether captures render colour (off saves the colour pass when nothing reads it).
  void set_color(bool on) { config_.color = on; }
  /// The colour image alone at X_WC. Colour has no noise, so these are the bytes a capture
  /// with colour at that pose holds.
  void RenderColor(const Eigen::Isometry3d& X_WC, sensors::ColorImage& color);
  const CameraConfig& config() const { return config_; }

 private:
  Renderer& renderer_;
  CameraConfig config_;
  uint64_t seed_;
  std::mt19937_64 rng_;
  RenderedView view_;
  RenderedView color_view_;  // RenderColor's, apart from the capture's labels
  uint64_t sequence_ = 0;
};

}  // namespace wayfind::sim

// Recorded sequences and single real frames as sources.
//
// TumSequence reads a folder in the TUM RGB-D layout (ours from `wayfind dataset`, or a public
// TUM sequence): associations.txt (or depth.txt with rgb.txt matched by nearest time stamp),
// depth PNGs at 1/5000 m (converted to millimetres), colour PNGs, intrinsics from camera.yaml
// (or given), and IMU samples from imu0/data.csv + imu0/attitude.csv (EuRoC) or
// accelerometer.txt. Throws std::runtime_error naming the file and line on bad input.
#pragma once

#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "wayfind/sensors/safe_io.h"
#include "wayfind/sensors/sources.h"

namespace wayfind::sensors {

/// What a depth PNG's 16-bit values are.
enum class DepthFormat {
  kScaled,       // depth in units of 1/depth_per_metre m (0 = no reading)
  kDisparity11,  // raw 11-bit Kinect v1 disparity, as libfreenect delivers it
};
/// "depth" or "disparity11"; throws std::invalid_argument naming the choices.
DepthFormat DepthFormatFromName(const std::string& name);

/// Raw 11-bit Kinect v1 disparity to millimetres, in place, by the obstacle paper's formula
/// (after Burrus): z = 1 / (-0.0030711016 d + 3.3309495161) m. 2047 (no reading) and values
/// at or past the formula's pole (d >= 1084) become 0.
void DisparityToMillimetres(DepthImage& d);

struct TumFrameEntry {
  TimestampNs stamp_ns = 0;
  std::string depth_path;  // absolute or relative to the sequence folder
  std::string rgb_path;    // may be empty
};

class TumSequence final : public RgbdSource {
 public:
  /// `intrinsics` overrides camera.yaml; one of the two must be there.
  explicit TumSequence(const std::string& dir, std::optional<Intrinsics> intrinsics = std::nullopt);
  bool Next(RgbdFrame& frame) override;
  Intrinsics intrinsics() const override { return k_; }
  std::string description() const override { return "TUM sequence " + dir_; }
  size_t size() const { return frames_.size(); }
  /// The IMU samples of the sequence, in time order.
  const std::vector<ImuSample>& imu_samples() const { return imu_; }
  /// Depth PNG unit: 5000 per metre in TUM sequences.
  double depth_per_metre() const { return depth_per_metre_; }
  /// Read the depth PNGs as raw Kinect disparity instead (depth_per_metre then unused).
  void set_depth_format(DepthFormat f) { format_ = f; }

 private:
  std::string dir_;
  Intrinsics k_;
  double depth_per_metre_ = 5000.0;
  DepthFormat format_ = DepthFormat::kScaled;
  std::vector<TumFrameEntry> frames_;
  std::vector<ImuSample> imu_;
  size_t next_ = 0;
};

/// The IMU samples of a TumSequence as an ImuSource.
class TumImu final : public ImuSource {
 public:
  explicit TumImu(const TumSequence& seq) : samples_(seq.imu_samples()) {}
  std::optional<ImuSample> Next() override {
    if (next_ >= samples_.size()) return std::nullopt;
    return samples_[next_++];
  }
  std::string description() const override { return "recorded IMU"; }

 private:
  const std::vector<ImuSample>& samples_;
  size_t next_ = 0;
};

/// One real depth frame (and optional colour) with given intrinsics. `depth_per_metre` is
/// 1000 for millimetre PNGs and 5000 for TUM ones; values become millimetres. With
/// kDisparity11 the values are raw disparity (DisparityToMillimetres).
RgbdFrame ReadRealFrame(const std::string& depth_png, double depth_per_metre, const Intrinsics& k,
                        const std::string& color_png = "",
                        DepthFormat format = DepthFormat::kScaled);

/// TUM-style time stamp: seconds with 6 decimals.
std::string TumStamp(TimestampNs ns);

/// Millimetres -> the TUM depth unit (5000 per metre), saturating at 65535.
void ToTumDepth(const DepthImage& mm, DepthImage& tum);

/// One IMU sample as a line of accelerometer.txt, of imu0/data.csv and (when it has an
/// attitude) of imu0/attitude.csv.
void WriteImuRows(std::ostream& accelerometer_txt, std::ostream& imu_csv,
                  std::ostream& attitude_csv, const ImuSample& s);

/// A text file written as it goes under a temporary name (AtomicFile) and given its name by
/// Close(); numbers with 9 fixed decimals. Throws std::runtime_error naming the path.
class TextFileWriter {
 public:
  explicit TextFileWriter(std::string path);
  ~TextFileWriter();
  std::ostream& out();
  void Close();

 private:
  std::unique_ptr<AtomicFile> file_;
};

/// Writes a session as it happens in the layout TumSequence reads (that of `wayfind dataset`,
/// without ground truth): depth/ (PNG, value / 5000 = z in metres) and rgb/ PNGs named by time
/// stamp, depth.txt rgb.txt associations.txt, accelerometer.txt, imu0/data.csv,
/// imu0/attitude.csv and camera.yaml. Images go through temporary names; the text files stream
/// under "<name>.tmp" and get their names in Close(). Memory does not grow with the frames.
class TumWriter {
 public:
  /// Creates `dir`. Throws std::runtime_error when it cannot.
  TumWriter(const std::string& dir, const Intrinsics& k, const std::string& source);
  ~TumWriter();  // closes when Close() was not called (errors are then swallowed)
  TumWriter(const TumWriter&) = delete;
  TumWriter& operator=(const TumWriter&) = delete;
  void AddFrame(const RgbdFrame& frame);
  void AddImu(const ImuSample& sample);
  /// Finishes the text files. Throws std::runtime_error on a write failure.
  void Close();
  uint64_t frames() const { return frames_; }
  uint64_t imu_samples() const { return imu_samples_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  uint64_t frames_ = 0, imu_samples_ = 0;
};

/// The text of a camera.yaml, the one writer beside ReadCameraYaml, the one reader: a comment
/// line, `extra` keys (model, noise, source, ...) in order, the intrinsics (10 significant
/// digits), depth_scale (PNG units per metre) and `tail` (further key: value lines) as given.
std::string CameraYamlText(const std::string& comment, const Intrinsics& k, double depth_scale,
                           const std::vector<std::pair<std::string, std::string>>& extra = {},
                           const std::string& tail = "");
/// Parses the "key: value" lines of a camera.yaml (width, height, fx, fy, cx, cy, and the
/// lens distortion k1, k2, p1, p2 when present).
/// `depth_scale`, when given, receives the file's `depth_scale` (PNG units per metre) or is
/// left as it is when the file has none.
Intrinsics ReadCameraYaml(const std::string& path, double* depth_scale = nullptr);
/// The same from the file's text; `path` names it in messages.
Intrinsics ParseCameraYaml(const std::string& text, const std::string& path,
                           double* depth_scale = nullptr);

}  // namespace wayfind::sensors

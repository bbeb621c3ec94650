// The OpenNI2 backend (built when libopenni2-dev is found).
#include "wayfind/sensors/openni2.h"

#include <OpenNI.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "wayfind/sensors/oni_file.h"

namespace wayfind::sensors {
namespace {
namespace fs = std::filesystem;

void Initialise() {
  static std::once_flag once;
  static std::string error;
  std::call_once(once, [] {
    if (openni::OpenNI::initialize() != openni::STATUS_OK) {
      error = std::string("OpenNI2 did not initialise: ") + openni::OpenNI::getExtendedError();
      return;
    }
  });
  if (!error.empty()) throw std::runtime_error(error);
}

// Connected cameras as (URI, vendor and name). The Dummy device lists itself once opened; it
// is not a camera.
std::vector<std::pair<std::string, std::string>> Cameras() {
  openni::Array<openni::DeviceInfo> list;
  openni::OpenNI::enumerateDevices(&list);
  std::vector<std::pair<std::string, std::string>> out;
  for (int i = 0; i < list.getSize(); ++i) {
    if (std::string(list[i].getUri()) == "Dummy") continue;
    out.emplace_back(list[i].getUri(), std::string(list[i].getVendor()) + " " + list[i].getName());
  }
  return out;
}

bool IsFile(const std::string& uri) {
  return uri.size() > 4 && uri.compare(uri.size() - 4, 4, ".oni") == 0;
}

bool IsDepthFormat(openni::PixelFormat f) {
  return f == openni::PIXEL_FORMAT_DEPTH_1_MM || f == openni::PIXEL_FORMAT_DEPTH_100_UM;
}

// The supported mode closest to the wanted size and rate, among those `accept` allows.
template <typename Accept>
bool ChooseMode(const openni::SensorInfo& info, int w, int h, int fps, Accept accept,
                openni::VideoMode& out) {
  const auto& modes = info.getSupportedVideoModes();
  double best = 1e18;
  for (int i = 0; i < modes.getSize(); ++i) {
    const auto& m = modes[i];
    if (!accept(m.getPixelFormat())) continue;
    const double cost = std::abs(m.getResolutionX() * m.getResolutionY() - w * h) +
                        1000.0 * std::abs(m.getFps() - fps);
    if (cost < best) {
      best = cost;
      out = m;
    }
  }
  return best < 1e18;
}

class OpenNi2Source final : public RgbdSource {
 public:
  explicit OpenNi2Source(const OpenNi2Options& o) : opt_(o) {
    Initialise();
    std::string uri = o.uri == "openni" ? "" : o.uri;
    if (uri.empty()) {
      const auto list = Cameras();
      if (list.empty()) {
        throw std::runtime_error(
            "no OpenNI2 camera found: check that it is plugged in and powered (lsusb), that "
            "this user may access it (udev rules), and that a Kinect v1 has libfreenect's "
            "OpenNI2 driver");
      }
      uri = list[0].first;
    }
    uri_ = uri;
    if (device_.open(uri.c_str()) != openni::STATUS_OK) {
      throw std::runtime_error("cannot open OpenNI2 device '" + uri +
                               "': " + openni::OpenNI::getExtendedError());
    }
    if (!device_.hasSensor(openni::SENSOR_DEPTH) ||
        depth_.create(device_, openni::SENSOR_DEPTH) != openni::STATUS_OK) {
      Close();
      throw std::runtime_error("OpenNI2 device '" + uri + "' has no depth stream");
    }
    openni::VideoMode mode;
    if (ChooseMode(depth_.getSensorInfo(), o.width, o.height, o.fps, IsDepthFormat, mode)) {
      depth_.setVideoMode(mode);
    }
    if (depth_.isPropertySupported(openni::STREAM_PROPERTY_MIRRORING))
      depth_.setMirroringEnabled(false);
    if (o.color && device_.hasSensor(openni::SENSOR_COLOR) &&
        color_.create(device_, openni::SENSOR_COLOR) == openni::STATUS_OK) {
      has_color_ = true;
      const auto dm = depth_.getVideoMode();
      openni::VideoMode cm;
      if (ChooseMode(
              color_.getSensorInfo(), dm.getResolutionX(), dm.getResolutionY(), dm.getFps(),
              [](openni::PixelFormat f) { return f == openni::PIXEL_FORMAT_RGB888; }, cm)) {
        color_.setVideoMode(cm);
      }
      if (color_.isPropertySupported(openni::STREAM_PROPERTY_MIRRORING))
        color_.setMirroringEnabled(false);
      if (o.registration &&
          device_.isImageRegistrationModeSupported(openni::IMAGE_REGISTRATION_DEPTH_TO_COLOR)) {
        device_.setImageRegistrationMode(openni::IMAGE_REGISTRATION_DEPTH_TO_COLOR);
        registered_ = true;
      }
      device_.setDepthColorSyncEnabled(true);
    }
    if (depth_.start() != openni::STATUS_OK) {
      Close();
      throw std::runtime_error("cannot start the depth stream of '" + uri +
                               "': " + openni::OpenNI::getExtendedError());
    }
    if (has_color_ && color_.start() != openni::STATUS_OK) has_color_ = false;
    const auto dm = depth_.getVideoMode();
    double hfov = depth_.getHorizontalFieldOfView(), vfov = depth_.getVerticalFieldOfView();
    if (!(hfov > 0.1 && vfov > 0.1)) {  // not reported: Kinect v1
      const auto k1 = Intrinsics::KinectV1();
      hfov = 2 * std::atan(k1.width / (2 * k1.fx));
      vfov = 2 * std::atan(k1.height / (2 * k1.fy));
      fov_assumed_ = true;
    }
    k_ = Intrinsics::FromFov(dm.getResolutionX(), dm.getResolutionY(), hfov * 180 / M_PI,
                             vfov * 180 / M_PI);
    if (!o.record_oni.empty()) {
      record_tmp_ = o.record_oni + ".tmp.oni";
      // OpenNI opens the name itself and would follow a symlink planted there: whatever is
      // there is removed first (removing a symlink never touches its target).
      std::error_code rm_ec;
      std::filesystem::remove(record_tmp_, rm_ec);
      if (recorder_.create(record_tmp_.c_str()) != openni::STATUS_OK ||
          recorder_.attach(depth_) != openni::STATUS_OK ||
          (has_color_ && recorder_.attach(color_, true) != openni::STATUS_OK) ||
          recorder_.start() != openni::STATUS_OK) {
        Close();
        throw std::runtime_error("cannot record to " + o.record_oni + ": " +
                                 openni::OpenNI::getExtendedError());
      }
      recording_ = true;
    }
  }

  ~OpenNi2Source() override { Close(); }

  bool Next(RgbdFrame& frame) override {
    while (true) {
      const auto s = Read(frame, 1.0);
      if (s == ReadStatus::kFrame) return true;
      if (s == ReadStatus::kEnd) return false;
    }
  }

  ReadStatus Read(RgbdFrame& frame, double timeout_s) override {
    openni::VideoStream* streams[] = {&depth_};
    int ready = -1;
    if (openni::OpenNI::waitForAnyStream(streams, 1, &ready,
                                         std::max(1, static_cast<int>(timeout_s * 1000))) !=
        openni::STATUS_OK)
      return ReadStatus::kTimeout;
    if (depth_.readFrame(&dframe_) != openni::STATUS_OK || !dframe_.isValid())
      return ReadStatus::kTimeout;
    CopyDepth(frame);
    frame.color.width = frame.color.height = 0;
    frame.color.rgb.clear();
    if (has_color_) {
      openni::VideoStream* cs[] = {&color_};
      if (openni::OpenNI::waitForAnyStream(cs, 1, &ready, 50) == openni::STATUS_OK &&
          color_.readFrame(&cframe_) == openni::STATUS_OK && cframe_.isValid()) {
        CopyColor(frame);
      }
    }
    ++read_;
    return ReadStatus::kFrame;
  }

  Intrinsics intrinsics() const override { return k_; }

  std::string description() const override {
    std::string d = "OpenNI2 device " + uri_ + ", " + std::to_string(k_.width) + "x" +
                    std::to_string(k_.height) + " depth";
    if (has_color_) d += registered_ ? " + colour (registered)" : " + colour (not registered)";
    if (fov_assumed_) d += ", field of view not reported: Kinect v1 assumed";
    return d;
  }

 private:
  void CopyDepth(RgbdFrame& f) {
    const int w = dframe_.getWidth(), h = dframe_.getHeight();
    if (f.depth.width != w || f.depth.height != h) f.depth.Resize(w, h);
    const bool um100 = dframe_.getVideoMode().getPixelFormat() == openni::PIXEL_FORMAT_DEPTH_100_UM;
    const auto* base = static_cast<const uint8_t*>(dframe_.getData());
    const int stride = dframe_.getStrideInBytes();
    for (int v = 0; v < h; ++v) {
      const auto* row = reinterpret_cast<const uint16_t*>(base + static_cast<size_t>(v) * stride);
      uint16_t* out = f.depth.mm.data() + static_cast<size_t>(v) * w;
      if (um100) {
        for (int u = 0; u < w; ++u) out[u] = static_cast<uint16_t>((row[u] + 5) / 10);
      } else {
        std::copy(row, row + w, out);
      }
    }
    const uint64_t ts = dframe_.getTimestamp();  // microseconds, device clock
    if (!have_first_) {
      first_ts_ = ts;
      have_first_ = true;
    }
    f.stamp_ns = static_cast<TimestampNs>(ts >= first_ts_ ? ts - first_ts_ : 0) * 1000;
    f.sequence = read_;
    f.intrinsics = k_;
    if (k_.width != w || k_.height != h) {  // the mode changed under us: scale
      f.intrinsics = Intrinsics::FromFov(w, h, 2 * std::atan(k_.width / (2 * k_.fx)) * 180 / M_PI,
                                         2 * std::atan(k_.height / (2 * k_.fy)) * 180 / M_PI);
    }
  }

  void CopyColor(RgbdFrame& f) {
    if (cframe_.getVideoMode().getPixelFormat() != openni::PIXEL_FORMAT_RGB888) return;
    // On the depth grid (nearest pixel when the sizes differ).
    ResampleRgbNearest(static_cast<const uint8_t*>(cframe_.getData()), cframe_.getWidth(),
                       cframe_.getHeight(), static_cast<size_t>(cframe_.getStrideInBytes()),
                       f.depth.width, f.depth.height, f.color);
  }

  void Close() {
    if (recording_) recorder_.stop();
    dframe_.release();
    cframe_.release();
    // The Dummy driver's frame threads set their running flag only once they have started
    // (a stop() just after start() is lost) and outlive stop() by a frame period, crashing on
    // a destroyed stream: give them time on both sides.
    const bool dummy = uri_ == "Dummy";
    if (dummy) std::this_thread::sleep_for(std::chrono::milliseconds(100));
    if (color_.isValid()) color_.stop();
    if (depth_.isValid()) depth_.stop();
    if (dummy) std::this_thread::sleep_for(std::chrono::milliseconds(100));
    // The recorder goes once no frame can reach it: destroyed while a driver's thread still
    // delivered one, OpenNI2 deadlocked (its recorder's lock against the stream's).
    if (recording_) {
      recorder_.destroy();
      recording_ = false;
      std::error_code ec;
      fs::rename(record_tmp_, opt_.record_oni, ec);
    }
    if (color_.isValid()) color_.destroy();
    if (depth_.isValid()) depth_.destroy();
    if (device_.isValid()) device_.close();
  }

  OpenNi2Options opt_;
  std::string uri_;
  bool has_color_ = false, registered_ = false, fov_assumed_ = false;
  bool recording_ = false;
  std::string record_tmp_;
  openni::Device device_;
  openni::VideoStream depth_, color_;
  openni::VideoFrameRef dframe_, cframe_;
  openni::Recorder recorder_;
  Intrinsics k_;
  uint64_t read_ = 0;
  uint64_t first_ts_ = 0;
  bool have_first_ = false;
};

}  // namespace

bool OpenNi2Built() { return true; }

std::vector<std::string> ListOpenNi2Devices() {
  Initialise();
  std::vector<std::string> out;
  for (const auto& [uri, name] : Cameras()) out.push_back(uri + " (" + name + ")");
  return out;
}

std::unique_ptr<RgbdSource> OpenOpenNi2(const OpenNi2Options& options) {
  // A recording plays through our own reader (oni_file.h), at its recorded pace: Debian's
  // OniFile driver (2.2.0.33) delivers no frame, and its player thread can crash the program
  // when the recording is closed.
  if (IsFile(options.uri)) {
    if (!options.record_oni.empty())
      throw std::runtime_error("cannot record " + options.uri + " again: it is a recording");
    return OpenOniFile({options.uri, options.color, true});
  }
  return std::make_unique<OpenNi2Source>(options);
}

int OniFrameCount(const std::string& path) {
  Initialise();
  if (!fs::exists(path)) throw std::runtime_error("no such recording: " + path);
  openni::Device dev;
  if (dev.open(path.c_str()) != openni::STATUS_OK)
    throw std::runtime_error("cannot open " + path + ": " + openni::OpenNI::getExtendedError());
  openni::VideoStream depth;
  int n = -1;
  if (depth.create(dev, openni::SENSOR_DEPTH) == openni::STATUS_OK) {
    if (auto* pc = dev.getPlaybackControl()) n = pc->getNumberOfFrames(depth);
    depth.destroy();
  }
  dev.close();
  if (n < 0) throw std::runtime_error(path + " has no depth stream");
  return n;
}

}  // namespace wayfind::sensors

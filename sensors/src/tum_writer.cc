#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "wayfind/sensors/image_io.h"
#include "wayfind/sensors/recording.h"

namespace wayfind::sensors {
namespace fs = std::filesystem;

std::string TumStamp(TimestampNs ns) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%lld.%06lld", static_cast<long long>(ns / 1000000000),
                static_cast<long long>((ns % 1000000000) / 1000));
  return buf;
}

namespace {
// A text file written as it goes under "<path>.tmp" and renamed by Close().
struct StreamFile {
  explicit StreamFile(std::string p) : path(std::move(p)), out(path + ".tmp", std::ios::trunc) {
    if (!out) throw std::runtime_error(path + ": cannot open for writing");
    out.setf(std::ios::fixed);
    out.precision(9);
  }
  void Close() {
    out.close();
    if (!out) throw std::runtime_error(path + ": write failed");
    fs::rename(path + ".tmp", path);
  }
  std::string path;
  std::ofstream out;
};
}  // namespace

struct TumWriter::Impl {
  explicit Impl(const fs::path& d)
      : dir(d),
        rgb_txt((d / "rgb.txt").string()),
        depth_txt((d / "depth.txt").string()),
        assoc((d / "associations.txt").string()),
        acc((d / "accelerometer.txt").string()),
        imu_csv((d / "imu0" / "data.csv").string()),
        att_csv((d / "imu0" / "attitude.csv").string()) {}
  fs::path dir;
  StreamFile rgb_txt, depth_txt, assoc, acc, imu_csv, att_csv;
  DepthImage tum_depth;
  bool closed = false;
};

TumWriter::TumWriter(const std::string& dir, const Intrinsics& k, const std::string& source) {
  std::error_code ec;
  for (const char* sub : {"rgb", "depth", "imu0"}) {
    fs::create_directories(fs::path(dir) / sub, ec);
    if (ec) throw std::runtime_error(dir + ": cannot create: " + ec.message());
  }
  impl_ = std::make_unique<Impl>(dir);
  const std::string head = "# recorded by wayfind from " + source + "\n";
  impl_->rgb_txt.out << "# color images\n" << head << "# timestamp filename\n";
  impl_->depth_txt.out << "# depth images (value / 5000 = metres)\n"
                       << head << "# timestamp filename\n";
  impl_->assoc.out << "# timestamp depth timestamp rgb\n";
  impl_->acc.out << "# accelerometer data (IMU frame: x forward, y left, z up)\n"
                 << head << "# timestamp ax ay az\n";
  impl_->imu_csv.out << "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],"
                        "w_RS_S_z [rad s^-1],a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],"
                        "a_RS_S_z [m s^-2]\n";
  impl_->att_csv.out << "#timestamp [ns],roll [rad],pitch [rad],yaw [rad]\n";
  std::ostringstream cam;
  cam << "# depth/ and rgb/ intrinsics (pixels); depth PNG value / 5000 = z in metres\n"
      << "source: " << source << "\nwidth: " << k.width << "\nheight: " << k.height
      << "\nfx: " << k.fx << "\nfy: " << k.fy << "\ncx: " << k.cx << "\ncy: " << k.cy
      << "\ndepth_scale: 5000\n";
  WriteFileAtomic((fs::path(dir) / "camera.yaml").string(), cam.str());
}

TumWriter::~TumWriter() {
  if (impl_ && !impl_->closed) {
    try {
      Close();
    } catch (const std::exception&) {
    }
  }
}

void TumWriter::AddFrame(const RgbdFrame& f) {
  if (f.depth.empty()) return;
  const std::string stamp = TumStamp(f.stamp_ns);
  const std::string depth_name = "depth/" + stamp + ".png";
  auto& d = impl_->tum_depth;
  if (d.width != f.depth.width || d.height != f.depth.height)
    d.Resize(f.depth.width, f.depth.height);
  for (size_t i = 0; i < f.depth.mm.size(); ++i)
    d.mm[i] = static_cast<uint16_t>(std::min<uint32_t>(65535u, f.depth.mm[i] * 5u));
  WriteDepthPng((impl_->dir / depth_name).string(), d);
  impl_->depth_txt.out << stamp << " " << depth_name << "\n";
  if (!f.color.empty()) {
    const std::string rgb_name = "rgb/" + stamp + ".png";
    WriteColorPng((impl_->dir / rgb_name).string(), f.color);
    impl_->rgb_txt.out << stamp << " " << rgb_name << "\n";
    impl_->assoc.out << stamp << " " << depth_name << " " << stamp << " " << rgb_name << "\n";
  } else {
    impl_->assoc.out << stamp << " " << depth_name << "\n";
  }
  ++frames_;
}

void TumWriter::AddImu(const ImuSample& s) {
  const auto& a = s.accel_mps2;
  const auto& w = s.gyro_radps;
  impl_->acc.out << TumStamp(s.stamp_ns) << " " << a.x() << " " << a.y() << " " << a.z() << "\n";
  impl_->imu_csv.out << s.stamp_ns << "," << w.x() << "," << w.y() << "," << w.z() << "," << a.x()
                     << "," << a.y() << "," << a.z() << "\n";
  if (s.rpy_rad) {
    impl_->att_csv.out << s.stamp_ns << "," << (*s.rpy_rad)[0] << "," << (*s.rpy_rad)[1] << ","
                       << (*s.rpy_rad)[2] << "\n";
  }
  ++imu_samples_;
}

void TumWriter::Close() {
  if (impl_->closed) return;
  impl_->closed = true;
  for (auto* f : {&impl_->rgb_txt, &impl_->depth_txt, &impl_->assoc, &impl_->acc, &impl_->imu_csv,
                  &impl_->att_csv})
    f->Close();
}

}  // namespace wayfind::sensors

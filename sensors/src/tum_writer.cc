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

void ToTumDepth(const DepthImage& mm, DepthImage& tum) {
  if (tum.width != mm.width || tum.height != mm.height) tum.Resize(mm.width, mm.height);
  for (size_t i = 0; i < mm.mm.size(); ++i)
    tum.mm[i] = static_cast<uint16_t>(std::min<uint32_t>(65535u, mm.mm[i] * 5u));
}

TextFileWriter::TextFileWriter(std::string path)
    : file_(std::make_unique<AtomicFile>(std::move(path))) {
  file_->stream().setf(std::ios::fixed);
  file_->stream().precision(9);
}

TextFileWriter::~TextFileWriter() = default;

std::ostream& TextFileWriter::out() { return file_->stream(); }

void TextFileWriter::Close() { file_->Commit(); }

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
  TextFileWriter rgb_txt, depth_txt, assoc, acc, imu_csv, att_csv;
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
  impl_->rgb_txt.out() << "# color images\n" << head << "# timestamp filename\n";
  impl_->depth_txt.out() << "# depth images (value / 5000 = metres)\n"
                         << head << "# timestamp filename\n";
  impl_->assoc.out() << "# timestamp depth timestamp rgb\n";
  impl_->acc.out() << "# accelerometer data (IMU frame: x forward, y left, z up)\n"
                   << head << "# timestamp ax ay az\n";
  impl_->imu_csv.out() << "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],"
                          "w_RS_S_z [rad s^-1],a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],"
                          "a_RS_S_z [m s^-2]\n";
  impl_->att_csv.out() << "#timestamp [ns],roll [rad],pitch [rad],yaw [rad]\n";
  WriteFileAtomic(
      (fs::path(dir) / "camera.yaml").string(),
      CameraYamlText("depth/ and rgb/ intrinsics (pixels); depth PNG value / 5000 = z in metres", k,
                     5000, {{"source", source}}));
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
  ToTumDepth(f.depth, impl_->tum_depth);
  WriteDepthPng((impl_->dir / depth_name).string(), impl_->tum_depth);
  impl_->depth_txt.out() << stamp << " " << depth_name << "\n";
  if (!f.color.empty()) {
    const std::string rgb_name = "rgb/" + stamp + ".png";
    WriteColorPng((impl_->dir / rgb_name).string(), f.color);
    impl_->rgb_txt.out() << stamp << " " << rgb_name << "\n";
    impl_->assoc.out() << stamp << " " << depth_name << " " << stamp << " " << rgb_name << "\n";
  } else {
    impl_->assoc.out() << stamp << " " << depth_name << "\n";
  }
  ++frames_;
}

void WriteImuRows(std::ostream& acc, std::ostream& imu_csv, std::ostream& att_csv,
                  const ImuSample& s) {
  const auto& a = s.accel_mps2;
  const auto& w = s.gyro_radps;
  acc << TumStamp(s.stamp_ns) << " " << a.x() << " " << a.y() << " " << a.z() << "\n";
  imu_csv << s.stamp_ns << "," << w.x() << "," << w.y() << "," << w.z() << "," << a.x() << ","
          << a.y() << "," << a.z() << "\n";
  if (s.rpy_rad) {
    att_csv << s.stamp_ns << "," << (*s.rpy_rad)[0] << "," << (*s.rpy_rad)[1] << ","
            << (*s.rpy_rad)[2] << "\n";
  }
}

void TumWriter::AddImu(const ImuSample& s) {
  WriteImuRows(impl_->acc.out(), impl_->imu_csv.out(), impl_->att_csv.out(), s);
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

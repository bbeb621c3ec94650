#include "wayfind/sim/dataset.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <vector>

#include "wayfind/scenes/truth_io.h"
#include "wayfind/sensors/image_io.h"
#include "wayfind/sensors/recording.h"
#include "wayfind/sensors/safe_io.h"

namespace wayfind::sim {
namespace fs = std::filesystem;
namespace {

nlohmann::json Vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

std::string CameraYaml(const Scenario& s) {
  std::ostringstream rate;
  rate.precision(10);
  rate << "rate_hz: " << s.camera_rate_hz << "\n";
  return sensors::CameraYamlText(
      "depth/ and rgb/ intrinsics (pixels); depth PNG value / 5000 = z in metres",
      s.camera.intrinsics, 5000, {{"model", s.camera_name}, {"noise", s.noise_name}}, rate.str());
}

}  // namespace

std::vector<std::string> ShardOf(const std::vector<std::string>& items, int i, int n) {
  if (n < 1 || i < 0 || i >= n) throw std::invalid_argument("shard must be i/N with 0 <= i < N");
  std::vector<std::string> out;
  for (size_t k = static_cast<size_t>(i); k < items.size(); k += static_cast<size_t>(n)) {
    out.push_back(items[k]);
  }
  return out;
}

namespace {
std::string ReadSmallFile(const fs::path& p) {
  sensors::RequireRegularFile(p.string(), 1 << 16);
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// FNV-1a over everything a sequence's bytes depend on, as hex.
std::string Fingerprint(const Scenario& sc) {
  uint64_t h = 1469598103934665603ULL;
  auto add = [&](const void* data, size_t n) {
    const auto* b = static_cast<const unsigned char*>(data);
    for (size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ULL;
  };
  auto add_s = [&](const std::string& s) {
    add(s.data(), s.size());
    add("\0", 1);
  };
  add_s("wayfind dataset " WAYFIND_VERSION);
  add_s(sc.text);
  add_s(CameraYaml(sc));  // camera and noise names, intrinsics, rate
  add(&sc.seed, sizeof sc.seed);
  for (const auto& t : sc.scene.triangles) {
    add(t.v[0].data(), 3 * sizeof(float));
    add(t.v[1].data(), 3 * sizeof(float));
    add(t.v[2].data(), 3 * sizeof(float));
    add(&t.cls, sizeof t.cls);
    add(&t.instance, sizeof t.instance);
  }
  add_s(scenes::TruthJsonText(sc.scene.name, sc.scene.truth, sc.scene.movers));
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return std::string(buf) + "\n";
}
}  // namespace

// Frames between syncs of their files to disk (one second of a 30 Hz camera).
constexpr int kSyncFrames = 30;

std::string FramePath(const fs::path& dir, const char* sub, const std::string& stamp) {
  return (dir / sub / (stamp + ".png")).string();
}

// The stamp of camera frame `index` (0-based).
std::string FrameStamp(const Scenario& sc, uint64_t index) {
  return sensors::TumStamp(static_cast<sensors::TimestampNs>(std::llround(
      static_cast<double>((index + 1) * std::llround(sc.physics_rate_hz / sc.camera_rate_hz)) *
      1e9 / sc.physics_rate_hz)));
}

// Syncs a sequence's folder on a thread of its own, so the frames go on being made while the
// disk takes those before (on one core too: the wait is the disk's, not the CPU's). After
// Request(n), once the sync that follows it has returned, `synced_file` says n: every file
// closed before the call is on disk. Requests made while a sync runs are merged into the
// next one. An error is thrown by the next Request or by Finish.
class BackgroundSync {
 public:
  BackgroundSync(fs::path dir, fs::path synced_file)
      : dir_(std::move(dir)), synced_file_(std::move(synced_file)), thread_([this] { Loop(); }) {}
  ~BackgroundSync() { Stop(); }
  BackgroundSync(const BackgroundSync&) = delete;
  BackgroundSync& operator=(const BackgroundSync&) = delete;

  void Request(uint64_t frames) {
    std::lock_guard<std::mutex> lock(mu_);
    Rethrow();
    pending_ = requested_ = frames;
    cv_.notify_all();
  }
  // Waits for what was requested, then syncs `frames` on this thread unless that was the
  // last request (done already).
  void Finish(uint64_t frames) {
    Stop();
    Rethrow();
    if (frames != requested_) Sync(frames);
  }

 private:
  void Sync(uint64_t frames) {
    sensors::SyncFileSystem(dir_.string());
    sensors::WriteFileAtomic(synced_file_.string(), std::to_string(frames) + "\n");
  }
  void Loop() {
    std::unique_lock<std::mutex> lock(mu_);
    for (;;) {
      cv_.wait(lock, [&] { return pending_ > 0 || stop_; });
      if (pending_ == 0) return;
      const uint64_t frames = pending_;
      pending_ = 0;
      lock.unlock();
      std::string error;
      try {
        Sync(frames);
      } catch (const std::exception& e) {
        error = e.what();
      }
      lock.lock();
      if (!error.empty() && error_.empty()) error_ = error;
    }
  }
  // Lets the thread do what is pending, then joins it.
  void Stop() {
    {
      std::lock_guard<std::mutex> lock(mu_);
      stop_ = true;
      cv_.notify_all();
    }
    if (thread_.joinable()) thread_.join();
  }
  void Rethrow() {
    if (!error_.empty()) throw std::runtime_error(error_);
  }

  const fs::path dir_, synced_file_;
  std::mutex mu_;
  std::condition_variable cv_;
  uint64_t pending_ = 0;    // frames to be said synced; 0: none
  uint64_t requested_ = 0;  // the last request's frames
  bool stop_ = false;
  std::string error_;
  std::thread thread_;  // last: starts once the rest is set
};

// Whether frame `index` is made (again): it is missing, or past the last sync, so it may not
// have reached the disk whole.
bool MakeFrame(const fs::path& dir, const std::string& stamp, uint64_t index, uint64_t synced) {
  return index >= synced || !fs::exists(FramePath(dir, "depth", stamp));
}

// Writes the last frame of `run`: colour, labels, then depth (which marks the frame done).
// Synced every kSyncFrames frames, not file by file (two fsyncs a file cost more than the
// PNG encoding).
void WriteFrame(const ScenarioRun& run, const fs::path& dir, const std::string& stamp,
                sensors::DepthImage& tum_depth) {
  const auto& f = run.frame();
  const auto later = sensors::Sync::kLater;
  sensors::WriteColorPng(FramePath(dir, "rgb", stamp), f.color, later);
  sensors::WriteGray8Png(FramePath(dir, "labels", stamp), f.depth.width, f.depth.height,
                         run.view().cls, later);
  sensors::ToTumDepth(f.depth, tum_depth);
  sensors::WriteDepthPng(FramePath(dir, "depth", stamp), tum_depth, later);
}

// A helper of `jobs`: renders and writes the frames i with i % jobs == job, no text files.
// Returns how many it wrote.
uint64_t HelpWrite(const Scenario& sc, const fs::path& dir, uint64_t expected, uint64_t synced,
                   int job, int jobs) {
  ScenarioRun run(sc, true);
  ScenarioRun::Output what;
  sensors::DepthImage tum_depth;
  uint64_t index = 0, written = 0;
  bool make = false;
  while (index < expected) {
    const std::string next = FrameStamp(sc, index);
    make = static_cast<int>(index % jobs) == job && MakeFrame(dir, next, index, synced);
    run.set_render_frames(make);
    if (!run.Advance(what)) break;
    if (what != ScenarioRun::Output::kCamera) continue;
    if (make) {
      WriteFrame(run, dir, next, tum_depth);
      ++written;
    }
    ++index;
  }
  sensors::SyncFileSystem(dir.string());
  return written;
}

SequenceResult WriteSequence(const Scenario& sc, const std::string& dir_str,
                             const DatasetOptions& opt) {
  SequenceResult result;
  const fs::path dir(dir_str);
  const uint64_t expected_from_duration =
      static_cast<uint64_t>(std::floor(sc.duration_s * sc.camera_rate_hz + 1e-9));
  const uint64_t expected = opt.max_frames >= 0
                                ? std::min<uint64_t>(expected_from_duration, opt.max_frames)
                                : expected_from_duration;
  if (expected == 0) throw std::runtime_error(dir_str + ": the sequence would have no frames");
  // A folder is resumed only for the input that started it: same scenario text, scene,
  // camera, noise, seed and program version (the frame count may grow).
  const std::string fingerprint = Fingerprint(sc);
  const fs::path fp_file = dir / ".fingerprint";
  std::error_code ec;
  if (fs::exists(fp_file)) {
    const std::string had = ReadSmallFile(fp_file);
    if (had != fingerprint) {
      throw std::runtime_error(
          dir_str +
          ": holds a sequence made from another scenario, scene, camera or program "
          "version (fingerprint " +
          had.substr(0, 16) + ", now " + fingerprint.substr(0, 16) +
          "): remove the folder or choose another --out");
    }
  } else if (fs::exists(dir) && !fs::is_empty(dir, ec)) {
    throw std::runtime_error(dir_str +
                             ": exists and is not a sequence of this program (no .fingerprint): "
                             "remove it or choose another --out");
  }
  if (fs::exists(dir / ".complete")) {
    const uint64_t had = std::strtoull(ReadSmallFile(dir / ".complete").c_str(), nullptr, 10);
    if (had == expected) {
      result.skipped = true;
      result.frames = had;
      return result;
    }
    if (had > expected) {
      throw std::runtime_error(dir_str + ": holds " + std::to_string(had) + " frames already; " +
                               std::to_string(expected) +
                               " would shrink it: remove the folder or choose another --out");
    }
    fs::remove(dir / ".complete");  // extended: the frames there are kept, the rest follow
  }
  for (const char* sub : {"rgb", "depth", "labels", "imu0"}) fs::create_directories(dir / sub);
  sensors::RemoveStaleTemporaries(dir);
  if (!fs::exists(fp_file)) sensors::WriteFileAtomic(fp_file.string(), fingerprint);
  sensors::TextFileWriter rgb_txt((dir / "rgb.txt").string()),
      depth_txt((dir / "depth.txt").string()), assoc((dir / "associations.txt").string()),
      gt((dir / "groundtruth.txt").string()), acc((dir / "accelerometer.txt").string()),
      imu_csv((dir / "imu0" / "data.csv").string()),
      att_csv((dir / "imu0" / "attitude.csv").string());
  const std::string head = "# wayfind scenario " + sc.name + "\n";
  rgb_txt.out() << "# color images\n" << head << "# timestamp filename\n";
  depth_txt.out() << "# depth images (value / 5000 = metres)\n" << head << "# timestamp filename\n";
  assoc.out() << "# timestamp depth timestamp rgb\n";
  gt.out() << "# ground truth trajectory of the optical centre in the scene's world frame\n"
           << head << "# timestamp tx ty tz qx qy qz qw\n";
  acc.out() << "# accelerometer data (IMU frame: x forward, y left, z up)\n"
            << head << "# timestamp ax ay az\n";
  imu_csv.out() << "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],"
                   "a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]\n";
  att_csv.out() << "#timestamp [ns],roll [rad],pitch [rad],yaw [rad]\n";

  // .synced holds how many frames are durable (all files of a frame before it on disk).
  const fs::path synced_file = dir / ".synced";
  uint64_t synced = 0;
  if (fs::exists(synced_file))
    synced = std::strtoull(ReadSmallFile(synced_file).c_str(), nullptr, 10);
  int unsynced = 0;
  BackgroundSync syncer(dir, synced_file);
  // With jobs, helper threads render every jobs-th frame (each its own run and OSMesa
  // context); this one renders the rest and writes every text file. Each frame's noise has
  // its own seed, so the bytes are those of one job.
  const int jobs = std::max(1, opt.jobs);
  std::vector<std::thread> helpers;
  std::vector<uint64_t> helped(jobs, 0);
  std::vector<std::string> helper_error(jobs);
  for (int k = 1; k < jobs; ++k) {
    helpers.emplace_back([&, k] {
      try {
        helped[k] = HelpWrite(sc, dir, expected, synced, k, jobs);
      } catch (const std::exception& e) {
        helper_error[k] = e.what();
      }
    });
  }
  struct Joiner {
    std::vector<std::thread>& t;
    ~Joiner() {
      for (auto& h : t)
        if (h.joinable()) h.join();
    }
  } joiner{helpers};
  ScenarioRun run(sc, true);
  ScenarioRun::Output what;
  sensors::DepthImage tum_depth;
  while (result.frames < expected) {
    const std::string next = FrameStamp(sc, result.frames);
    const bool make =
        static_cast<int>(result.frames % jobs) == 0 && MakeFrame(dir, next, result.frames, synced);
    run.set_render_frames(make);
    if (!run.Advance(what)) break;
    const std::string stamp = sensors::TumStamp(run.stamp_ns());
    if (what == ScenarioRun::Output::kImu) {
      sensors::WriteImuRows(acc.out(), imu_csv.out(), att_csv.out(), run.imu());
      continue;
    }
    if (stamp != next) throw std::logic_error("dataset: camera clock out of step");
    const std::string rgb_name = "rgb/" + stamp + ".png", depth_name = "depth/" + stamp + ".png";
    if (make) {
      WriteFrame(run, dir, stamp, tum_depth);
      // With helpers the sync waits for them (below).
      if (jobs == 1 && ++unsynced >= kSyncFrames) {
        syncer.Request(result.frames + 1);
        unsynced = 0;
      }
      ++result.frames_rendered;
    }
    rgb_txt.out() << stamp << " " << rgb_name << "\n";
    depth_txt.out() << stamp << " " << depth_name << "\n";
    assoc.out() << stamp << " " << depth_name << " " << stamp << " " << rgb_name << "\n";
    const auto& X = run.X_WC();
    const Eigen::Quaterniond q(X.linear());
    gt.out() << stamp << " " << X.translation().x() << " " << X.translation().y() << " "
             << X.translation().z() << " " << q.x() << " " << q.y() << " " << q.z() << " " << q.w()
             << "\n";
    ++result.frames;
    if (opt.progress) opt.progress(result.frames, expected);
  }
  for (auto& h : helpers) h.join();
  for (int k = 1; k < jobs; ++k) {
    if (!helper_error[k].empty()) throw std::runtime_error(helper_error[k]);
    result.frames_rendered += helped[k];
  }
  syncer.Finish(result.frames);
  for (auto* f : {&rgb_txt, &depth_txt, &assoc, &gt, &acc, &imu_csv, &att_csv}) f->Close();
  result.events = run.events();
  nlohmann::json ev = nlohmann::json::array();
  for (const auto& e : run.events()) {
    ev.push_back(
        {{"t", e.t}, {"kind", EventName(e.kind)}, {"where_W", Vec(e.where_W)}, {"what", e.what}});
  }
  sensors::WriteFileAtomic((dir / "events.json").string(), ev.dump(2) + "\n");
  sensors::WriteFileAtomic((dir / "camera.yaml").string(), CameraYaml(sc));
  // The scene's truth, and the attitude sensor's as drawn for this sequence.
  nlohmann::json truth =
      nlohmann::json::parse(scenes::TruthJsonText(sc.scene.name, sc.scene.truth, sc.scene.movers));
  const ImuModel& imu = run.imu_model();
  truth["attitude_sensor"] = {
      {"frame", "sensor S (x forward, y left, z up) against its nominal mounting"},
      {"mount_offset_deg", Vec(imu.mount_offset_deg())},
      {"accel_offset_mps2", Vec(imu.accel_initial_bias())},
      {"gyro_offset_radps", Vec(imu.gyro_initial_bias())},
      {"rate_hz", sc.imu.rate_hz}};
  sensors::WriteFileAtomic((dir / "truth.json").string(), truth.dump(2) + "\n");
  sensors::WriteFileAtomic((dir / "scenario.yaml").string(), sc.text);
  if (result.frames != expected) {
    throw std::runtime_error(dir_str + ": the scenario ended after " +
                             std::to_string(result.frames) + " of " + std::to_string(expected) +
                             " frames");
  }
  sensors::WriteFileAtomic((dir / ".complete").string(),
                           std::to_string(result.frames) + " frames\n");
  return result;
}

}  // namespace wayfind::sim

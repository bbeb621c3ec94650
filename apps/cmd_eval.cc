// wayfind eval: runs the stack on dataset folders with labels and truth; prints a table and
// writes JSON and pseudo-coloured segmentation images. The measures are in eval.h.
#include <chrono>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <memory>

#include "commands.h"
#include "eval.h"
#include "session.h"
#include "wayfind/scenes/truth_io.h"
#include "wayfind/sensors/image_io.h"
#include "wayfind/sensors/recording.h"
#include "wayfind/sensors/visualize.h"

namespace wayfind::apps {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct EvalArgs {
  std::vector<std::string> datasets;
  StackArgs stack;
  std::string json_out;
  std::string images;
  int images_every = 30;
  bool verbose = false;
  bool no_imu = false;
  double within_m = 4.0;
  double camera_height_m = -1;
  bool no_color_floor = false;
};

// The sequences of each dataset argument (a sequence, or a folder of them), or an error.
bool FindSequences(const std::vector<std::string>& datasets, std::vector<std::string>& out) {
  for (const auto& ds : datasets) {
    std::vector<std::string> seqs;
    if (fs::exists(fs::path(ds) / "associations.txt")) {
      seqs.push_back(ds);
    } else if (fs::is_directory(ds)) {
      for (const auto& e : fs::directory_iterator(ds)) {
        if (fs::exists(e.path() / "associations.txt")) seqs.push_back(e.path().string());
      }
      std::sort(seqs.begin(), seqs.end());
    }
    if (seqs.empty()) {
      std::cerr << "error: " << ds << ": no dataset sequence (associations.txt) found\n";
      return false;
    }
    out.insert(out.end(), seqs.begin(), seqs.end());
  }
  return true;
}

// Truth | prediction label picture of one frame.
void WriteLabelPicture(const EvalArgs& a, const eval::FrameTruth& f, const stack::SceneReport& r) {
  fs::create_directories(a.images);
  const int w = r.label_width, h = r.label_height, s = f.downsample;
  const sensors::ColorImage pred = sensors::ColorizeLabels(w, h, r.labels);
  std::vector<uint8_t> tl(static_cast<size_t>(w) * h);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u)
      tl[static_cast<size_t>(v) * w + u] = static_cast<uint8_t>(eval::TruthToStack(
          f.labels->rgb[3 * (static_cast<size_t>(v * s) * f.frame->intrinsics.width + u * s)]));
  const sensors::ColorImage tru = sensors::ColorizeLabels(w, h, tl);
  sensors::ColorImage both;
  both.Resize(2 * w, h);
  for (int v = 0; v < h; ++v) {
    std::copy_n(tru.rgb.begin() + 3 * v * w, 3 * w, both.rgb.begin() + 3 * (2 * v * w));
    std::copy_n(pred.rgb.begin() + 3 * v * w, 3 * w, both.rgb.begin() + 3 * (2 * v * w + w));
  }
  sensors::WriteColorPng((fs::path(a.images) / (f.name + "_" + f.stamp + ".png")).string(), both);
}

// One sequence through a session and the measures; its summary for the JSON, or throws.
json EvalSequence(const EvalArgs& a, const stack::StackParams& params, const std::string& dir,
                  size_t seq_index, size_t seq_count, eval::Totals& T) {
  auto seq = std::make_unique<sensors::TumSequence>(dir);
  if (!fs::exists(fs::path(dir) / "groundtruth.txt") || !fs::exists(fs::path(dir) / "truth.json")) {
    throw std::runtime_error(
        dir +
        ": no groundtruth.txt or truth.json: a recording has no truth to score against; "
        "`wayfind replay " +
        dir + "` runs the stack and the feedback on it");
  }
  const auto gt = eval::ReadGroundTruth((fs::path(dir) / "groundtruth.txt").string());
  std::vector<scenes::Mover> people;
  const scenes::SceneTruth truth =
      scenes::ReadTruthJson((fs::path(dir) / "truth.json").string(), &people);
  scenes::SceneTruth truth_now = truth;  // with the people where they are at each frame
  SessionOptions so;
  so.stack = params;
  so.stack.camera.height_m =
      a.camera_height_m >= 0
          ? a.camera_height_m
          : eval::ScenarioCameraHeight((fs::path(dir) / "scenario.yaml").string());
  so.use_attitude = !a.no_imu;
  Session session(so);
  const auto& imu = seq->imu_samples();
  size_t imu_i = 0, fi = 0;
  sensors::RgbdFrame frame;
  eval::FrameTruth f;
  f.frame = &frame;
  f.truth = &truth;
  f.downsample = params.preprocess.downsample;
  f.name = fs::path(dir).lexically_normal().parent_path().filename().string();
  if (fs::path(dir).has_filename()) f.name = fs::path(dir).filename().string();
  std::ostream* verbose = a.verbose ? &std::cout : nullptr;
  eval::Counter seq_stairs;
  const auto started = std::chrono::steady_clock::now();
  while (seq->Next(frame)) {
    // Truth by time stamp, never by position: a missing pose is an error, not a shift.
    const eval::Pose* pose = eval::PoseAt(gt, frame.stamp_ns);
    if (!pose) {
      throw std::runtime_error((fs::path(dir) / "groundtruth.txt").string() +
                               ": no pose within 1 ms of frame " +
                               sensors::TumStamp(frame.stamp_ns));
    }
    ++fi;
    if (!people.empty()) {
      truth_now.obstacles.resize(truth.obstacles.size());
      for (const auto& m : people) truth_now.obstacles.push_back(m.TruthAt(frame.stamp_ns * 1e-9));
      f.truth = &truth_now;
    }
    f.SetPose(pose->X_WC);
    FeedAttitude(imu, frame.stamp_ns, imu_i, session);
    const stack::SceneReport& r = *session.Frame(frame.stamp_ns * 1e-9, frame).report;
    ++T.frames;
    T.frames_valid.total++;
    if (r.valid) T.frames_valid.hit++;
    eval::AddStageTimes(r, T);
    f.stamp = sensors::TumStamp(frame.stamp_ns);
    const std::string lab_path = (fs::path(dir) / "labels" / (f.stamp + ".png")).string();
    const sensors::ColorImage lab_rgb = sensors::ReadColorPng(lab_path);
    if (lab_rgb.width != frame.depth.width || lab_rgb.height != frame.depth.height) {
      throw std::runtime_error(lab_path + ": labels of " + std::to_string(lab_rgb.width) + "x" +
                               std::to_string(lab_rgb.height) + " for a depth frame of " +
                               std::to_string(frame.depth.width) + "x" +
                               std::to_string(frame.depth.height));
    }
    f.labels = &lab_rgb;
    eval::AddPixels(f, r, a.within_m, T, verbose);
    eval::AddGrid(f, r, T);
    if (r.color_floor) eval::AddColorFloor(f, r, T);
    const eval::Counter c = eval::AddStairs(f, r, T, verbose);
    seq_stairs.total += c.total;
    seq_stairs.hit += c.hit;
    eval::AddRamps(f, r, T, verbose);
    eval::AddLevel(f, r, T, verbose);
    eval::AddObjects(f, r, T, verbose);
    eval::AddDropoffs(f, r, T, verbose);
    if (!a.images.empty() && (fi - 1) % a.images_every == 0) WriteLabelPicture(a, f, r);
    if (!verbose) {
      const double s =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
      PrintProgress(f.name, seq_index + 1, seq_count, fi, seq->size(), s > 0 ? fi / s : 0);
    }
  }
  ClearProgress();
  return {{"sequence", f.name},
          {"frames", fi},
          {"stair_frames", seq_stairs.total},
          {"stairs_found", seq_stairs.hit}};
}

int Run(const EvalArgs& a) {
  stack::StackParams params;
  if (!LoadStackArgs(a.stack, params)) return 2;
  if (!a.no_color_floor) params.color_floor.enabled = true;
  std::vector<std::string> seqs;
  if (!FindSequences(a.datasets, seqs)) return 1;
  eval::Totals T;
  json per_seq = json::array();
  for (size_t k = 0; k < seqs.size(); ++k) {
    const std::string& dir = seqs[k];
    try {
      per_seq.push_back(EvalSequence(a, params, dir, k, seqs.size(), T));
    } catch (const std::exception& e) {
      std::cerr << "error: " << e.what() << "\n";
      return 1;
    }
  }
  json out = eval::Metrics(T, !a.no_color_floor);
  const std::string method = stack::PlaneMethodName(params.planes.method);
  out["method"] = method;
  // Where the figures come from, so a JSON file can be traced and reproduced.
  out["provenance"] = {
      {"program", std::string("wayfind ") + WAYFIND_VERSION},
      {"datasets", a.datasets},
      {"within_m", a.within_m},
      {"camera_height_m",
       a.camera_height_m >= 0 ? json(a.camera_height_m) : json("from each scenario.yaml")},
      {"attitude", a.no_imu ? "ignored" : "recorded"},
      {"color_floor", !a.no_color_floor},
      {"params", a.stack.params.empty() ? json("defaults") : json(a.stack.params)}};
  out["sequences"] = per_seq;
  eval::PrintMetrics(out, T, a.within_m, method, std::cout);
  if (!a.json_out.empty()) {
    try {
      sensors::WriteFileAtomic(a.json_out, out.dump(2) + "\n");
    } catch (const std::exception& e) {
      std::cerr << "error: " << e.what() << "\n";
      return 3;
    }
  }
  return 0;
}

}  // namespace

void RegisterEval(CLI::App& app) {
  static EvalArgs args;
  auto* cmd = app.add_subcommand(
      "eval", "Run the stack on datasets with labels and truth; report accuracy and timing");
  cmd->add_option("DATASET", args.datasets,
                  "Dataset folders (a sequence, or a folder of sequences)")
      ->required();
  AddStackOptions(cmd, args.stack);
  cmd->add_option("--json", args.json_out, "Write the metrics as JSON");
  cmd->add_option("--images", args.images, "Write truth | prediction label images to this folder");
  cmd->add_option("--images-every", args.images_every, "Write an image every N frames")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--within", args.within_m, "Pixel metrics only within this depth (m)")
      ->capture_default_str();
  cmd->add_option(
      "--camera-height", args.camera_height_m,
      "Expected camera height above the floor (m); default: the sequence's scenario, 0 = unknown");
  cmd->add_flag("--no-imu", args.no_imu, "Ignore the attitude sensor (gravity from the floor)");
  cmd->add_flag("--no-color-floor", args.no_color_floor,
                "Skip the colour floor expansion (and its whole-image floor metrics)");
  cmd->add_flag("--verbose", args.verbose, "Print per-frame findings");
  cmd->callback([] { SetExitCode(Run(args)); });
}

}  // namespace wayfind::apps

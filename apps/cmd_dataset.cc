// wayfind dataset: benchmark sequences from scenarios (TUM RGB-D layout, see sim/dataset.h).

#include <chrono>
#include <filesystem>
#include <iostream>

#include "commands.h"
#include "wayfind/sim/dataset.h"

namespace wayfind::apps {
namespace {

struct DatasetArgs {
  std::vector<std::string> scenarios;
  std::string out;
  int64_t frames = -1;
  std::string shard;
  double camera_rate_hz = 0;  // 0: the scenario's
  std::string camera, noise;  // empty: the scenario's
  int jobs = 1;
};

int Run(const DatasetArgs& a) {
  std::vector<std::string> names;
  for (const auto& s : a.scenarios) {
    if (s == "all") {
      for (const auto& n : sim::ListBundledScenarios()) names.push_back(n);
    } else {
      names.push_back(s);
    }
  }
  if (!ApplyShard(a.shard, names)) return 2;
  std::vector<sim::Scenario> scenarios;
  for (const auto& n : names) {
    try {
      scenarios.push_back(sim::LoadScenario(n));
    } catch (const scenes::SceneError& e) {
      std::cerr << "error: " << e.what() << "\n";
      return 1;
    }
    try {
      sim::OverrideCamera(scenarios.back(), a.camera, a.noise);
    } catch (const std::invalid_argument& e) {
      std::cerr << "error: " << e.what() << "\n";
      return 2;
    }
    if (a.camera_rate_hz > 0) {
      try {
        sim::OverrideCameraRate(scenarios.back(), a.camera_rate_hz);
      } catch (const std::invalid_argument& e) {
        std::cerr << "error: --camera-rate: " << e.what() << "\n";
        return 2;
      }
    }
  }
  std::error_code ec;
  std::filesystem::create_directories(a.out, ec);
  if (ec) {
    std::cerr << "error: cannot create " << a.out << ": " << ec.message() << "\n";
    return 3;
  }
  uint64_t total_rendered = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (size_t k = 0; k < scenarios.size(); ++k) {
    const auto& sc = scenarios[k];
    sim::DatasetOptions opt;
    opt.max_frames = a.frames;
    opt.jobs = a.jobs;
    const auto ts = std::chrono::steady_clock::now();
    opt.progress = [&](uint64_t done, uint64_t total) {
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - ts).count();
      PrintProgress(sc.name, k + 1, scenarios.size(), done, total, s > 0 ? done / s : 0);
    };
    try {
      const auto r = sim::WriteSequence(sc, (std::filesystem::path(a.out) / sc.name).string(), opt);
      if (r.skipped) {
        std::cerr << "[" << k + 1 << "/" << scenarios.size() << "] " << sc.name
                  << ": complete already\n";
        continue;
      }
      total_rendered += r.frames_rendered;
      ClearProgress();
      std::cout << sc.name << ": " << r.frames << " frames (" << r.frames_rendered
                << " rendered now), " << r.events.size() << " events\n";
    } catch (const std::exception& e) {
      ClearProgress();
      std::cerr << "error: " << sc.name << ": " << e.what() << "\n";
      return 3;
    }
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cout << "dataset in " << a.out << ": " << scenarios.size() << " sequences, "
            << total_rendered << " frames rendered in " << s << " s ("
            << (s > 0 ? total_rendered / s : 0) << " frames/s)\n";
  return 0;
}

}  // namespace

void RegisterDataset(CLI::App& app) {
  static DatasetArgs args;
  auto* cmd = app.add_subcommand(
      "dataset",
      "Generate benchmark sequences (TUM RGB-D layout, labels, IMU, truth) from scenarios");
  cmd->add_option("SCENARIO", args.scenarios,
                  "Scenario files or bundled names; 'all' for every bundled one")
      ->required();
  cmd->add_option("--out", args.out, "Output folder (one sub-folder per sequence)")->required();
  AddCameraOverrideOptions(cmd, args.camera, args.noise);
  cmd->add_option("--frames", args.frames,
                  "Camera frames per sequence, 1 or more (default: the whole duration)")
      ->check(CLI::Range(int64_t{1}, int64_t{100000000}));
  cmd->add_option("--shard", args.shard,
                  "Only shard i of N (0-based) of the scenario list, as i/N");
  cmd->add_option("--camera-rate", args.camera_rate_hz,
                  "Camera frames a second instead of the scenario's (a divisor of its physics "
                  "rate, 600 Hz by default: 5, 10, 15, 30...), to sample whole walks sparsely")
      ->check(FiniteRange(0.1, 1000));
  cmd->add_option("--jobs", args.jobs,
                  "Threads rendering each sequence's frames (one per core); the files are "
                  "byte for byte those of one job")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  cmd->callback([] { SetExitCode(Run(args)); });
}

}  // namespace wayfind::apps

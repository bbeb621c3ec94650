// Subcommand registration for the wayfind program. Each Register* adds one subcommand whose
// callback runs the work and records the exit code (0 ok, 1 bad input, 2 usage, 3 runtime).
#pragma once

#include <CLI/CLI.hpp>
#include <memory>
#include <string>
#include <vector>

#include "wayfind/feedback/audio_out.h"
#include "wayfind/feedback/sinks.h"
#include "wayfind/sensors/frames.h"
#include "wayfind/stack/params.h"
#include "wayfind/stack/report.h"

namespace wayfind::apps {

void RegisterScenes(CLI::App& app);
void RegisterRender(CLI::App& app);
void RegisterDataset(CLI::App& app);
void RegisterEval(CLI::App& app);
void RegisterDetect(CLI::App& app);
void RegisterRun(CLI::App& app);
void RegisterReplay(CLI::App& app);
void RegisterLive(CLI::App& app);
void RegisterNoiseStats(CLI::App& app);
void RegisterSweep(CLI::App& app);

/// --belt DEVICE on `cmd`, into `path` (docs/belt.md).
void AddBeltOption(CLI::App* cmd, std::string& path);
/// Opens the belt at `path` into `belt` (nothing when `path` is empty). On failure prints
/// "error: <why>" and returns false; the caller exits 3.
bool OpenBelt(const std::string& path, int baud, std::unique_ptr<feedback::BeltLink>& belt);

/// --audio TARGET on `cmd` (audio_out.h); `what` ends the help text.
void AddAudioOption(CLI::App* cmd, std::string& target, const std::string& what);
/// Opens `target` into `audio` and prints what plays where. A sound device that cannot be
/// opened is said once and leaves `audio` empty (the session goes on without sound). A
/// file that cannot be written prints "error: <why>" and returns false; the caller exits 3.
bool OpenAudio(const std::string& target, std::unique_ptr<feedback::AudioOut>& audio);

/// The stack's parameters as run, live, replay, eval, detect and sweep take them.
struct StackArgs {
  std::string method;  // cells, ransac or normals; empty: the params file's, else cells
  std::string params;  // a stack parameters YAML file (stack::LoadStackParams)
};
/// --method and --params on `cmd`.
void AddStackOptions(CLI::App* cmd, StackArgs& a);
/// The parameters those options give, validated, into `p`. On failure prints "error: <why>"
/// (the file, line and field, or the method) and returns false.
bool LoadStackArgs(const StackArgs& a, stack::StackParams& p);

/// The guide paper's smoothness maps as one picture, four panels left to right: UPD, VAR,
/// DNV (blue smooth to red rough; UPD 1 to sqrt(2)/2, sqrt(VAR) 0 to 2 cm, DNV 0 to 0.3)
/// and the cells called rough (magenta) on the ground judged (green); dark grey where no
/// ground was judged. 4 x 4 pixels a cell.
sensors::ColorImage SmoothnessImage(const stack::SmoothnessMap& m);

/// A depth image in a file and its intrinsics, as `detect` and `noise-stats` take them.
struct DepthFileArgs {
  std::string depth;
  std::string intrinsics = "kinect1";     // kinect1, kinect2 or a camera.yaml
  double fx = 0, fy = 0, cx = 0, cy = 0;  // fx > 0: these instead of `intrinsics`
  double depth_per_metre = 0;             // 0: the camera.yaml's depth_scale, else 1000
  std::string depth_format = "depth";     // or disparity11 (raw Kinect v1 disparity)
};
/// DEPTH, --intrinsics, --fx, --fy, --cx, --cy, --depth-per-metre and --depth-format on
/// `cmd`.
void AddDepthFileOptions(CLI::App* cmd, DepthFileArgs& a);
/// --depth-format depth|disparity11 into `format`.
void AddDepthFormatOption(CLI::App* cmd, std::string& format);
/// A number in [lo, hi]; NaN and infinities are refused (CLI::Range lets NaN through).
CLI::Validator FiniteRange(double lo, double hi);
/// --camera and --noise, replacing the scenario's (sim::OverrideCamera).
void AddCameraOverrideOptions(CLI::App* cmd, std::string& camera, std::string& noise);
/// The frame those options name, with `color` (a registered colour PNG) when not empty.
/// Throws std::exception with the reason.
sensors::RgbdFrame ReadDepthFile(const DepthFileArgs& a, const std::string& color = "");

/// "[seq/nseq] name [=====     ] done/total frames, fps" on stderr, redrawn in place at most
/// every 0.1 s, on a terminal only (nothing goes to a log or a pipe).
void PrintProgress(const std::string& name, size_t seq, size_t nseq, uint64_t done, uint64_t total,
                   double fps);
/// Erases the progress line (before a line of output, and at the end of the work).
void ClearProgress();

/// Keeps shard "i/N" of `names` (sim::ShardOf); an empty `shard` keeps all. A malformed one
/// is named on stderr and false returned (the caller exits 2).
bool ApplyShard(const std::string& shard, std::vector<std::string>& names);

void SetExitCode(int code);
int ExitCode();

}  // namespace wayfind::apps

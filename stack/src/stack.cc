// Stack::Process: runs the stages of stages.h in order and times each one (thread CPU time).
#include "wayfind/stack/stack.h"

#include <time.h>

#include <stdexcept>

#include "color_floor.h"
#include "stages.h"

namespace wayfind::stack {

const char* LabelName(Label l) {
  switch (l) {
    case Label::kUnknown:
      return "unknown";
    case Label::kFloor:
      return "floor";
    case Label::kWall:
      return "wall";
    case Label::kCeiling:
      return "ceiling";
    case Label::kRamp:
      return "ramp";
    case Label::kStairTread:
      return "stair_tread";
    case Label::kStairRiser:
      return "stair_riser";
    case Label::kObstacle:
      return "obstacle";
    case Label::kBump:
      return "bump";
    case Label::kDoor:
      return "door";
    case Label::kRough:
      return "rough";
    case Label::kOther:
      return "other";
  }
  return "invalid";
}

struct Stack::Impl {
  internal::FrameState state;
  internal::StackMemory memory;
  std::unique_ptr<internal::PlaneSegmenter> planes;
  internal::ObstacleStage obstacles;
  internal::DropoffStage dropoffs;
  internal::TerrainStage terrain;
  internal::SmoothnessStage smoothness;
  ColorFloorOutput color_out;
};

Stack::Stack(const StackParams& params) : params_(params), impl_(std::make_unique<Impl>()) {
  if (const std::string e = params.Validate(); !e.empty()) {
    throw std::invalid_argument("stack parameters: " + e);
  }
  impl_->planes = internal::MakePlaneSegmenter(params.planes, params.camera);
}

Stack::~Stack() = default;

const std::vector<Eigen::Vector3f>& Stack::cloud_G() const { return impl_->state.pts_G; }

namespace {

// This thread's CPU time in ms: stage times do not grow when other work shares the core.
double ThreadMs() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

double Ms(double since) { return ThreadMs() - since; }

// Runs `stage` and adds its time to `ms`.
template <typename F>
void Timed(double& ms, F&& stage) {
  const double t = ThreadMs();
  stage();
  ms += Ms(t);
}

// Why a frame cannot be used at all, or empty.
std::string CheckFrame(const sensors::RgbdFrame& frame) {
  if (frame.depth.empty() || frame.depth.width <= 0) return "frame empty";
  if (const std::string e = frame.intrinsics.Validate(); !e.empty()) return "bad intrinsics: " + e;
  if (frame.depth.width != frame.intrinsics.width ||
      frame.depth.height != frame.intrinsics.height ||
      frame.depth.mm.size() != static_cast<size_t>(frame.depth.width) * frame.depth.height)
    return "depth image does not match the intrinsics";
  return {};
}

}  // namespace

const SceneReport& Stack::Process(const sensors::RgbdFrame& frame,
                                  const std::optional<sensors::ImuSample>& imu) {
  const double t_all = ThreadMs();
  Impl& m = *impl_;
  internal::FrameState& s = m.state;
  const StackParams& P = params_;
  SceneReport& r = s.report;
  r = SceneReport{};
  r.stamp_ns = frame.stamp_ns;
  s.frame = &frame;
  s.imu = imu ? &*imu : nullptr;
  StageTimes& T = r.times;

  if (const std::string e = CheckFrame(frame); !e.empty()) {
    r.status = e;
    return r;
  }
  Timed(T.preprocess_ms,
        [&] { DepthToCloud(frame.depth, frame.intrinsics, P.preprocess, s.cloud); });
  const size_t N = s.cloud.points_C.size();
  r.label_width = s.cloud.width;
  r.label_height = s.cloud.height;
  r.labels.assign(N, 0);
  if (s.cloud.valid < static_cast<int>(N / 50)) {
    r.status = s.cloud.valid == 0 ? "no depth readings" : "too few depth readings";
    T.total_ms = Ms(t_all);
    return r;
  }
  Timed(T.planes_ms, [&] {
    internal::GravityHint(P.camera, s, m.memory);
    internal::SegmentPlanes(*m.planes, s);
  });
  bool levelled = false;
  Timed(T.level_ms, [&] { levelled = internal::Level(P.camera, s, m.memory); });
  if (!levelled) {
    T.total_ms = Ms(t_all);
    return r;
  }
  Timed(T.classify_ms, [&] { internal::Classify(P.classify, P.camera, s); });
  Timed(T.stairs_ms, [&] { internal::DetectStairs(P.stairs, P.camera, s, m.memory); });
  Timed(T.ramps_ms, [&] {
    internal::ReportRamp(P.ramps, s);
    internal::RecallRampUnderfoot(s, m.memory);
  });
  Timed(T.levels_ms, [&] { internal::FindOtherLevels(P.levels, s, m.memory); });
  Timed(T.labels_ms, [&] { internal::AssignLabels(s); });
  Timed(T.obstacles_ms, [&] { m.obstacles.Run(P.obstacles, P.bumps, P.camera, s); });
  Timed(T.dropoffs_ms, [&] { m.dropoffs.Run(P.dropoffs, P.camera, s); });
  Timed(T.terrain_ms, [&] {
    m.terrain.Run(P.terrain, P.bumps, P.classify, P.camera, s);
    internal::ConfirmBumps(s, m.memory);
  });
  Timed(T.free_ms, [&] { internal::FindFreeDirections(P.free, s); });
  Timed(T.smoothness_ms, [&] { m.smoothness.Run(P.smoothness, P.ramps, P.camera, s); });
  T.total_ms = Ms(t_all);  // the range stack; the colour floor is timed apart
  // Colour floor expansion (NAVI II-B).
  if (P.color_floor.enabled && r.floor_found && !r.floor_assumed && !frame.color.empty() &&
      frame.color.width == frame.depth.width && frame.color.height == frame.depth.height) {
    Timed(T.color_ms, [&] {
      ExpandFloorByColor(frame.color, r.labels, s.cloud.width, s.cloud.height,
                         P.preprocess.downsample, frame.intrinsics, r.R_GC, r.camera_height_m,
                         r.planes, P.color_floor, m.color_out);
    });
    r.color_floor = true;
    r.color_method = m.color_out.method;
    r.floor_expanded = m.color_out.mask;
    r.floor_far_m = m.color_out.far_m;
    r.range_floor_far_m = m.color_out.range_far_m;
    r.junction_m = m.color_out.junction_m;
    r.range_junction_m = m.color_out.range_junction_m;
    r.junction_left = m.color_out.junction_sides & 1;
    r.junction_right = m.color_out.junction_sides & 2;
    r.lane_floor_m = m.color_out.lane_m;
    r.range_lane_floor_m = m.color_out.range_lane_m;
  }
  r.valid = r.floor_found;
  if (r.floor_found) r.status = "ok";
  return r;
}

}  // namespace wayfind::stack

// The stack's state: what one frame's stages hand each other (FrameState), and the little
// kept from frame to frame (StackMemory). Like MuJoCo's mjData, every field says which stage
// writes it and which read it. Frames: C is the camera optical frame (z forward, x right,
// y down); G the gravity-aligned frame of report.h (origin at the camera, z up, x the
// horizontal heading of the optical axis, y left). Metres.
//
// Buffers keep their capacity from frame to frame; Stack::Process resets the values.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <optional>
#include <utility>
#include <vector>

#include "stack_internal.h"
#include "wayfind/sensors/frames.h"
#include "wayfind/stack/report.h"

namespace wayfind::stack::internal {

struct FrameState {
  // Inputs, set by Process: the frame and the attitude sample (null when none).
  const sensors::RgbdFrame* frame = nullptr;
  const sensors::ImuSample* imu = nullptr;

  // preprocess -> every later stage. The organized cloud in C (NaN where invalid).
  OrganizedCloud cloud;
  // GravityHint (before planes) -> planes, level. Up in C from the attitude sensor, as read
  // (imu_up_C) and corrected by the offset learnt so far (up_C).
  bool has_up_C = false;
  Eigen::Vector3d up_C = Eigen::Vector3d::Zero();
  Eigen::Vector3d imu_up_C = Eigen::Vector3d::Zero();
  // planes -> level, classify, stairs, labels. A region per pixel and each region's sums (C).
  Segmentation seg;
  // planes -> level, classify. The plane fit of each region (C).
  std::vector<PlaneFit> fits;
  // level's own scratch: per region, its pixels in the image's bottom third; the median's;
  // the regions that may stand for a wall.
  std::vector<int> level_low_px;
  std::vector<double> level_median;
  std::vector<std::pair<int64_t, double>> level_recent;  // a cluster's (time, distance off)
  std::vector<size_t> level_walls;
  // level -> classify and every later stage. The cloud in G (NaN stays NaN).
  std::vector<Eigen::Vector3f> pts_G;
  // classify -> stairs, levels, labels, obstacles, dropoffs, terrain: the floor one stands
  // on, as z in G (NaN when none), and the cosine / sine bounds by which planes were called
  // level (|n_z| >= cos_level) and vertical (|n_z| <= sin_vertical).
  double floor_z = std::numeric_limits<double>::quiet_NaN();
  int floor_plane = -1;  // its plane (report.planes), -1 when none was found
  // classify: a ramp candidate's pixels along and across its slope, and their heights.
  std::vector<float> ramp_along, ramp_across, ramp_height;
  std::vector<uint8_t> ramp_bins;  // RampHolds: which 5 cm bins along the slope have points
  double cos_level = 1, sin_vertical = 0;
  // classify: per region, within the noise of a plane; reaches the image's top or side; its
  // top; its bottom (the part nearer the camera is out of view; ramps reads it too).
  std::vector<char> planar, at_edge, at_top, at_bottom;
  std::vector<int> column_valid;     // per image column, its pixels with depth
  int col_lo = 0, col_hi = 0;        // classify -> obstacles: the image's sides, its outermost
                                     // columns with depth in a twentieth of the rows
  std::vector<char> wall_end_ref;    // classify (WallEnds): per plane, a wall whose end it seeks
  std::vector<int> face_of;          // classify (WallEnds): per plane, its face's first piece
  std::vector<Plane> face_joined;    // classify (WallEnds): per face, its pieces joined
  std::vector<char> face_at_top;     // classify (WallEnds): per face, a piece at the view's top
  std::vector<char> face_at_bottom;  // and a piece at the view's bottom
  std::vector<char> wall_tall;       // classify (WallEnds): a wall's piece standing tall
  std::vector<int> face_members;     // classify (WallEnds): per face, its pieces
  std::vector<char> face_open;       // classify (WallEnds): per face, a piece not yet a wall
  std::vector<int> low_face, low_face_own, low_face_above;  // classify (LowFaces)
  // classify: per region, its slot in span_values (-1: none) and its width along its plane
  // over its points 10 cm or more above the floor (-1: not measured).
  std::vector<int> span_slot;
  std::vector<std::vector<std::pair<float, float>>> span_values;  // along its plane, z
  std::vector<double> plane_span;
  // stairs -> levels, labels: per plane, the class the stair gives it (kStairTread,
  // kStairRiser) or kUnknown where it gives none; per pixel, the stair's label by height
  // (tread, riser, or floor on a landing), 0 elsewhere.
  std::vector<Label> stair_class;
  std::vector<uint8_t> stair_pixel;
  // levels -> labels: per plane, 1 when it is floor at another level.
  std::vector<char> level_floor;
  // ramps -> dropoffs: the slope of a ramp going down one is on (reported underfoot within
  // the last kRampUnderfootS), else 0; ground ahead lower by its slope is no drop.
  double ramp_underfoot_deg = 0;

  // The report, the stack's output. Written by: stamp_ns, status, valid - Process;
  // R_GC, tilt_from_imu - level; camera_height_m, floor_found, floor_assumed, planes (their
  // first class) - classify; stairs - stairs; ramp - ramps; planes' final class and labels -
  // labels; obstacles, bumps and their pixels in labels - obstacles; dropoff - dropoffs;
  // grid and the bumps only the grid shows - terrain; free - free directions; smoothness -
  // smoothness; colour fields - colour floor; times - Process.
  SceneReport report;
};

/// Kept across frames. Written by stairs (stairs going up: their riser and when they were
/// seen), read by levels (from on the stairs, a landing a whole number of risers up is floor).
/// Written by ramps (a ramp going down reported underfoot: its slope and when), read by ramps
/// into FrameState::ramp_underfoot_deg for dropoffs.
///
/// Written by level, read by GravityHint: the attitude sensor's offset against the camera (a
/// mounting offset, an accelerometer offset), as rotation vectors in C that turn the sensor's
/// up onto the floor's normal (or the walls' up, or two parallel levels' one), one per frame with
/// a floor or walls (a ring of at most CameraParams::attitude_offset_frames), each with how many
/// others lie within 1 deg of it and whether walls or a level pair vouched for it;
/// the estimate is the median of one such cluster, kept until another has been the largest
/// for 30 s and holds twice its frames. The floor under the feet is level most of the time: a
/// ramp walked for a while forms its own cluster (the ring may hold nothing else by its end),
/// and an estimate taken on one is left once the level floor has been the larger for 30 s,
/// or at once when walls vouch for another in 3 frames and never did for it, or when the
/// floor walked on now was walked in more separate stretches (up_visits) than it. (An estimate of
/// fewer than 3 frames gives way to a larger cluster vouched for more often.)
struct StackMemory {
  double recent_up_riser_m = 0;
  int64_t recent_up_stamp_ns = 0;
  double down_ramp_deg = 0;  // ramps: a ramp going down last reported underfoot, and when
  int64_t down_ramp_stamp_ns = -1;
  std::vector<Eigen::Vector3d> up_offsets;  // ring buffer
  std::vector<int> up_neighbours;           // per sample: others within kAgreeRad
  std::vector<char> up_evidence;            // per sample: walls or a level pair vouched for it
  std::vector<double> up_d;                 // per sample: the floor's distance off the height
  std::vector<int64_t> up_stamp;            // per sample: its frame's time
  bool up_swept = false;  // the cluster in use came sweeping into the height (CameSweeping)
  struct Miss {           // a plane passed over for its distance, in the last frames
    Eigen::Vector3d w;    // its offset from the sensor's up, as up_offsets
    double d_off;         // its distance off the camera's height
    int64_t stamp_ns;
  };
  std::vector<Miss> up_misses;
  struct Visit {        // a stretch of frames whose floor measures agreed, oldest first
    Eigen::Vector3d w;  // their mean offset, as up_offsets
    int64_t last_ns;
    int n;
  };
  std::vector<Visit> up_visits;  // at most kMaxVisits (level.cc)
  size_t up_offsets_next = 0;
  Eigen::Vector3d up_offset = Eigen::Vector3d::Zero();
  bool has_up_offset = false;
  bool has_up_cluster = false;                         // up_offset is a cluster's median
  Eigen::Vector3d up_rival = Eigen::Vector3d::Zero();  // another cluster, the largest
  int64_t up_rival_since_ns = -1;                      // since then (-1: none)
  bool up_established = false;  // the cluster in use has held kMinOffsetFrames frames
  // ConfirmBumps: the bumps found (before confirmation) in the last frames, G, and when.
  struct SeenBump {
    Eigen::Vector3d lo, hi;
    int64_t stamp_ns;
  };
  std::vector<SeenBump> recent_bumps;
};

}  // namespace wayfind::stack::internal

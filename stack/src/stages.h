// The stages of the perception stack, in the order Stack::Process runs them (one file each).
// Each reads and writes the FrameState fields its comment names (frame_state.h has who
// writes and who reads each field); frames C and G as there. Stages that keep buffers from
// frame to frame are small classes owning them; the others are functions.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <utility>

#include "frame_state.h"
#include "wayfind/stack/params.h"

namespace wayfind::stack::internal {

/// A point's signed distance (m) from a plane in G, positive on the camera's side (G shares
/// C's origin, where n . p + d is d).
inline double CameraSideDistance(const Plane& pl, const Eigen::Vector3d& p_G) {
  return (pl.d >= 0 ? 1.0 : -1.0) * (pl.normal_G.dot(p_G) + pl.d);
}

/// The height (z in G) of a plane that is not vertical at (x, y) in G.
inline double PlaneZAt(const Plane& pl, double x, double y) {
  return -(pl.normal_G.x() * x + pl.normal_G.y() * y + pl.d) / pl.normal_G.z();
}

/// Whether an upright plane with normal `n` (G) runs along the way: it faces sideways more
/// than twice as much as it faces the camera (objects in the way face the camera).
inline bool RunsAlongTheWay(const Eigen::Vector3d& n) {
  return std::abs(n.y()) > 2 * std::abs(n.x());
}

/// The extent [first, second] of the box lo..hi (in G) along a vertical plane with normal
/// `normal_G`: its corners projected on the level direction in the plane.
inline std::pair<double, double> AlongExtent(const Eigen::Vector3d& normal_G,
                                             const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  const Eigen::Vector2d u = Eigen::Vector2d(-normal_G.y(), normal_G.x()).normalized();
  const double p0 = u.dot(lo.head<2>()), p1 = u.dot(hi.head<2>()),
               p2 = u.dot(Eigen::Vector2d(lo.x(), hi.y())),
               p3 = u.dot(Eigen::Vector2d(hi.x(), lo.y()));
  return {std::min({p0, p1, p2, p3}), std::max({p0, p1, p2, p3})};
}

/// The least and greatest signed distance (CameraSideDistance) from `pl` of the box lo..hi's
/// four level corners, taken at height z.
inline std::pair<double, double> SideDistanceExtent(const Plane& pl, const Eigen::Vector3d& lo,
                                                    const Eigen::Vector3d& hi, double z) {
  double d_lo = std::numeric_limits<double>::infinity(), d_hi = -d_lo;
  for (int corner = 0; corner < 4; ++corner) {
    const double d = CameraSideDistance(
        pl, Eigen::Vector3d((corner & 1 ? hi : lo).x(), (corner & 2 ? hi : lo).y(), z));
    d_lo = std::min(d_lo, d);
    d_hi = std::max(d_hi, d);
  }
  return {d_lo, d_hi};
}

/// How far behind a wall's surface its end face (a jamb, a wall's thickness) may reach.
constexpr double kWallThicknessM = 0.5;

/// level.cc. Rotation G <- C from an attitude sample: R_GC = Ry(pitch) Rx(roll) R_KC (the
/// guide paper's Formula 1 with the yaw left out, since G keeps the camera's heading).
Eigen::Matrix3d LevelFromImu(const sensors::ImuSample& s);
/// level.cc. Rotation G <- C that makes `up_C` (in C) the z axis of G.
Eigen::Matrix3d LevelFromUp(const Eigen::Vector3d& up_C);
/// level.cc. Reads imu; writes has_up_C, up_C (the hint the plane methods may use).
void GravityHint(const CameraParams& cam, FrameState& s, const StackMemory& memory);
/// level.cc. Reads imu, up_C, fits, seg.regions, cloud. Writes report.R_GC,
/// report.tilt_from_imu and pts_G. Returns false when gravity is unknown (no attitude sample
/// and no plane facing up-ish); report.status then says so.
bool Level(const CameraParams& cam, FrameState& s, StackMemory& memory);

/// A plane segmentation method (planes.cc, planes_ransac.cc, planes_normals.cc), owning its
/// scratch. Reads cloud and, when has_up_C, up_C; writes seg (regions' sums and a region
/// per pixel, in C).
class PlaneSegmenter {
 public:
  virtual ~PlaneSegmenter() = default;
  virtual void Segment(const OrganizedCloud& cloud, const Eigen::Vector3d* up_C,
                       Segmentation& seg) = 0;
};
/// Adding a method: one file with its PlaneSegmenter and one line here.
std::unique_ptr<PlaneSegmenter> MakePlaneSegmenter(const PlaneParams& p, const CameraParams& cam);
/// planes.cc. Runs `method` and fits every region. Writes seg, fits.
void SegmentPlanes(PlaneSegmenter& method, FrameState& s);

/// classify.cc. Reads seg, fits, pts_G, report.R_GC. Writes report.planes (statistics in G,
/// first class), floor_z, cos_level, sin_vertical, at_bottom, report.floor_found,
/// floor_assumed, camera_height_m, and the "no floor found" status.
void Classify(const ClassifyParams& p, const CameraParams& cam, FrameState& s);

/// classify.cc. Whether region i runs out of the image's bottom along its slope (the slope
/// towards the camera within 30 deg): more of it lies nearer, out of view. Reads at_bottom.
bool CutAlongItsSlope(const FrameState& s, size_t i);

/// stairs.cc. The height histogram of level surfaces in a lane ahead, walked in riser steps
/// from the floor and checked against the step planes. Reads pts_G, seg, report.planes,
/// floor_z, cos_level, sin_vertical. Writes report.stairs, stair_class, stair_pixel, and
/// `memory` (stairs going up).
void DetectStairs(const StairParams& p, const CameraParams& cam, FrameState& s,
                  StackMemory& memory);

/// ramps.cc. The largest ramp plane. Reads report.planes, camera_height_m, at_bottom; writes
/// report.ramp.
void ReportRamp(const RampParams& p, FrameState& s);
/// After ReportRamp: keeps a ramp going down reported underfoot, and sets
/// s.ramp_underfoot_deg while it is recent (walking on down it, its near part below the view).
void RecallRampUnderfoot(FrameState& s, StackMemory& memory);

/// levels.cc. Floor at other levels: large level planes near the floor's height (a landing)
/// or below it (the foot of stairs), and from on stairs going up a landing a whole number of
/// risers up. Reads report.planes, stair_class, floor_z, cos_level, memory. Writes level_floor.
void FindOtherLevels(const LevelParams& p, FrameState& s, const StackMemory& memory);

/// terrain.cc. After the terrain stage: a bump is reported only where a frame within the
/// last 0.5 s found one too (allowing for the way one walks or turns in between): noise that
/// clears a bump's bar in one frame rarely does in the next, a cable does. The rest go to
/// report.unconfirmed_bumps. Reads and writes report.bumps and `memory`.
void ConfirmBumps(FrameState& s, StackMemory& memory);

/// labels.cc. Each plane's final class (stairs' and levels' decisions over classify's) and a
/// label per pixel from its plane, then the stair's pixels by height. Reads seg,
/// stair_class, level_floor, stair_pixel. Writes report.planes[].cls and report.labels.
void AssignLabels(FrameState& s);

/// obstacles.cc. Voxel grid, pass-through, floor removal, Euclidean clusters, boxes. Reads
/// pts_G, floor_z, report.planes, report.stairs, report.labels. Writes report.obstacles,
/// report.bumps (sorted by distance) and their pixels in report.labels.
class ObstacleStage {
 public:
  void Run(const ObstacleParams& p, const BumpParams& bumps, const CameraParams& cam,
           FrameState& s);

 private:
  std::vector<uint16_t> voxel_count_;  // dense grid, cleared where occupied_ says
  std::vector<int> voxel_label_;
  std::vector<long> occupied_;  // voxels holding points this frame
  // The candidate points, in order, and each one's voxel.
  std::vector<std::pair<uint32_t, long>> candidates_;
  NoiseByRange floor_noise_;         // the floor points' heights
  std::vector<int> walls_;           // the walls a cluster may lie flush on (plane indices)
  std::vector<int> flush_;           // per cluster and wall, its points flush on the wall
  std::vector<int> cluster_parent_;  // per cluster, the cluster it is a fragment of, or itself
};

/// dropoffs.cc. Where the floor ends ahead and the ground beyond lies lower. Reads pts_G,
/// floor_z, report.labels, report.floor_assumed. Writes report.dropoff.
class DropoffStage {
 public:
  void Run(const DropoffParams& p, const CameraParams& cam, FrameState& s);

 private:
  std::vector<float> floor_x_, below_z_, below_x_;
};

/// terrain.cc. The wheelchair paper's grid: height map, gradients, the connected averaging
/// mask, five classes; then the bumps only the grid's averaged heights show (a 2 cm cable).
/// Reads pts_G, floor_z, report.labels, report.bumps. Writes report.grid, adds to
/// report.bumps.
class TerrainStage {
 public:
  /// Bumps by `bumps`; ramps where the smoothed slope is steeper than classify.ramp_min_deg.
  void Run(const TerrainParams& p, const BumpParams& bumps, const ClassifyParams& classify,
           const CameraParams& cam, FrameState& s);

 private:
  void Classes(const TerrainParams& p, const BumpParams& bumps, FrameState& s);
  void Smooth(const TerrainParams& p, double ramp_min_deg, FrameState& s);
  // Smooth's averaging mask, into smooth_h_: grown inside the window (the paper), or over
  // the floor connected anywhere in the grid.
  void AverageInWindow(int half, const DrivabilityGrid& g);
  void AverageOverStretches(int half, int mask_cells, const DrivabilityGrid& g);
  void GridBumps(const BumpParams& bumps, const CameraParams& cam, FrameState& s);
  std::vector<float> sum_, filled_, smooth_h_, comp_heights_;
  std::vector<int> n_, comp_, seen_, stack_, members_, comp_start_, sat_n_, stamp_;
  std::vector<double> sat_h_;
  std::vector<uint8_t> hard_, ground_, ramp_cell_;
  NoiseByRange cell_noise_;  // the floor cells' mean heights: what averaging leaves of noise
};

/// free_directions.cc. Left, ahead and right free within the safety distance (NAVI). Reads
/// report.grid, report.dropoff. Writes report.free.
void FindFreeDirections(const FreeParams& p, FrameState& s);

/// smoothness.cc. UPD, VAR and DNV (the guide paper) as maps over the ground, their means
/// over floor pixels, and patches of rough ground; inside a patch, bumps, ramp planes and
/// objects under 10 cm become its floor. Reads cloud, pts_G, floor_z, seg, report.labels,
/// planes, bumps, obstacles. Writes report.smoothness, smoothness_map, rough,
/// times.normals_ms, and where a patch explains them report.bumps, obstacles, ramp, planes'
/// classes and labels.
class SmoothnessStage {
 public:
  void Run(const SmoothnessParams& p, const RampParams& ramps, const CameraParams& cam,
           FrameState& s);

 private:
  std::vector<double> cell_area_;  // m^2 of each rough cell
  std::vector<uint8_t> visited_;   // cells already in a patch (or in one too small)
  std::vector<int> queue_;
  std::vector<int> plane_rough_, plane_px_;
  std::vector<float> resid_, heights_;
};

}  // namespace wayfind::stack::internal

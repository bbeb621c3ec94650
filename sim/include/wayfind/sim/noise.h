// Depth sensor noise models: pure functions of (clean view, parameters, seeded generator).
// Input depth is the z coordinate in the optical frame C in metres (0 = no surface); output is
// uint16 millimetres with 0 = no reading, as OpenNI2 delivers it. Sources of every constant
// are in ../shared/reference.md and cited beside them.
#pragma once

#include <array>
#include <random>
#include <string>
#include <vector>

#include "wayfind/sensors/frames.h"

namespace wayfind::sim {

enum class NoiseKind { kIdeal, kKinectV1, kKinectV2, kRealSense };
/// "ideal", "kinect1", "kinect2", "realsense"; throws std::invalid_argument otherwise.
NoiseKind NoiseKindFromName(const std::string& name);
/// The name NoiseKindFromName takes.
const char* NoiseKindName(NoiseKind kind);

/// Spatially correlated axial noise: the standard normal deviate that scales a pixel's axial
/// sigma is a blend of smooth fields (sim/src/smooth_field.h) and white noise, with these
/// shares of its variance, so each pixel keeps the model's sigma and neighbours share part of
/// their error (the blobs and horizontal bands of real residual images). Shares of 0 give
/// white noise.
struct CorrelatedNoise {
  double blob_share = 0.0;  // cells of blob_cell_px: correlation over tens of pixels
  int blob_cell_px = 24;
  double fine_share = 0.0;  // cells of fine_x_px x fine_y_px: neighbour correlation
  int fine_x_px = 4, fine_y_px = 4;
  double band_share = 0.0;  // long thin cells: horizontal bands
  int band_x_px = 64, band_y_px = 2;
  /// Empty when valid, else the reason.
  std::string Validate() const;
};

/// Kinect v1 (structured light). Defaults are the figures measured on real frames
/// (../shared/data/real: the CAPE tunnel, TUM fr3 office), by plane-fit residuals in 20-40 px
/// patches; `Analytic()` turns every effect beyond Nguyen's sigma, the 1/8-px disparity and
/// the projector shadow off, for tests with closed-form answers.
struct KinectV1Params {
  double min_range_m = 0.5;
  // Readings thin out from 3 m (far_valid) and continue to about 9 m, as measured (8% of TUM
  // office's valid pixels lie beyond 4.5 m, up to 9.3 m).
  double max_range_m = 9.0;
  double baseline_m = 0.075;              // projector-camera baseline (reference.md)
  double disparity_subpixel = 1.0 / 8.0;  // disparity resolved to 1/8 px (reference.md)
  double lateral_sigma_px = 0.5;          // simkinect: 0.5 px Gaussian shift (Handa 2014)
  double grazing_max_deg = 80.0;          // no reading beyond this incidence angle
  double discontinuity_rel = 0.04;        // neighbours differing by > 4% of z: an edge
  bool axial_noise = true;
  // Projector shadow, found from the camera's own depth along each row (the epipolar line):
  // no second render.
  bool shadow = true;
  // Neighbour correlation of residuals 0.56-0.82, 8x8 means keeping 0.44-0.67 of one pixel's
  // sigma (white noise: 0.125).
  CorrelatedNoise correlated{0.22, 24, 0.6, 5, 4, 0.10, 64, 2};
  // Share of readings kept at depth z (piecewise linear in z, blob-shaped holes of
  // hole_cell_px): floor pixels with a reading at 3-4 / 4-4.5 / 4.5-5 / 5-6 / 6-7 m were
  // 0.92 / 0.83 / 0.44 / 0.20 / 0.11 on the real frames. Empty: every reading kept.
  std::vector<std::array<double, 2>> far_valid = {
      {3.0, 1.0},  {4.0, 0.86}, {4.4, 0.80}, {4.7, 0.45}, {5.0, 0.30}, {5.5, 0.21},
      {6.0, 0.15}, {6.5, 0.11}, {7.0, 0.08}, {8.0, 0.04}, {9.0, 0.0}};
  int hole_cell_px = 12;
  int dead_band_right_px = 8;  // no readings in the last 8 columns (measured on Kinect v1)
  // Edges wander smoothly along their length (real: 1.4-1.9 px, correlation 0.91-0.94 from
  // one row to the next): the depth across an edge is read at a smoothly displaced position.
  double edge_wander_px = 1.6;
  int edge_wander_cell_px = 28;
  // Share of edge crossings (away from the shadow) with no reading: 23% on real frames.
  double edge_dropout_share = 0.23;
  // Share of shadow-side edges that keep a gap (23-56% real), and the gap's width as a share
  // of the geometric shadow (0.3-0.9 real); the rest of the shadow reads the background.
  double shadow_gap_share = 0.4;
  double shadow_gap_min = 0.3, shadow_gap_max = 0.9;
  int edge_cell_px = 16;  // correlation length of the dropout and gap decisions along an edge

  /// Nguyen's sigma, 1/8-px disparity, 0.5 px lateral shift, shadow, 0.5-4.5 m, edges
  /// without a reading: the model before the measured effects.
  static KinectV1Params Analytic();
  /// Empty when valid, else the reason.
  std::string Validate() const;
};

/// Kinect v2 (time of flight).
struct KinectV2Params {
  double min_range_m = 0.5;  // reference.md: 0.5-4.5 m
  double max_range_m = 4.5;
  double grazing_max_deg = 80.0;
  // Mixed-depth ("flying") pixels: pixels within flying_radius_px of a depth edge take a
  // blend of both sides with probability flying_pixel_prob, else no reading (real Kinect v2:
  // about 3.6 mixed pixels per edge crossing).
  double flying_pixel_prob = 0.9;
  int flying_radius_px = 2;
  double edge_rel = 0.05;  // depth jump (relative) that makes an edge
  // Measured on the Kinect v2 stair frame: neighbour correlation 0.72 along rows, 0.19
  // across; 8x8 means keep 0.44 of a pixel's sigma.
  CorrelatedNoise correlated{0.1, 24, 0.4, 4, 1, 0.0, 64, 2};
  /// White noise, flying pixels only next to an edge (radius 1, probability 0.5).
  static KinectV2Params Analytic();
  std::string Validate() const;
};

/// RealSense D4xx-class active stereo (D435: 50 mm baseline), depth at 640x480 or 424x240.
/// Axial sigma = z^2 * subpixel / (f b) (Intel's depth RMS error formula, subpixel 0.08),
/// correlated over the matching window; occlusion shadow beside near objects from the right
/// imager; no reading in the left band the right imager does not see (u < f b / z); then the
/// SDK's post-processing as enabled by default in its viewer: the edge-preserving spatial
/// filter (alpha 0.5, delta 20 in disparity units of 1/32 px) and hole filling (each hole
/// takes the farther of its left and upper neighbours, limited here to holes of up to
/// hole_fill_max_px along a row).
struct RealSenseParams {
  double min_range_m = 0.28;  // D435 minimum depth at 640x480
  double max_range_m = 10.0;
  double baseline_m = 0.050;
  double subpixel = 0.08;  // RMS disparity error, px
  double grazing_max_deg = 78.0;
  CorrelatedNoise correlated{0.15, 32, 0.6, 4, 4, 0.0, 64, 2};
  bool shadow = true;
  bool spatial_filter = true;
  double spatial_alpha = 0.5;
  double spatial_delta = 20.0;  // disparity units of 1/32 px
  int spatial_iterations = 2;
  bool hole_filling = true;
  int hole_fill_max_px = 16;
  static RealSenseParams Analytic();  // white noise, no post-processing
  std::string Validate() const;
};

/// Nguyen, Izadi & Lovell 2012 axial noise (reference.md): 0.0012 + 0.0019 (z - 0.4)^2 plus
/// the angle term (0.0001 / sqrt(z)) theta^2 / (pi/2 - theta)^2; metres.
double NguyenAxialSigma(double z_m, double theta_rad);
/// Depth step between adjacent 1/8-px disparities at z: z^2 * step / (f b).
double DisparityStep(double z_m, double fx_px, const KinectV1Params& p);
/// Kinect v2 axial noise (approximation of Fankhauser et al. 2015, "Kinect v2 for mobile
/// robot navigation": about 1.5 mm near, growing with z^2 and at grazing angles); metres.
double KinectV2AxialSigma(double z_m, double theta_rad);

/// The clean inputs a noise model reads. The incidence angle comes from `cos_incidence` (one
/// float a pixel) when given, else from `normal_C` (3 floats a pixel); with neither it is 0.
/// Shadows (the Kinect v1 projector's, the RealSense right imager's) are found from
/// `depth_m` along each row.
struct CleanDepth {
  const sensors::Intrinsics* k = nullptr;
  const std::vector<float>* depth_m = nullptr;
  const std::vector<float>* normal_C = nullptr;
  const std::vector<float>* cos_incidence = nullptr;
};

/// Ideal: metres to millimetres, rounded; 0 stays 0; beyond 65.535 m gives 0.
void ApplyIdeal(const CleanDepth& in, sensors::DepthImage& out);

/// Kinect v1 structured light: lateral shift with bilinear resampling, edges that wander and
/// drop out, grazing-angle dropout, projector shadow with partial gaps, spatially correlated
/// axial noise in the disparity domain, 1/8-px disparity quantisation, range limits with
/// far-range thinning, the right-edge dead band.
void ApplyKinectV1(const CleanDepth& in, const KinectV1Params& p, std::mt19937_64& rng,
                   sensors::DepthImage& out);

/// Kinect v2 time of flight: axial noise, flying pixels at depth edges, grazing dropout, range.
void ApplyKinectV2(const CleanDepth& in, const KinectV2Params& p, std::mt19937_64& rng,
                   sensors::DepthImage& out);

/// RealSense D4xx active stereo as described at RealSenseParams; what the right imager
/// (+baseline along x of C) does not see has no reading.
void ApplyRealSense(const CleanDepth& in, const RealSenseParams& p, std::mt19937_64& rng,
                    sensors::DepthImage& out);
/// Axial sigma of the RealSense model at z for focal length fx, metres.
double RealSenseAxialSigma(double z_m, double fx_px, const RealSenseParams& p);

}  // namespace wayfind::sim

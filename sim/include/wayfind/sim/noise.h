// Depth sensor noise models: pure functions of (clean view, parameters, seeded generator).
// Input depth is the z coordinate in the optical frame C in metres (0 = no surface); output is
// uint16 millimetres with 0 = no reading, as OpenNI2 delivers it. Sources of every constant
// are in ../shared/reference.md and cited beside them.
#pragma once

#include <random>
#include <string>
#include <vector>

#include "wayfind/sensors/frames.h"

namespace wayfind::sim {

enum class NoiseKind { kIdeal, kKinectV1, kKinectV2 };
/// "ideal", "kinect1", "kinect2"; throws std::invalid_argument otherwise.
NoiseKind NoiseKindFromName(const std::string& name);

struct KinectV1Params {
  double min_range_m = 0.5;   // issue default 0.5-4.5 m (reference.md: 0.8-4.0 default mode)
  double max_range_m = 4.5;   // set 8.0 for the low-accuracy far readings
  double baseline_m = 0.075;  // projector-camera baseline (reference.md)
  double disparity_subpixel = 1.0 / 8.0;  // disparity resolved to 1/8 px (reference.md)
  double lateral_sigma_px = 0.5;          // simkinect: 0.5 px Gaussian shift (Handa 2014)
  double grazing_max_deg = 80.0;          // no reading beyond this incidence angle
  double discontinuity_rel = 0.04;        // neighbours differing by > 4% of z: no reading
  bool axial_noise = true;
  bool shadow = true;  // projector shadow (needs the projector depth)
  // The projector's depth is rendered this many times smaller in each direction (shadow edges
  // land within a projector pixel, 2 camera pixels at 2; a quarter of the render cost).
  int projector_scale = 2;
};

struct KinectV2Params {
  double min_range_m = 0.5;  // reference.md: 0.5-4.5 m
  double max_range_m = 4.5;
  double grazing_max_deg = 80.0;
  double flying_pixel_prob = 0.5;  // share of edge pixels that become flying pixels
  double edge_rel = 0.05;          // depth jump (relative) that makes an edge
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
/// An empty `projector_depth_m` disables the shadow.
struct CleanDepth {
  const sensors::Intrinsics* k = nullptr;
  const std::vector<float>* depth_m = nullptr;
  const std::vector<float>* normal_C = nullptr;
  const std::vector<float>* cos_incidence = nullptr;
  // Depth seen from the projector (same orientation, +baseline along x of C), rendered with
  // ScaledIntrinsics(*k, projector_scale): (width / s) x (height / s).
  const std::vector<float>* projector_depth_m = nullptr;
  int projector_scale = 1;
};

/// Ideal: metres to millimetres, rounded; 0 stays 0; beyond 65.535 m gives 0.
void ApplyIdeal(const CleanDepth& in, sensors::DepthImage& out);

/// Kinect v1 structured light: lateral shift with bilinear resampling, discontinuity and
/// grazing-angle dropout, projector shadow, axial noise in the disparity domain, 1/8-px
/// disparity quantisation, range limits.
void ApplyKinectV1(const CleanDepth& in, const KinectV1Params& p, std::mt19937_64& rng,
                   sensors::DepthImage& out);

/// Kinect v2 time of flight: axial noise, flying pixels at depth edges, grazing dropout, range.
void ApplyKinectV2(const CleanDepth& in, const KinectV2Params& p, std::mt19937_64& rng,
                   sensors::DepthImage& out);

}  // namespace wayfind::sim

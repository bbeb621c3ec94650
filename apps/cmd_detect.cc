// wayfind detect: the stack on one depth frame (a real one from a file, or a recording's),
// printing what it found.
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "commands.h"
#include "wayfind/sensors/image_io.h"
#include "wayfind/sensors/recording.h"
#include "wayfind/sensors/visualize.h"
#include "wayfind/stack/stack.h"

namespace wayfind::apps {
namespace {

struct DetectArgs {
  DepthFileArgs file;
  bool planes = false;
  std::string rpy;
  double camera_height = 0;
  StackArgs stack;
  std::string labels_out;
  std::string smoothness_out;
  std::string color;
};

std::string Deg(double rad) {
  std::ostringstream o;
  o.precision(1);
  o << std::fixed << rad * 180 / M_PI;
  return o.str();
}

}  // namespace

std::string DescribeReport(const stack::SceneReport& r) {
  std::ostringstream o;
  o.setf(std::ios::fixed);
  o.precision(2);
  if (!r.valid) {
    o << "cannot see: " << r.status << "\n";
    return o.str();
  }
  o << "floor " << (r.floor_assumed ? "assumed" : "found") << ", camera " << r.camera_height_m
    << " m above it (tilt from " << (r.tilt_from_imu ? "the attitude sensor" : "the floor plane")
    << ")\n";
  int walls = 0;
  for (const auto& p : r.planes) walls += p.cls == stack::Label::kWall;
  o << "planes " << r.planes.size() << ", walls " << walls << "\n";
  if (r.stairs.found) {
    o << "stairs going " << (r.stairs.up ? "up" : "down") << ", " << r.stairs.steps
      << (r.stairs.complete ? " steps (the whole flight)" : " steps (so far: its end not in view)")
      << ", riser " << r.stairs.riser_m << " m, tread " << r.stairs.tread_m << " m, "
      << r.stairs.distance_m << " m ahead, bearing " << Deg(r.stairs.bearing_rad) << " deg\n";
  }
  if (r.ramp.found) {
    o << "ramp going " << (r.ramp.up ? "up" : "down") << ", " << r.ramp.slope_deg << " deg, "
      << r.ramp.distance_m << " m ahead\n";
  }
  for (const auto& ob : r.obstacles) {
    o << "obstacle " << ob.distance_m << " m ahead, bearing " << Deg(ob.bearing_rad) << " deg, "
      << ob.width_m << " m wide, " << ob.height_m << " m high\n";
  }
  for (const auto& b : r.bumps) {
    o << "bump " << b.distance_m << " m ahead, " << b.height_m << " m high\n";
  }
  // One frame cannot confirm a bump (the stack reports one a second frame finds too).
  for (const auto& b : r.unconfirmed_bumps) {
    o << "bump, unconfirmed (one frame), " << b.distance_m << " m ahead, " << b.height_m
      << " m high\n";
  }
  for (const auto& g : r.rough) {
    o << "rough ground " << g.distance_m << " m ahead, bearing " << Deg(g.bearing_rad) << " deg, "
      << g.area_m2 << " m^2" << (g.in_path ? ", in the path" : "") << "\n";
  }
  if (r.dropoff.found)
    o << "drop-off " << r.dropoff.distance_m << " m ahead, " << r.dropoff.drop_m << " m down"
      << (r.dropoff.level_below ? " onto level ground" : "") << "\n";
  o << "free: left " << (r.free.left ? "yes" : "no") << ", ahead " << (r.free.ahead ? "yes" : "no")
    << ", right " << (r.free.right ? "yes" : "no") << "\n";
  o << "smoothness: UPD " << r.smoothness.upd << ", VAR " << r.smoothness.var * 1e6 << " mm^2, DNV "
    << r.smoothness.dnv << "\n";
  o << "time " << r.times.total_ms << " ms CPU (range stack)";
  if (r.color_floor) o << ", colour floor " << r.times.color_ms << " ms";
  o << "\n";
  return o.str();
}

namespace {

int Run(const DetectArgs& a) {
  try {
    const sensors::RgbdFrame frame = ReadDepthFile(a.file, a.color);
    if (!a.color.empty() && frame.color.empty()) {
      std::cerr << "error: " << a.color << " is not the size of the depth image\n";
      return 1;
    }
    stack::StackParams p;
    if (!LoadStackArgs(a.stack, p)) return 1;
    p.color_floor.enabled = !a.color.empty();
    if (a.camera_height > 0) p.camera.height_m = a.camera_height;
    stack::Stack st(p);
    std::optional<sensors::ImuSample> imu;
    if (!a.rpy.empty()) {
      double v[3];
      char c1 = 0, c2 = 0;
      std::istringstream ss(a.rpy);
      if (!(ss >> v[0] >> c1 >> v[1] >> c2 >> v[2]) || c1 != ',' || c2 != ',') {
        std::cerr << "error: --rpy must be roll,pitch,yaw in degrees\n";
        return 2;
      }
      sensors::ImuSample s;
      s.rpy_rad = Eigen::Vector3d(v[0], v[1], v[2]) * M_PI / 180;
      imu = s;
    }
    const auto& r = st.Process(frame, imu);
    std::cout << DescribeReport(r);
    if (a.planes) {
      std::cout << std::fixed << std::setprecision(2);
      for (size_t i = 0; i < r.planes.size(); ++i) {
        const stack::Plane& pl = r.planes[i];
        const double tilt = std::acos(std::min(1.0, std::abs(pl.normal_G.z()))) * 180 / M_PI;
        std::cout << "plane " << i << " " << stack::LabelName(pl.cls) << ": tilt " << tilt
                  << " deg, height " << pl.height_m << " m, x " << pl.min_G.x() << ".."
                  << pl.max_G.x() << " y " << pl.min_G.y() << ".." << pl.max_G.y() << " z "
                  << pl.min_G.z() << ".." << pl.max_G.z() << " m, " << pl.pixels << " px, rms "
                  << pl.rms_m * 1000 << " mm\n";
      }
    }
    if (r.color_floor) {
      std::cout << "floor by colour (" << r.color_method << "): reaches " << std::setprecision(2)
                << std::fixed << r.floor_far_m << " m ahead; the depth floor reaches "
                << r.range_floor_far_m << " m; down a 0.8 m lane ahead unbroken " << r.lane_floor_m
                << " m (depth alone " << r.range_lane_floor_m << " m)\n";
      auto junction = [](double d, bool l, bool rt) {
        std::ostringstream o;
        if (d < 0) return std::string("none");
        o << std::setprecision(2) << std::fixed << d << " m ahead, "
          << (l && rt ? "both sides"
              : l     ? "left"
                      : "right");
        return o.str();
      };
      std::cout << "floor widens (junction): "
                << junction(r.junction_m, r.junction_left, r.junction_right)
                << " by colour; by depth alone "
                << (r.range_junction_m < 0
                        ? "none"
                        : std::to_string(r.range_junction_m).substr(0, 4) + " m ahead")
                << "\n";
    }
    if (!a.smoothness_out.empty() && !r.smoothness_map.upd.empty())
      sensors::WriteColorPng(a.smoothness_out, SmoothnessImage(r.smoothness_map));
    if (!a.labels_out.empty()) {
      sensors::WriteColorPng(a.labels_out,
                             sensors::ColorizeLabels(r.label_width, r.label_height, r.labels));
    }
    return r.valid ? 0 : 4;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace

void RegisterDetect(CLI::App& app) {
  static DetectArgs args;
  auto* cmd = app.add_subcommand(
      "detect", "Run the perception stack on one depth image and print what it sees");
  AddDepthFileOptions(cmd, args.file);
  cmd->add_option("--rpy", args.rpy,
                  "Attitude of the camera body (REP-103), roll,pitch,yaw in degrees");
  cmd->add_option("--camera-height", args.camera_height,
                  "Expected camera height above the floor (m)");
  AddStackOptions(cmd, args.stack);
  cmd->add_option("--color", args.color,
                  "Colour PNG registered to the depth: expand the floor with colour (NAVI II-B)");
  cmd->add_option("--labels", args.labels_out, "Write the pseudo-coloured labels to this PNG");
  cmd->add_option("--smoothness", args.smoothness_out,
                  "Write the smoothness maps (UPD | VAR | DNV | rough ground) to this PNG");
  cmd->add_flag("--planes", args.planes, "List every plane (class, tilt, height, extent in G)");
  cmd->callback([] { SetExitCode(Run(args)); });
}

}  // namespace wayfind::apps

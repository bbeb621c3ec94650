#include "wayfind/scenes/scene.h"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <sstream>

namespace wayfind::scenes {
namespace {
constexpr std::array<std::string_view, kNumClasses> kClassNames = {
    "background",  "floor",    "wall", "ceiling", "ramp", "stair_tread",
    "stair_riser", "obstacle", "bump", "door",    "rough"};
}  // namespace

std::string_view ClassName(SurfaceClass c) {
  const auto i = static_cast<size_t>(c);
  return i < kClassNames.size() ? kClassNames[i] : "invalid";
}

std::optional<SurfaceClass> ClassFromName(std::string_view name) {
  for (size_t i = 0; i < kClassNames.size(); ++i) {
    if (kClassNames[i] == name) return static_cast<SurfaceClass>(i);
  }
  return std::nullopt;
}

std::optional<Texture> TextureFromName(std::string_view name) {
  if (name == "none") return Texture::kNone;
  if (name == "checker") return Texture::kChecker;
  if (name == "speckle") return Texture::kSpeckle;
  if (name == "carpet") return Texture::kCarpet;
  if (name == "stripes") return Texture::kStripes;
  return std::nullopt;
}

void Scene::Bounds(Eigen::Vector3f& lo, Eigen::Vector3f& hi) const {
  lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::max());
  hi = -lo;
  for (const auto& t : triangles) {
    for (const auto& v : t.v) {
      lo = lo.cwiseMin(v);
      hi = hi.cwiseMax(v);
    }
  }
}

std::vector<size_t> Scene::ClassHistogram() const {
  std::vector<size_t> h(kNumClasses, 0);
  for (const auto& t : triangles) ++h[static_cast<size_t>(t.cls)];
  return h;
}

std::string Summarize(const Scene& s) {
  std::ostringstream o;
  o.setf(std::ios::fixed);
  o.precision(2);
  o << "scene " << s.name;
  if (!s.description.empty()) o << ": " << s.description;
  o << "\n  elements: " << s.elements.size() << ", triangles: " << s.triangles.size()
    << ", materials: " << s.materials.size() << "\n";
  Eigen::Vector3f lo, hi;
  s.Bounds(lo, hi);
  o << "  bounds: [" << lo.x() << ", " << lo.y() << ", " << lo.z() << "] .. [" << hi.x() << ", "
    << hi.y() << ", " << hi.z() << "] m\n";
  o << "  triangles by class:";
  const auto h = s.ClassHistogram();
  for (int c = 0; c < kNumClasses; ++c) {
    if (h[c]) o << " " << ClassName(static_cast<SurfaceClass>(c)) << "=" << h[c];
  }
  o << "\n";
  for (const auto& e : s.elements) {
    o << "  #" << e.instance << " " << e.type << " (line " << e.line << "): " << e.triangles
      << " triangles\n";
  }
  for (const auto& st : s.truth.stairs) {
    o << "  stairs #" << st.instance << ": " << st.steps << " steps " << (st.up ? "up" : "down")
      << ", riser " << st.riser_m << " m, tread " << st.tread_m << " m, first edge at ["
      << st.first_edge_W.x() << ", " << st.first_edge_W.y() << ", " << st.first_edge_W.z() << "]\n";
  }
  for (const auto& r : s.truth.ramps) {
    o << "  ramp #" << r.instance << ": " << (r.up ? "up" : "down") << " " << r.slope_deg
      << " deg (1:" << r.run_m / r.rise_m << "), rise " << r.rise_m << " m over " << r.run_m
      << " m, starts at [" << r.start_W.x() << ", " << r.start_W.y() << ", " << r.start_W.z()
      << "]\n";
  }
  for (const auto& ob : s.truth.obstacles) {
    o << "  " << (ob.traversable ? "bump" : "obstacle") << " #" << ob.instance << " (" << ob.kind
      << "): height " << ob.height_m << " m at [" << ob.center_W.x() << ", " << ob.center_W.y()
      << "]\n";
  }
  for (const auto& d : s.truth.dropoffs) {
    o << "  drop-off #" << d.instance << " (" << d.kind << "): " << d.drop_m << " m, edge ["
      << d.edge_a_W.x() << ", " << d.edge_a_W.y() << "] - [" << d.edge_b_W.x() << ", "
      << d.edge_b_W.y() << "]\n";
  }
  for (const auto& m : s.movers) {
    static const char* kModes[] = {"to and fro", "round", "once"};
    o << "  person #" << m.instance << ": " << m.height_m << " m tall, walks " << m.path_W.size()
      << " points " << kModes[static_cast<int>(m.mode)] << " at " << m.speed_mps << " m/s from ["
      << m.path_W[0].x() << ", " << m.path_W[0].y() << "] after " << m.start_s << " s\n";
  }
  for (const auto& [name, p] : s.poses) {
    o << "  pose " << name << ": [" << p.position_W.x() << ", " << p.position_W.y() << ", "
      << p.position_W.z() << "] yaw " << p.yaw_rad * 180 / M_PI << " deg\n";
  }
  return o.str();
}

std::string BundledSceneDir() {
  namespace fs = std::filesystem;
  if (const char* env = std::getenv("WAYFIND_SCENE_DIR"); env && *env) return env;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    for (const fs::path& cand :
         {exe.parent_path() / ".." / "share" / "wayfind" / "scenes",
          exe.parent_path() / ".." / ".." / "share" / "wayfind" / "scenes"}) {
      if (fs::is_directory(cand, ec)) return fs::weakly_canonical(cand, ec).string();
    }
  }
#ifdef WAYFIND_SOURCE_SCENE_DIR
  if (fs::is_directory(WAYFIND_SOURCE_SCENE_DIR, ec)) return WAYFIND_SOURCE_SCENE_DIR;
#endif
  return {};
}

std::vector<std::string> ListBundledScenes() {
  std::vector<std::string> names;
  const std::string dir = BundledSceneDir();
  if (dir.empty()) return names;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.path().extension() == ".yaml") names.push_back(e.path().stem().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

std::string ResolveScene(const std::string& path_or_name) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::is_regular_file(path_or_name, ec)) return path_or_name;
  const std::string dir = BundledSceneDir();
  if (!dir.empty()) {
    const fs::path p = fs::path(dir) / (path_or_name + ".yaml");
    if (fs::is_regular_file(p, ec)) return p.string();
  }
  throw SceneError(path_or_name +
                   ": no such scene file or bundled scene (see 'wayfind scenes list')");
}

}  // namespace wayfind::scenes

#include <gtest/gtest.h>

#include <algorithm>

#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <assimp/Importer.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>

#include "wayfind/scenes/geometry.h"
#include "wayfind/scenes/scene.h"
#include "wayfind/scenes/truth_io.h"

namespace wayfind::scenes {
namespace {

using Eigen::Vector3f;

std::vector<Triangle> Stairs(const StairParams& p) {
  std::vector<Triangle> tris;
  MeshBuilder mb;
  mb.out = &tris;
  BuildStairs(p, mb);
  return tris;
}

// Every tread triangle is horizontal at exactly (i + 1) * riser (up) or -(i + 1) * riser (down)
// and spans the tread depth; every riser is vertical at the step's x.
void CheckStairGeometry(const StairParams& p) {
  const auto tris = Stairs(p);
  std::map<int, std::pair<float, float>> tread_x;  // level -> x extent
  int risers = 0;
  for (const auto& t : tris) {
    if (t.cls == SurfaceClass::kStairTread || t.cls == SurfaceClass::kFloor) {
      const float z = t.v[0].z();
      for (const auto& v : t.v) ASSERT_NEAR(v.z(), z, 1e-6);
      const double level = (p.up ? z : -z) / p.riser;
      const int li = static_cast<int>(std::lround(level));
      ASSERT_NEAR(level * p.riser, li * p.riser, 1e-6) << "tread not at a step height";
      ASSERT_GE(li, 1);
      ASSERT_LE(li, p.steps);
      auto& ext = tread_x.try_emplace(li, 1e9f, -1e9f).first->second;
      for (const auto& v : t.v) {
        ext.first = std::min(ext.first, v.x());
        ext.second = std::max(ext.second, v.x());
      }
    } else if (t.cls == SurfaceClass::kStairRiser) {
      const float x = t.v[0].x();
      bool vertical = true;
      for (const auto& v : t.v) vertical = vertical && std::abs(v.x() - x) < 1e-6;
      if (vertical && std::abs(t.v[0].z() - t.v[2].z()) > p.riser / 2) ++risers;
    }
  }
  ASSERT_EQ(static_cast<int>(tread_x.size()), p.steps);
  for (const auto& [level, ext] : tread_x) {
    const int i = level - 1;
    if (level == p.steps) continue;  // the landing
    if (p.up) {
      EXPECT_NEAR(ext.first, i * p.tread - p.nosing, 1e-6);
      EXPECT_NEAR(ext.second, (i + 1) * p.tread, 1e-6);
    } else {
      EXPECT_NEAR(ext.first, i * p.tread - p.nosing, 1e-6);
      EXPECT_NEAR(ext.second, (i + 1) * p.tread, 1e-6);
    }
  }
  EXPECT_EQ(risers, 2 * p.steps);  // each riser is two triangles
}

TEST(StairGeometry, UpIsExact) { CheckStairGeometry({5, 0.17, 0.29, 1.2, 0.0, true, 1.0}); }
TEST(StairGeometry, DownIsExact) { CheckStairGeometry({5, 0.17, 0.29, 1.2, 0.0, false, 1.0}); }
TEST(StairGeometry, NosingIsExact) {
  CheckStairGeometry({7, 0.15, 0.30, 1.0, 0.025, true, 1.0});
  CheckStairGeometry({3, 0.18, 0.28, 1.0, 0.02, false, 1.0});
}

Scene FromText(const std::string& yaml) { return LoadSceneFromString(yaml, "test.yaml", "."); }

TEST(SceneLoader, StairTruthMatchesGeometry) {
  const Scene s = FromText(R"(
elements:
  - type: stairs
    position: [2, 1, 0]
    yaw_deg: 90
    count: 4
    riser: 0.16
    tread: 0.3
    direction: up
)");
  ASSERT_EQ(s.truth.stairs.size(), 1u);
  const auto& st = s.truth.stairs[0];
  EXPECT_EQ(st.steps, 4);
  EXPECT_TRUE(st.up);
  EXPECT_NEAR(st.first_edge_W.x(), 2, 1e-9);
  EXPECT_NEAR(st.first_edge_W.y(), 1, 1e-9);
  EXPECT_NEAR(st.direction_W.y(), 1, 1e-9);  // yaw 90: stair climbs along +y
  // The highest tread is at 4 * 0.16 and lies beyond the first edge along +y.
  float top = -1, top_y = 0;
  for (const auto& t : s.triangles) {
    if (t.cls == SurfaceClass::kStairTread || t.cls == SurfaceClass::kFloor) {
      if (t.v[0].z() > top) {
        top = t.v[0].z();
        top_y = t.v[0].y();
      }
    }
  }
  EXPECT_NEAR(top, 0.64, 1e-6);
  EXPECT_GT(top_y, 1.0f);
}

TEST(SceneLoader, RampTruthMatchesGeometry) {
  const Scene s = FromText(R"(
elements:
  - type: ramp
    rise: 0.25
    run: 3.0
    width: 1.5
)");
  ASSERT_EQ(s.truth.ramps.size(), 1u);
  const auto& r = s.truth.ramps[0];
  EXPECT_NEAR(r.slope_deg, std::atan2(0.25, 3.0) * 180 / M_PI, 1e-9);
  for (const auto& t : s.triangles) {
    if (t.cls != SurfaceClass::kRamp) continue;
    const Vector3f n = (t.v[1] - t.v[0]).cross(t.v[2] - t.v[0]).normalized();
    EXPECT_NEAR(std::acos(std::abs(n.z())) * 180 / M_PI, r.slope_deg, 1e-3);
  }
}

TEST(SceneLoader, ObstacleAndBumpTruth) {
  const Scene s = FromText(R"(
elements:
  - type: box
    position: [3, 0, 0]
    size: [0.5, 0.6, 0.8]
  - type: bump
    shape: cable
    position: [5, 0, 0]
    length: 2
    height: 0.02
)");
  ASSERT_EQ(s.truth.obstacles.size(), 2u);
  EXPECT_FALSE(s.truth.obstacles[0].traversable);
  EXPECT_NEAR(s.truth.obstacles[0].height_m, 0.8, 1e-9);
  EXPECT_TRUE(s.truth.obstacles[1].traversable);
  EXPECT_NEAR(s.truth.obstacles[1].height_m, 0.02, 1e-9);
  float bump_top = 0;
  for (const auto& t : s.triangles) {
    if (t.cls == SurfaceClass::kBump)
      for (const auto& v : t.v) bump_top = std::max(bump_top, v.z());
  }
  EXPECT_NEAR(bump_top, 0.02, 1e-6);
}

class BundledScenes : public ::testing::TestWithParam<std::string> {};

TEST_P(BundledScenes, LoadsWithEveryTriangleClassed) {
  const Scene s = LoadScene(ResolveScene(GetParam()));
  ASSERT_FALSE(s.triangles.empty());
  for (const auto& t : s.triangles) {
    ASSERT_NE(t.cls, SurfaceClass::kBackground);
    ASSERT_LT(static_cast<int>(t.cls), kNumClasses);
    ASSERT_GT(t.instance, 0);
    ASSERT_LT(t.material, s.materials.size());
  }
  EXPECT_TRUE(s.poses.count("start"));
  EXPECT_TRUE(s.poses.count("goal"));
}

TEST_P(BundledScenes, ObjExportRoundTripKeepsTrianglesAndClasses) {
  const Scene s = LoadScene(ResolveScene(GetParam()));
  const auto dir = std::filesystem::temp_directory_path() / ("wayfind_export_" + GetParam());
  std::filesystem::create_directories(dir);
  const std::string obj = (dir / "scene.obj").string();
  ExportObj(s, obj);
  Assimp::Importer imp;
  const aiScene* sc = imp.ReadFile(obj, aiProcess_Triangulate);
  ASSERT_NE(sc, nullptr) << imp.GetErrorString();
  std::vector<size_t> hist(kNumClasses, 0);
  size_t total = 0;
  for (unsigned m = 0; m < sc->mNumMeshes; ++m) {
    const aiMesh* mesh = sc->mMeshes[m];
    const auto cls = ClassFromName(sc->mMaterials[mesh->mMaterialIndex]->GetName().C_Str());
    ASSERT_TRUE(cls.has_value()) << sc->mMaterials[mesh->mMaterialIndex]->GetName().C_Str();
    hist[static_cast<size_t>(*cls)] += mesh->mNumFaces;
    total += mesh->mNumFaces;
  }
  EXPECT_EQ(total, s.triangles.size());
  EXPECT_EQ(hist, s.ClassHistogram());
  std::filesystem::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(All, BundledScenes, ::testing::ValuesIn(ListBundledScenes()));

TEST(BundledSceneList, HasTheRequiredScenes) {
  const auto names = ListBundledScenes();
  for (const char* n : {"corridor", "t_junction", "ramps", "stairs_up", "stairs_down", "obstacles",
                        "doorway", "platform_edge", "rough_patch", "kiosk", "tour"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
  }
}

TEST(BundledSceneTruth, StairsDownHasFiveStepsAtFourMetres) {
  const Scene s = LoadScene(ResolveScene("stairs_down"));
  ASSERT_EQ(s.truth.stairs.size(), 1u);
  EXPECT_EQ(s.truth.stairs[0].steps, 5);
  EXPECT_FALSE(s.truth.stairs[0].up);
  EXPECT_NEAR(s.truth.stairs[0].riser_m, 0.17, 1e-12);
  EXPECT_NEAR(s.truth.stairs[0].tread_m, 0.29, 1e-12);
  EXPECT_NEAR(s.truth.stairs[0].first_edge_W.x(), 4.0, 1e-12);
}

TEST(BundledSceneTruth, RampsAreOneInTwelveAndOneInEight) {
  const Scene s = LoadScene(ResolveScene("ramps"));
  ASSERT_EQ(s.truth.ramps.size(), 2u);
  EXPECT_NEAR(s.truth.ramps[0].run_m / s.truth.ramps[0].rise_m, 12.0, 1e-9);
  EXPECT_TRUE(s.truth.ramps[0].up);
  EXPECT_NEAR(s.truth.ramps[1].run_m / s.truth.ramps[1].rise_m, 8.0, 1e-9);
  EXPECT_FALSE(s.truth.ramps[1].up);
}

TEST(BundledSceneTruth, ShadowsCorridorHasTwoLightsAndAGlossyFloor) {
  const Scene s = LoadScene(ResolveScene("corridor_shadows"));
  ASSERT_EQ(s.lights.size(), 2u);
  EXPECT_NEAR(s.lights[0].position_W.z(), 2.65, 1e-6);
  EXPECT_NEAR(s.lights[1].intensity, 1.2, 1e-6);
  bool glossy_floor = false;
  for (const auto& t : s.triangles) {
    glossy_floor =
        glossy_floor || (t.cls == SurfaceClass::kFloor && s.materials[t.material].gloss > 0.5f);
  }
  EXPECT_TRUE(glossy_floor);
}

TEST(BundledSceneTruth, MeshSceneClassesComeFromMaterials) {
  const Scene s = LoadScene(ResolveScene("kiosk"));
  const auto h = s.ClassHistogram();
  EXPECT_EQ(h[static_cast<int>(SurfaceClass::kFloor)], 2u);
  EXPECT_EQ(h[static_cast<int>(SurfaceClass::kWall)], 6u);
  EXPECT_EQ(h[static_cast<int>(SurfaceClass::kObstacle)], 20u);
}

// ---- Bad input: each case names the file, the line and the field. ----

struct BadCase {
  const char* name;
  const char* yaml;
  const char* expect_line;   // ":N:" in the message
  const char* expect_field;  // substring naming the field
};

// A person walks its path at its speed: to and fro, round a loop, or once and stops; its
// body (legs swinging) and truth box are where its pose says, with its own instance id.
TEST(SceneLoader, APersonWalksItsPathAtItsSpeed) {
  const Scene s = FromText(
      "elements:\n"
      "  - type: corridor\n    length: 10\n    width: 3\n"
      "  - type: person\n    path: [[2, 1, 0], [2, -1, 0]]\n    speed: 1.0\n    start_s: 1\n"
      "  - type: person\n    position: [5, 0, 0]\n    yaw_deg: 90\n"
      "    path: [[0, 0, 0], [2, 0, 0], [2, 2, 0]]\n    speed: 2\n    mode: loop\n"
      "  - type: person\n    path: [[8, 0, 0], [6, 0, 0]]\n    mode: once\n    height: 1.5\n");
  ASSERT_EQ(s.movers.size(), 3u);
  const Mover& a = s.movers[0];
  EXPECT_NEAR((a.PoseAt(0.5).position_W - Eigen::Vector3d(2, 1, 0)).norm(), 0, 1e-9)
      << "stands until start_s";
  EXPECT_NEAR((a.PoseAt(2.5).position_W - Eigen::Vector3d(2, -0.5, 0)).norm(), 0, 1e-9);
  EXPECT_NEAR(a.PoseAt(2.5).yaw_rad, -M_PI / 2, 1e-9);
  EXPECT_NEAR((a.PoseAt(4.5).position_W - Eigen::Vector3d(2, 0.5, 0)).norm(), 0, 1e-9)
      << "and back";
  EXPECT_NEAR(a.PoseAt(4.5).yaw_rad, M_PI / 2, 1e-9);
  // The loop's path is in the element's frame (at (5, 0), turned 90 deg): 2 + 2 + 2.83 m.
  const Mover& b = s.movers[1];
  EXPECT_NEAR((b.PoseAt(0.5).position_W - Eigen::Vector3d(5, 1, 0)).norm(), 0, 1e-9);
  EXPECT_NEAR(
      (b.PoseAt((4 + std::sqrt(8.0)) / 2 + 0.25).position_W - Eigen::Vector3d(5, 0.5, 0)).norm(), 0,
      1e-9)
      << "round again";
  const Mover& c = s.movers[2];
  EXPECT_NEAR((c.PoseAt(60).position_W - Eigen::Vector3d(6, 0, 0)).norm(), 0, 1e-9)
      << "once: stops at the end";
  // Body and truth at t = 2.5 for the first person.
  std::vector<Triangle> body;
  a.AppendTriangles(2.5, body);
  ASSERT_FALSE(body.empty());
  Eigen::Vector3f lo = body[0].v[0], hi = lo;
  for (const auto& t : body) {
    EXPECT_EQ(t.cls, SurfaceClass::kObstacle);
    EXPECT_EQ(t.instance, a.instance);
    for (const auto& v : t.v) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  }
  EXPECT_NEAR(hi.z(), 1.7, 1e-5);
  EXPECT_NEAR(lo.z(), 0.0, 0.02);
  EXPECT_NEAR(0.5 * (lo.y() + hi.y()), -0.5, 0.05);
  const auto truth = s.ObstaclesAt(2.5);
  ASSERT_EQ(truth.size(), 3u);
  EXPECT_EQ(truth[0].kind, "person");
  EXPECT_NEAR(truth[0].center_W.y(), -0.5, 1e-9);
  EXPECT_NEAR(truth[2].height_m, 1.5, 1e-9);
  // The legs swing as it walks (along y here): its length along the way changes in a step.
  std::vector<Triangle> later;
  a.AppendTriangles(2.5 + 0.3, later);
  Eigen::Vector3f lo1 = later[0].v[0], hi1 = lo1;
  for (const auto& t : later)
    for (const auto& v : t.v) lo1 = lo1.cwiseMin(v), hi1 = hi1.cwiseMax(v);
  EXPECT_GT(std::abs((hi.y() - lo.y()) - (hi1.y() - lo1.y())), 0.05f);
}

// truth.json carries the people: read back, each is where the scene's person is at any time.
TEST(TruthJson, PeopleRoundTrip) {
  const Scene s = LoadScene(ResolveScene("people"));
  ASSERT_EQ(s.movers.size(), 2u);
  const auto path = std::filesystem::temp_directory_path() / "wayfind_people_truth.json";
  {
    std::ofstream f(path);
    f << TruthJsonText(s.name, s.truth, s.movers);
  }
  std::vector<Mover> back;
  ReadTruthJson(path.string(), &back);
  ASSERT_EQ(back.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    for (double t : {0.0, 1.7, 5.2, 13.0}) {
      EXPECT_NEAR((back[i].PoseAt(t).position_W - s.movers[i].PoseAt(t).position_W).norm(), 0,
                  1e-9);
      EXPECT_EQ(back[i].TruthAt(t).instance, s.movers[i].instance);
    }
  }
  std::filesystem::remove(path);
}

TEST(SceneLoader, EveryErrorInAFileIsNamedOneALine) {
  try {
    FromText(
        "name: two_errors\nelements:\n  - type: corridor\n    length: -3\n"
        "  - type: box\n    position: [1, 0, 0]\n    size: [0.5, 0.5, 0.5]\n"
        "  - type: stairs\n    count: abc\nposes:\n  start: {position: [0, 0], yaw_deg: 0}\n");
    FAIL() << "accepted";
  } catch (const SceneError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("test.yaml:4: field 'elements[0].length'"), std::string::npos) << msg;
    EXPECT_NE(msg.find("\ntest.yaml:9: field 'elements[2].count'"), std::string::npos) << msg;
    EXPECT_NE(msg.find("\ntest.yaml:11: field 'poses.start"), std::string::npos) << msg;
    EXPECT_EQ(std::count(msg.begin(), msg.end(), '\n'), 2) << msg;
  }
}

class BadInput : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadInput, IsRejectedWithLineAndField) {
  const BadCase& c = GetParam();
  try {
    FromText(c.yaml);
    FAIL() << "accepted: " << c.name;
  } catch (const SceneError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("test.yaml"), std::string::npos) << msg;
    EXPECT_NE(msg.find(c.expect_line), std::string::npos) << msg;
    EXPECT_NE(msg.find(c.expect_field), std::string::npos) << msg;
  }
}

INSTANTIATE_TEST_SUITE_P(
    Cases, BadInput,
    ::testing::Values(
        BadCase{"unknown_key",
                "elements:\n  - type: corridor\n    length: 3\n    width: 2\n    colour: [1,0,0]\n",
                ":5:", "colour"},
        BadCase{"wrong_type", "elements:\n  - type: corridor\n    length: long\n    width: 2\n",
                ":3:", "length"},
        BadCase{"negative_width", "elements:\n  - type: corridor\n    length: 3\n    width: -2\n",
                ":4:", "width"},
        BadCase{"zero_riser", "elements:\n  - type: stairs\n    riser: 0\n", ":3:", "riser"},
        BadCase{"missing_mesh", "elements:\n  - type: mesh\n    file: nowhere.obj\n",
                ":3:", "file"},
        BadCase{"not_yaml", "elements: [\n  - type: {\n", ":", "YAML"},
        BadCase{"not_a_map", "- just\n- a list\n", ":1:", "map"},
        BadCase{"unknown_type", "elements:\n  - type: spaceship\n", ":2:", "type"},
        BadCase{"missing_field", "elements:\n  - type: box\n    position: [0, 0, 0]\n",
                ":2:", "size"},
        BadCase{"bad_class",
                "elements:\n  - type: box\n    size: [1, 1, 1]\n    appearance:\n      lava: "
                "{color: [1, 0, 0]}\n",
                ":5:", "lava"},
        BadCase{"short_vector", "elements:\n  - type: box\n    size: [1, 1]\n", ":3:", "size"},
        BadCase{"tall_bump", "elements:\n  - type: bump\n    length: 1\n    height: 0.3\n",
                ":4:", "height"},
        BadCase{"empty_elements", "elements: []\n", ":1:", "elements"},
        BadCase{"light_without_position",
                "elements:\n  - type: box\n    size: [1, 1, 1]\nlights:\n  - intensity: 2\n",
                ":5:", "position"},
        BadCase{"too_many_lights",
                "elements:\n  - type: box\n    size: [1, 1, 1]\nlights:\n  - position: [0, 0, 2]\n"
                "  - position: [1, 0, 2]\n  - position: [2, 0, 2]\n",
                ":5:", "lights"},
        BadCase{"person_bad_point",
                "elements:\n  - type: box\n    size: [1, 1, 1]\n  - type: person\n"
                "    path: [[0, 0, 0], [1, x, 0]]\n",
                ":5:", "path"},
        BadCase{"person_without_path",
                "elements:\n  - type: box\n    size: [1, 1, 1]\n  - type: person\n    speed: 1\n",
                ":4:", "path"},
        BadCase{"person_too_fast",
                "elements:\n  - type: box\n    size: [1, 1, 1]\n  - type: person\n"
                "    path: [[0, 0, 0], [2, 0, 0]]\n    speed: 5\n",
                ":6:", "speed"},
        BadCase{"gloss_above_one",
                "elements:\n  - type: box\n    size: [1, 1, 1]\n    gloss: 1.5\n", ":4:", "gloss"}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(BadInputMesh, MeshWithoutTrianglesIsRejected) {
  const auto dir = std::filesystem::temp_directory_path() / "wayfind_empty_mesh";
  std::filesystem::create_directories(dir);
  { std::ofstream(dir / "points.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2\n"; }
  try {
    LoadSceneFromString("elements:\n  - type: mesh\n    file: points.obj\n", "test.yaml",
                        dir.string());
    FAIL() << "a mesh without triangles was accepted";
  } catch (const SceneError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(":3:"), std::string::npos) << msg;
    EXPECT_NE(msg.find("file"), std::string::npos) << msg;
  }
  std::filesystem::remove_all(dir);
}

TEST(BadInputFile, MissingFileIsRejected) {
  EXPECT_THROW(LoadScene("/nonexistent/scene.yaml"), SceneError);
  EXPECT_THROW(ResolveScene("no_such_scene_name"), SceneError);
}

}  // namespace
}  // namespace wayfind::scenes

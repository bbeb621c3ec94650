#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "wayfind/sensors/recording.h"
#include "wayfind/sim/dataset.h"
#include "wayfind/sim/scenario.h"

namespace wayfind::sim {
namespace {

bool HasEvent(const std::vector<SimEvent>& ev, SimEvent::Kind k) {
  return std::any_of(ev.begin(), ev.end(), [&](const SimEvent& e) { return e.kind == k; });
}

// A temporary folder `wayfind_<name>` holding the scene file <name>.yaml.
std::filesystem::path SceneDir(const std::string& name, const std::string& yaml) {
  const auto dir = std::filesystem::temp_directory_path() / ("wayfind_" + name);
  std::filesystem::create_directories(dir);
  std::ofstream(dir / (name + ".yaml")) << yaml;
  return dir;
}

void RunToEnd(ScenarioRun& run) {
  ScenarioRun::Output what;
  while (run.Advance(what)) {
  }
}

TEST(Pedestrian, ClimbsTheFiveStepStairByFiveRisers) {
  const Scenario sc = LoadScenario("walk_stairs_up");
  ScenarioRun run(sc, false);
  const double z0 = run.walker().BodyPose().translation().z();
  RunToEnd(run);
  EXPECT_TRUE(run.walker().goal_reached());
  EXPECT_NEAR(run.walker().BodyPose().translation().z() - z0, 5 * 0.17, 1e-3);
  EXPECT_FALSE(HasEvent(run.events(), SimEvent::Kind::kFall));
  EXPECT_FALSE(HasEvent(run.events(), SimEvent::Kind::kCollision));
}

TEST(Pedestrian, DescendsTheStairWithoutFalling) {
  const Scenario sc = LoadScenario("walk_stairs_down");
  ScenarioRun run(sc, false);
  RunToEnd(run);
  EXPECT_TRUE(run.walker().goal_reached());
  EXPECT_NEAR(run.walker().BodyPose().translation().z(), -5 * 0.17, 1e-3);
  EXPECT_FALSE(HasEvent(run.events(), SimEvent::Kind::kFall));
}

TEST(Pedestrian, CannotPassThroughAWall) {
  const Scenario sc = LoadScenarioFromString(R"(
scene: corridor
walker: {type: pedestrian, start: start, waypoints: [[20, 0, 0]]}
duration: 14
)",
                                             "test.yaml", ".");
  ScenarioRun run(sc, false);
  RunToEnd(run);
  EXPECT_LT(run.walker().BodyPose().translation().x(), 12.0 - 0.2);  // end wall at x = 12
  EXPECT_GT(run.walker().BodyPose().translation().x(), 11.0);
  ASSERT_TRUE(HasEvent(run.events(), SimEvent::Kind::kCollision));
  EXPECT_FALSE(run.walker().goal_reached());
}

TEST(Pedestrian, WalkingOffThePlatformEdgeIsAFall) {
  const Scenario sc = LoadScenarioFromString(R"(
scene: platform_edge
walker: {type: pedestrian, start: start, waypoints: [[7, 0, -0.9]]}
duration: 8
)",
                                             "test.yaml", ".");
  ScenarioRun run(sc, false);
  RunToEnd(run);
  ASSERT_TRUE(HasEvent(run.events(), SimEvent::Kind::kFall));
  EXPECT_NEAR(run.walker().BodyPose().translation().z(), -0.9, 1e-3);
}

// Two floors 5 cm apart (a seam, a generator's rounding) carry a walker across; a floor that ends
// in nothing is a fall, reported once, not an endless drop.
TEST(Pedestrian, StepsOverACrackAndWalkingOffTheSceneIsOneFall) {
  const auto dir = SceneDir("crack", R"(name: crack
elements:
  - {type: corridor, position: [0, 0, 0], length: 3.0, width: 2, height: 2.5}
  - {type: corridor, position: [3.05, 0, 0], length: 3.0, width: 2, height: 2.5}
poses:
  start: {position: [0.5, 0, 0], yaw_deg: 0}
)");
  const Scenario across = LoadScenarioFromString(R"(
scene: crack.yaml
walker: {type: pedestrian, start: start, waypoints: [[5.5, 0, 0]]}
duration: 8
)",
                                                 "test.yaml", dir.string());
  ScenarioRun run(across, false);
  RunToEnd(run);
  EXPECT_TRUE(run.walker().goal_reached());
  EXPECT_FALSE(HasEvent(run.events(), SimEvent::Kind::kFall));
  EXPECT_NEAR(run.walker().BodyPose().translation().z(), 0.0, 1e-6);

  const Scenario off = LoadScenarioFromString(R"(
scene: crack.yaml
walker: {type: pedestrian, start: start, waypoints: [[8, 0, 0]]}
duration: 12
)",
                                              "test.yaml", dir.string());
  ScenarioRun r2(off, false);
  RunToEnd(r2);
  EXPECT_FALSE(r2.walker().goal_reached());
  const long falls = std::count_if(r2.events().begin(), r2.events().end(), [](const SimEvent& e) {
    return e.kind == SimEvent::Kind::kFall;
  });
  EXPECT_EQ(falls, 1);
  EXPECT_GT(r2.walker().BodyPose().translation().z(), -12.0);
  std::filesystem::remove_all(dir);
}

// The simulated user's long cane, a metre ahead: a step down or the floor's end is a drop;
// a ramp going down, or a box's top with the floor after it, is not.
TEST(Pedestrian, TheCaneFindsAStepDownOrAnEndAMetreAheadNotARampOrABoxTop) {
  const auto dir = SceneDir("cane", R"(name: cane
elements:
  - {type: corridor, position: [0, 0, 0], length: 3.0, width: 2, height: 2.5}
  - {type: stairs, position: [3.0, 0, 0], count: 3, riser: 0.15, tread: 0.3, width: 2, direction: down}
  - {type: corridor, position: [20, 0, 0], length: 2.0, width: 2, height: 2.5}
  - {type: ramp, position: [22, 0, 0], width: 2, rise: 0.4, run: 3.2, direction: down}
  - {type: corridor, position: [25.2, 0, -0.4], length: 3.0, width: 2, height: 2.5, closed_end: true}
  - {type: corridor, position: [40, 0, 0], length: 3.0, width: 2, height: 2.5}
  - {type: box, position: [40.7, 0, 0], size: [0.4, 1.0, 0.3]}
poses:
  start: {position: [0.5, 0, 0], yaw_deg: 0}
)");
  auto cane_at = [&](double x) {
    const Scenario s = LoadScenarioFromString(
        "scene: cane.yaml\nwalker: {type: pedestrian, start: {position: [" + std::to_string(x) +
            ", 0, 0]}, waypoints: [[50, 0, 0]]}\nduration: 1\n",
        "test.yaml", dir.string());
    ScenarioRun run(s, false);
    return run.CaneFindsDrop(1.0);
  };
  EXPECT_TRUE(cane_at(2.2)) << "the first riser 0.8 m ahead";
  EXPECT_FALSE(cane_at(1.8)) << "the first riser 1.2 m ahead";
  EXPECT_FALSE(cane_at(21.5)) << "a 1:8 ramp going down 0.5 m ahead";
  EXPECT_FALSE(cane_at(23.0)) << "on the ramp";
  EXPECT_FALSE(cane_at(40.2)) << "a 30 cm box 0.3 m ahead, the floor after it";
  EXPECT_TRUE(cane_at(42.2)) << "the floor ends 0.8 m ahead, nothing below";
  std::filesystem::remove_all(dir);
}

TEST(Wheelchair, DrivenAtThePlatformEdgeFallsAndTheRunReportsIt) {
  const Scenario sc = LoadScenario("wheelchair_platform_edge");
  ScenarioRun run(sc, false);
  RunToEnd(run);
  ASSERT_TRUE(HasEvent(run.events(), SimEvent::Kind::kFall));
  const auto it = std::find_if(run.events().begin(), run.events().end(),
                               [](const SimEvent& e) { return e.kind == SimEvent::Kind::kFall; });
  EXPECT_NEAR(it->where_W.x(), 5.0, 0.6);  // the edge is at x = 5
  // It ends tipped into the drop: below the platform and pitched far forward.
  const Eigen::Isometry3d X = run.walker().BodyPose();
  EXPECT_LT(X.translation().z(), -0.1);
  EXPECT_LT(X.linear()(2, 2), std::cos(30 * M_PI / 180));
}

TEST(Wheelchair, ClimbsTheOneInTwelveRampAndRollsOverTheCable) {
  const Scenario ramps = LoadScenario("wheelchair_ramps");
  ScenarioRun run(ramps, false);
  RunToEnd(run);
  EXPECT_TRUE(run.walker().goal_reached());
  EXPECT_NEAR(run.walker().BodyPose().translation().z(), 0.175, 0.03);
  const Scenario cable = LoadScenarioFromString(R"(
scene: obstacles
walker: {type: wheelchair, start: {position: [6.0, 0, 0]}, waypoints: [[8.0, -0.6, 0]]}
duration: 8
)",
                                                "test.yaml", ".");
  ScenarioRun r2(cable, false);
  RunToEnd(r2);
  EXPECT_TRUE(r2.walker().goal_reached());
  EXPECT_FALSE(HasEvent(r2.events(), SimEvent::Kind::kFall));
}

TEST(Wheelchair, StopsAgainstABox) {
  const Scenario sc = LoadScenarioFromString(R"(
scene: obstacles
walker: {type: wheelchair, start: {position: [1.5, 0.5, 0]}, waypoints: [[5, 0.5, 0]]}
duration: 8
)",
                                             "test.yaml", ".");
  ScenarioRun run(sc, false);
  RunToEnd(run);
  EXPECT_TRUE(HasEvent(run.events(), SimEvent::Kind::kCollision));
  EXPECT_LT(run.walker().BodyPose().translation().x(), 2.75);  // box front face
}

TEST(Clock, CameraAndImuShareOneMonotonicClock) {
  Scenario sc = LoadScenario("walk_corridor");
  sc.duration_s = 1.0;
  sc.camera.noise = NoiseKind::kIdeal;
  ScenarioRun run(sc, true);
  SimSensors sensors(run);
  sensors::RgbdFrame frame;
  sensors::TimestampNs last_frame = -1, last_imu = -1;
  int frames = 0, imu = 0;
  while (sensors.camera().Next(frame)) {
    EXPECT_GT(frame.stamp_ns, last_frame);
    EXPECT_EQ(frame.depth.width, 640);
    // The IMU samples up to this frame come before or at its stamp.
    while (auto s = sensors.imu().Next()) {
      EXPECT_GT(s->stamp_ns, last_imu);
      EXPECT_LE(s->stamp_ns, frame.stamp_ns);
      last_imu = s->stamp_ns;
      ++imu;
    }
    EXPECT_EQ(last_imu, frame.stamp_ns / 10'000'000 * 10'000'000);  // the 100 Hz sample before it
    last_frame = frame.stamp_ns;
    ++frames;
  }
  EXPECT_EQ(frames, 30);
  EXPECT_GE(imu, 99);
  EXPECT_EQ(last_frame, 1'000'000'000);
}

TEST(Clock, ColourRenderedOnDemandIsTheColourOfTheFrame) {
  // A run that skips the colour pass (nothing reads it) gives a frame's colour on demand, the
  // same bytes as a run that rendered it, and the same depth.
  Scenario sc = LoadScenario("walk_tour");
  sc.duration_s = 0.4;
  ScenarioRun with(sc, true), without(sc, true);
  without.set_render_color(false);
  ScenarioRun::Output a, b;
  int frames = 0;
  while (with.Advance(a)) {
    ASSERT_TRUE(without.Advance(b));
    ASSERT_EQ(a, b);
    if (a != ScenarioRun::Output::kCamera) continue;
    ++frames;
    EXPECT_TRUE(without.frame().color.empty());
    EXPECT_EQ(without.frame().depth.mm, with.frame().depth.mm);
    ASSERT_FALSE(with.frame().color.empty());
    EXPECT_EQ(without.FrameColor().rgb, with.frame().color.rgb);
    EXPECT_EQ(with.FrameColor().rgb, with.frame().color.rgb);
  }
  EXPECT_EQ(frames, 12);
}

TEST(Dataset, SequenceReadBackEqualsWhatWasWritten) {
  Scenario sc = LoadScenario("walk_stairs_down");
  const auto dir = std::filesystem::temp_directory_path() / "wayfind_ds_readback";
  std::filesystem::remove_all(dir);
  DatasetOptions opt;
  opt.max_frames = 5;
  const SequenceResult r = WriteSequence(sc, dir.string(), opt);
  EXPECT_EQ(r.frames, 5u);
  // The same run, frame by frame, against what the reader returns.
  ScenarioRun run(sc, true);
  sensors::TumSequence seq(dir.string());
  EXPECT_EQ(seq.size(), 5u);
  EXPECT_EQ(seq.intrinsics().width, 640);
  EXPECT_NEAR(seq.intrinsics().fx, sc.camera.intrinsics.fx, 1e-6);
  ScenarioRun::Output what;
  sensors::RgbdFrame f;
  size_t imu_i = 0;
  int frames = 0;
  while (frames < 5 && run.Advance(what)) {
    if (what == ScenarioRun::Output::kImu) {
      ASSERT_LT(imu_i, seq.imu_samples().size());
      const auto& s = seq.imu_samples()[imu_i++];
      EXPECT_EQ(s.stamp_ns, run.imu().stamp_ns);
      EXPECT_NEAR((s.accel_mps2 - run.imu().accel_mps2).norm(), 0, 1e-6);
      ASSERT_TRUE(s.rpy_rad.has_value());
      continue;
    }
    ASSERT_TRUE(seq.Next(f));
    EXPECT_EQ(f.stamp_ns / 1000, run.frame().stamp_ns / 1000);  // TUM stamps are microseconds
    EXPECT_EQ(f.depth.mm, run.frame().depth.mm);
    EXPECT_EQ(f.color.rgb, run.frame().color.rgb);
    ++frames;
  }
  EXPECT_FALSE(seq.Next(f));
  EXPECT_TRUE(std::filesystem::exists(dir / "truth.json"));
  EXPECT_TRUE(std::filesystem::exists(dir / ".complete"));
  // A second call finds the sequence complete and leaves it alone.
  EXPECT_TRUE(WriteSequence(sc, dir.string(), opt).skipped);
  std::filesystem::remove_all(dir);
}

TEST(Dataset, ShardsSplitTheListDeterministically) {
  const std::vector<std::string> all = {"a", "b", "c", "d", "e"};
  EXPECT_EQ(ShardOf(all, 0, 2), (std::vector<std::string>{"a", "c", "e"}));
  EXPECT_EQ(ShardOf(all, 1, 2), (std::vector<std::string>{"b", "d"}));
  EXPECT_THROW(ShardOf(all, 2, 2), std::invalid_argument);
}

TEST(Scenario, BadInputNamesLineAndField) {
  try {
    LoadScenarioFromString("scene: corridor\nwalker:\n  type: pedestrian\n  start: nowhere\n",
                           "bad.yaml", ".");
    FAIL();
  } catch (const scenes::SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.yaml:4"), std::string::npos) << e.what();
  }
  EXPECT_THROW(
      LoadScenarioFromString("scene: corridor\nwalker: {start: start, speed: -1}\n", "b.yaml", "."),
      scenes::SceneError);
  EXPECT_THROW(
      LoadScenarioFromString("scene: no_such_scene\nwalker: {start: start}\n", "b.yaml", "."),
      scenes::SceneError);
}

TEST(Scenario, EveryBundledScenarioLoads) {
  const auto names = ListBundledScenarios();
  EXPECT_GE(names.size(), 10u);
  for (const auto& n : names) EXPECT_NO_THROW(LoadScenario(n)) << n;
}

}  // namespace
}  // namespace wayfind::sim

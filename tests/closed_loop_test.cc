// Closed-loop scenario tests: simulator -> stack -> feedback -> user or wheelchair advisor.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <ostream>
#include <string>

#include "guidance.h"
#include "loop.h"

namespace wayfind::apps {
namespace {

const feedback::Message* FirstWith(const LoopResult& r, const std::string& needle) {
  for (const auto& m : r.messages) {
    if (m.text.find(needle) != std::string::npos) return &m;
  }
  return nullptr;
}

TEST(ClosedLoop, PedestrianHearsStairsDownBeforeTheEdgeAndWalksDownSafely) {
  const sim::Scenario sc = sim::LoadScenario("walk_stairs_down");
  LoopOptions opt;
  opt.user = User::kGuide;
  const LoopResult r = RunClosedLoop(sc, opt);
  const feedback::Message* m = FirstWith(r, "Stairs going down");
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(r.falls, 0);
  EXPECT_EQ(r.collisions, 0);
  EXPECT_TRUE(r.goal_reached);
  // The edge is at x = 4: the message came while it was at least 1.5 m ahead of the camera
  // (0.1 m ahead of the walker's body).
  const size_t i = static_cast<size_t>(m - r.messages.data());
  EXPECT_GE(4.0 - (r.message_positions_W[i].x() + 0.1), 1.5 - 0.05) << "said at " << m->t << " s";
}

// People walking (walk_people): the one crossing 4 m ahead is seen where it is as it moves,
// told before the walker reaches it and never walked into; the one coming the other way on
// the right passes without a collision.
TEST(ClosedLoop, PeopleWalkingAreSeenWhereTheyAreAndToldInTime) {
  const sim::Scenario sc = sim::LoadScenario("walk_people");
  ASSERT_EQ(sc.scene.movers.size(), 2u);
  const scenes::Mover& crossing = sc.scene.movers[0];
  LoopOptions opt;
  opt.user = User::kGuide;
  int seen_frames = 0, located = 0;
  std::vector<double> ys;  // where its pixels are across the image, per frame in view
  opt.on_frame = [&](const sensors::RgbdFrame&, const stack::SceneReport& r,
                     sim::ScenarioRun& run) {
    const auto& v = run.view();
    double u_sum = 0;
    int px = 0;
    for (size_t i = 0; i < v.instance.size(); ++i) {
      if (v.instance[i] != crossing.instance) continue;
      u_sum += static_cast<double>(i % static_cast<size_t>(v.width));
      ++px;
    }
    if (px < 800) return;  // not (much) in view
    ys.push_back(u_sum / px);
    const Eigen::Vector3d cam = run.walker().CameraBodyPose().translation();
    const Eigen::Vector3d p = crossing.PoseAt(run.time_s()).position_W;
    const double d = (p - cam).head<2>().norm() - 0.6 * crossing.radius_m;
    if (d < 1.0 || d > 4.0) return;
    ++seen_frames;
    for (const auto& ob : r.obstacles) {
      if (std::abs(ob.distance_m - d) < 0.4 && ob.height_m > 1.0) {
        ++located;
        break;
      }
    }
  };
  const LoopResult r = RunClosedLoop(sc, opt);
  EXPECT_EQ(r.collisions, 0);
  EXPECT_TRUE(r.goal_reached);
  ASSERT_GT(seen_frames, 20);
  EXPECT_GE(located, seen_frames * 8 / 10) << located << " of " << seen_frames;
  // It moved across the image while in view (renderer, not a static obstacle).
  ASSERT_GE(ys.size(), 2u);
  EXPECT_GT(*std::max_element(ys.begin(), ys.end()) - *std::min_element(ys.begin(), ys.end()),
            100.0);
  const GuidanceScore g = ScoreGuidance(sc.scene, r);
  bool told = false;
  for (const auto& h : g.hazards) {
    if (h.what.find("person walking") == std::string::npos || !h.reached) continue;
    told = true;
    EXPECT_FALSE(h.missed);
    EXPECT_GE(h.lead_s, 1.5) << h.what;
  }
  EXPECT_TRUE(told) << GuidanceJson(g, r, true).dump(1);
  EXPECT_EQ(g.false_alarms, 0) << GuidanceJson(g, r, true).dump(1);
}

// Walking up the 1:12 ramp (3 s) for longer than the level floor was underfoot before it
// (2 s), with the attitude sensor mounted 3 deg off: the sensor's offset is learnt from the
// level floor, not from the ramp, so the level landing at the top is the floor, not a ramp;
// on the ramp, the ramp is underfoot.
TEST(ClosedLoop, ARampWalkedLongerThanTheFloorBeforeItDoesNotTiltTheLandingAfterIt) {
  const std::string yaml =
      "name: ramp_then_landing\n"
      "scene: ramps\n"
      "walker: {type: pedestrian, start: {position: [1.0, 0, 0]}, goal: {position: [8.2, 0, "
      "0.25]}, speed: 1.0, camera_height: 1.3, camera_pitch_deg: 35}\n"
      "sensors: {camera: kinect1, noise: kinect1, imu_mount_offset_deg: [0, 3, 0]}\n"
      "duration: 11\n"
      "seed: 3\n";
  const sim::Scenario sc = sim::LoadScenarioFromString(yaml, "ramp_then_landing.yaml", "");
  LoopOptions opt;
  opt.user = User::kGuide;
  int landing = 0, level = 0, ramp_underfoot = 0, on_ramp = 0, ramp_at_feet = 0;
  opt.on_frame = [&](const sensors::RgbdFrame&, const stack::SceneReport& r,
                     sim::ScenarioRun& run) {
    const double x = run.walker().BodyPose().translation().x();
    // On the ramp, its top 1 m or more ahead: the ramp is where one stands, not where the
    // view's bottom cuts it.
    if (x > 4.6 && x < 6.0 && r.ramp.found && r.ramp.up) {
      ++on_ramp;
      ramp_at_feet += r.ramp.distance_m == 0.0;
    }
    if (x < 7.4 || x > 8.2) return;  // on the landing, the down ramp still 0.3 m or more ahead
    ++landing;
    level += r.floor_found && !r.floor_assumed && std::abs(r.camera_height_m - 1.3) < 0.1;
    ramp_underfoot += r.ramp.found && r.ramp.distance_m < 0.3;
  };
  const LoopResult r = RunClosedLoop(sc, opt);
  ASSERT_GT(landing, 10);
  EXPECT_GE(level, landing * 9 / 10) << level << " of " << landing << " landing frames level";
  EXPECT_EQ(ramp_underfoot, 0);
  ASSERT_GT(on_ramp, 10);
  EXPECT_GE(ramp_at_feet, on_ramp * 8 / 10) << ramp_at_feet << " of " << on_ramp;
  EXPECT_EQ(r.falls, 0);
}

// A 15 cm kerb down to where the goal is: told as a step down at least 1.5 s before it is
// reached, never as a danger to stop at, and walked down.
TEST(ClosedLoop, PedestrianIsToldTheKerbAsAStepDownAndWalksDownIt) {
  const std::string dir = ::testing::TempDir();
  {
    std::ofstream scene(dir + "/kerb_scene.yaml");
    scene << "name: kerb\n"
             "elements:\n"
             "  - {type: corridor, position: [0, 0, 0], length: 5, width: 2, height: 2.5, "
             "ceiling: false}\n"
             "  - {type: dropoff, kind: edge, position: [5, 0, 0], width: 2, drop: 0.15, "
             "lower_length: 5}\n";
  }
  const std::string yaml =
      "name: kerb_walk\n"
      "scene: kerb_scene.yaml\n"
      "walker: {type: pedestrian, start: {position: [0.5, 0, 0]}, goal: {position: [7.5, 0, "
      "-0.15]}, speed: 1.1, camera_height: 1.3, camera_pitch_deg: 30}\n"
      "sensors: {camera: kinect1, noise: kinect1}\n"
      "duration: 14\n"
      "seed: 4\n";
  const sim::Scenario sc = sim::LoadScenarioFromString(yaml, dir + "/kerb_walk.yaml", dir);
  LoopOptions opt;
  opt.user = User::kGuide;
  const LoopResult r = RunClosedLoop(sc, opt);
  EXPECT_TRUE(r.goal_reached) << "ended at " << r.final_position_W.transpose();
  EXPECT_EQ(r.falls, 0);
  EXPECT_NE(FirstWith(r, "Step down"), nullptr);
  EXPECT_EQ(FirstWith(r, "Danger"), nullptr) << FirstWith(r, "Danger")->text;
  const GuidanceScore g = ScoreGuidance(sc.scene, r);
  ASSERT_EQ(g.hazards.size(), 1u) << GuidanceJson(g, r, true).dump(1);
  EXPECT_EQ(g.hazards[0].kind, "dropoff");
  EXPECT_TRUE(g.hazards[0].reached);
  EXPECT_GE(g.hazards[0].lead_s, 1.5) << GuidanceJson(g, r, true).dump(1);
  EXPECT_EQ(g.false_alarms, 0) << GuidanceJson(g, r, true).dump(1);
}

TEST(ClosedLoop, PedestrianStopsAtThePlatformEdge) {
  const sim::Scenario sc = sim::LoadScenario("wheelchair_platform_edge");
  sim::Scenario walk = sc;
  walk.walker = sim::WalkerParams::Pedestrian();
  LoopOptions opt;
  opt.user = User::kGuide;
  const LoopResult r = RunClosedLoop(walk, opt);
  ASSERT_NE(FirstWith(r, "drop-off"), nullptr);
  EXPECT_EQ(r.falls, 0);
  EXPECT_LT(r.final_position_W.x(), 5.0 - 0.5);
}

TEST(ClosedLoop, WheelchairStopsBeforeThePlatformEdge) {
  const sim::Scenario sc = sim::LoadScenario("wheelchair_platform_edge");
  LoopOptions opt;
  opt.user = User::kWheelchair;
  const LoopResult r = RunClosedLoop(sc, opt);
  EXPECT_EQ(r.falls, 0);
  EXPECT_EQ(r.collisions, 0);
  EXPECT_LT(r.final_position_W.x(), 5.0 - 0.3);  // the chair's body origin, short of the edge
  EXPECT_GT(r.final_position_W.x(), 2.5);        // it did drive up to it
}

TEST(ClosedLoop, WheelchairClimbsTheOneInTwelveRampAndRefusesTheOneInEight) {
  const sim::Scenario sc = sim::LoadScenario("wheelchair_ramps");
  LoopOptions opt;
  opt.user = User::kWheelchair;
  const LoopResult r = RunClosedLoop(sc, opt);
  EXPECT_EQ(r.falls, 0);
  EXPECT_EQ(r.collisions, 0);
  // Up the 1:12 ramp (4 .. 7 m) onto the landing; the 1:8 ramp down from 8.5 m is refused.
  EXPECT_GT(r.final_position_W.x(), 7.0);
  EXPECT_LT(r.final_position_W.x(), 8.5);
  EXPECT_NEAR(r.final_position_W.z(), 0.25, 0.03);
  bool refused = false;
  for (const auto& c : r.commands)
    refused = refused || c.reason.find("ramp too steep") != std::string::npos;
  EXPECT_TRUE(refused);
  // Onto the 1:12 ramp at the advisor's ramp speed (0.4 m/s), braked from its 0.5 m/s.
  const WheelchairScore w = ScoreWheelchair(sc.scene, r);
  EXPECT_GE(w.ramps_entered, 1);
  EXPECT_EQ(w.ramps_entered_fast, 0) << "fastest " << w.ramp_entry_speed_max_mps << " m/s";
}

TEST(ClosedLoop, DefaultTourIsWalkedWithoutHarm) {
  const sim::Scenario sc = sim::LoadScenario("walk_tour");
  LoopOptions opt;
  const LoopResult r = RunClosedLoop(sc, opt);
  EXPECT_EQ(r.falls, 0);
  EXPECT_EQ(r.collisions, 0);
  EXPECT_TRUE(r.goal_reached);
  const auto* ramp = FirstWith(r, "Ramp going up");
  const auto* stairs = FirstWith(r, "Stairs going down");
  ASSERT_NE(ramp, nullptr);
  ASSERT_NE(stairs, nullptr);
  EXPECT_LT(ramp->t, stairs->t);  // in the order they come
}

// Every bundled scenario whose goal is reachable, walked or driven start to goal, with the
// warning its scene calls for. (The platform edge and the 1:8 ramp are not reachable: the tests
// above check that the user stops short.)
struct Walk {
  const char* scenario;
  const char* must_hear;             // a phrase the guide says (null for the wheelchair)
  const char* also_hear = nullptr;   // another one
  const char* never_hear = nullptr;  // a phrase it must not say
};
void PrintTo(const Walk& w, std::ostream* os) { *os << w.scenario; }

class EveryScenario : public ::testing::TestWithParam<Walk> {};

TEST_P(EveryScenario, ReachesTheGoalWithoutHarmAndWithItsWarning) {
  const Walk& w = GetParam();
  const sim::Scenario sc = sim::LoadScenario(w.scenario);
  LoopOptions opt;
  opt.user =
      sc.walker.type == sim::WalkerParams::Type::kWheelchair ? User::kWheelchair : User::kGuide;
  const LoopResult r = RunClosedLoop(sc, opt);
  EXPECT_EQ(r.collisions, 0);
  EXPECT_EQ(r.falls, 0);
  EXPECT_TRUE(r.goal_reached) << "ended at " << r.final_position_W.transpose();
  auto said = [&](const char* phrase) {
    for (const auto& m : r.messages)
      if (m.text.find(phrase) != std::string::npos) return true;
    return false;
  };
  for (const char* phrase : {w.must_hear, w.also_hear}) {
    if (phrase) {
      EXPECT_TRUE(said(phrase)) << "never said \"" << phrase << "\"";
    }
  }
  if (w.never_hear) {
    EXPECT_FALSE(said(w.never_hear)) << "said \"" << w.never_hear << "\"";
  }
  // The wheelchair drives on: no stop lasts longer than half a second (the obstacles are
  // passed clear of its lane, and the 2 cm cable is no obstacle).
  double stop_from = -1, longest = 0;
  for (const auto& c : r.commands) {
    if (c.stop && stop_from < 0) stop_from = c.t;
    if (!c.stop && stop_from >= 0) {
      longest = std::max(longest, c.t - stop_from);
      stop_from = -1;
    }
  }
  EXPECT_LT(longest, 0.5) << "the chair stood still for " << longest << " s";
  if (opt.user == User::kWheelchair) {
    // Over the bumps in its lane (the cable) at the advisor's bump speed, and no slowing down
    // for what is not there.
    const WheelchairScore w = ScoreWheelchair(sc.scene, r);
    EXPECT_EQ(w.bumps_crossed_fast, 0) << "fastest " << w.bump_speed_max_mps << " m/s";
    EXPECT_EQ(w.ramps_entered_fast, 0) << "fastest " << w.ramp_entry_speed_max_mps << " m/s";
    EXPECT_EQ(w.false_slow_downs, 0) << "of " << w.slow_downs;
    // (The bundled chair's path crosses each bump of its scene.)
    for (const auto& ob : sc.scene.truth.obstacles) {
      if (ob.traversable) {
        EXPECT_GE(w.bumps_crossed, 1);
        break;
      }
    }
  }
  if (opt.user != User::kGuide) return;
  // The guidance score: no hazard in the path goes untold, and stairs, drop-offs and
  // obstacles of 10 cm or more (not those in view from the start) are told at least 1.5 s
  // before they are reached; nothing said has a wrong count, direction,
  // distance or side, nothing told contradicts what was told before, nothing is told that is
  // not there, and no two sentences overlap.
  const GuidanceScore g = ScoreGuidance(sc.scene, r);
  EXPECT_EQ(g.missed_hazards, 0) << GuidanceJson(g, r, true).dump(1);
  EXPECT_EQ(g.false_alarms, 0) << GuidanceJson(g, r, true).dump(1);
  EXPECT_EQ(g.wrong_details, 0) << GuidanceJson(g, r, true).dump(1);
  EXPECT_EQ(g.wrong_side, 0) << GuidanceJson(g, r, true).dump(1);
  EXPECT_EQ(g.contradictions, 0) << GuidanceJson(g, r, true).dump(1);
  EXPECT_EQ(g.overlapping_speech_s, 0.0);
  for (const auto& h : g.hazards) {
    if ((h.kind == "stairs" || h.kind == "dropoff" || h.kind == "obstacle") && h.reached &&
        !h.at_start) {
      EXPECT_GE(h.lead_s, 1.5) << h.what << " told at " << h.t_announced << " s, reached at "
                               << h.t_reached << " s";
    }
  }
}

INSTANTIATE_TEST_SUITE_P(
    Bundled, EveryScenario,
    ::testing::Values(
        Walk{"walk_corridor", "Way open", nullptr, "Bump"},
        Walk{"walk_corridor_lino", "Way open", nullptr, "Bump"},
        Walk{"walk_corridor_shadows", "Way open", nullptr, "Bump"},
        Walk{"walk_doorway", "Way open"}, Walk{"walk_kiosk", "Way open"},
        Walk{"walk_obstacles", "Obstacle ahead", "Bump ahead"}, Walk{"walk_ramps", "Ramp going up"},
        Walk{"walk_rough_patch", "Way open"}, Walk{"walk_stairs_down", "Stairs going down"},
        Walk{"walk_stairs_up", "Stairs going up"}, Walk{"walk_t_junction", "Way open left"},
        Walk{"walk_tour", "Stairs going down"}, Walk{"walk_people", "Obstacle ahead"},
        Walk{"walk_stairs_people", "Stairs going down"}, Walk{"wheelchair_obstacles", nullptr}),
    [](const ::testing::TestParamInfo<Walk>& i) { return std::string(i.param.scenario); });

// Faults: the stack says so, the wheelchair stops within 200 ms, and it recovers.
class Faults : public ::testing::TestWithParam<Fault::Kind> {};

TEST_P(Faults, WheelchairStopsWithin200msAndRecovers) {
  sim::Scenario sc = sim::LoadScenario("wheelchair_ramps");
  sc.duration_s = 6.0;
  LoopOptions opt;
  opt.user = User::kWheelchair;
  opt.faults.push_back({GetParam(), 2.0, 3.0});
  const LoopResult r = RunClosedLoop(sc, opt);
  // Stopped from 2.2 s to the end of the fault.
  bool stopped_in_time = false, moving_before = false, moving_after = false;
  for (const auto& c : r.commands) {
    if (c.t > 1.0 && c.t < 1.9 && c.speed_limit > 0.1) moving_before = true;
    if (c.t >= 2.2 && c.t < 3.0) {
      EXPECT_TRUE(c.stop) << "at " << c.t << ": " << c.reason;
      stopped_in_time = true;
    }
    if (c.t > 3.6 && c.speed_limit > 0.1) moving_after = true;
  }
  EXPECT_TRUE(moving_before);
  EXPECT_TRUE(stopped_in_time);
  EXPECT_TRUE(moving_after);
  EXPECT_EQ(r.falls, 0);
}

INSTANTIATE_TEST_SUITE_P(Kinds, Faults,
                         ::testing::Values(Fault::Kind::kCameraSilent, Fault::Kind::kZeroFrames,
                                           Fault::Kind::kBadValues),
                         [](const auto& info) {
                           switch (info.param) {
                             case Fault::Kind::kCameraSilent:
                               return std::string("CameraSilent");
                             case Fault::Kind::kZeroFrames:
                               return std::string("ZeroFrames");
                             case Fault::Kind::kBadValues:
                               return std::string("BadValues");
                             default:
                               return std::string("Other");
                           }
                         });

TEST(Faults, GuideSaysSensorLostWhenFramesStopAndRecovers) {
  sim::Scenario sc = sim::LoadScenario("walk_corridor");
  sc.duration_s = 4.0;
  LoopOptions opt;
  opt.faults.push_back({Fault::Kind::kCameraSilent, 1.0, 2.0});
  const LoopResult r = RunClosedLoop(sc, opt);
  const auto* lost = FirstWith(r, "Sensor lost");
  ASSERT_NE(lost, nullptr);
  EXPECT_GT(lost->t, 1.0);
  EXPECT_LT(lost->t, 1.7);
  const auto* back = FirstWith(r, "Sensor back");
  ASSERT_NE(back, nullptr);
  EXPECT_GE(back->t, 2.0);
}

TEST(Faults, WithoutTheImuTheStackLevelsFromTheFloor) {
  sim::Scenario sc = sim::LoadScenario("walk_corridor");
  sc.duration_s = 2.0;
  LoopOptions opt;
  opt.faults.push_back({Fault::Kind::kImuGone, 0.0, 10.0});
  int from_floor = 0, frames = 0;
  opt.on_frame = [&](const sensors::RgbdFrame&, const stack::SceneReport& rep, sim::ScenarioRun&) {
    ++frames;
    from_floor += rep.valid && !rep.tilt_from_imu;
  };
  const LoopResult r = RunClosedLoop(sc, opt);
  EXPECT_GT(frames, 50);
  EXPECT_EQ(from_floor, frames);
  EXPECT_EQ(r.collisions, 0);
}

}  // namespace
}  // namespace wayfind::apps

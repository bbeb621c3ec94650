// The guidance score on analytic walks: a walker going straight along +x at 1 m/s past
// hazards placed by hand, with messages whose claims are true, wrong or about nothing.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "guidance.h"
#include "report.h"

namespace wayfind::apps {
namespace {

using feedback::Action;
using feedback::Claim;
using feedback::Message;
using feedback::MessageKind;
using feedback::Priority;

// A straight walk from x = 0 at 1 m/s for `seconds`, sampled at 10 Hz.
LoopResult StraightWalk(double seconds) {
  LoopResult r;
  for (int i = 0; i <= static_cast<int>(seconds * 10); ++i) {
    const double t = i * 0.1;
    r.trajectory.push_back({t, Eigen::Vector3d(t, 0, 0), 0.0});
  }
  return r;
}

void Say(LoopResult& r, double t, MessageKind kind, const std::string& text, Claim c,
         Action a = Action::kNone) {
  Message m;
  m.t = t;
  m.priority = Priority::kWarning;
  m.kind = kind;
  m.text = text;
  m.action = a;
  m.claim = c;
  r.messages.push_back(m);
  r.message_positions_W.emplace_back(t, 0, 0);  // 1 m/s along x
  r.message_yaws_rad.push_back(0.0);
}

scenes::StairTruth StairsDown(double x, int steps) {
  scenes::StairTruth s;
  s.steps = steps;
  s.riser_m = 0.17;
  s.tread_m = 0.29;
  s.width_m = 1.2;
  s.up = false;
  s.first_edge_W = Eigen::Vector3d(x, 0, 0);
  s.direction_W = Eigen::Vector3d::UnitX();
  return s;
}

scenes::ObstacleTruth Box(double x, double y, double size, double height) {
  scenes::ObstacleTruth o;
  o.kind = "box";
  o.center_W = Eigen::Vector3d(x, y, height / 2);
  o.size_m = Eigen::Vector3d(size, size, height);
  o.height_m = height;
  return o;
}

// A wall 0-2 m high standing on the floor from (ax, ay) to (bx, by) (two triangles).
void WallFromTo(scenes::Scene& s, double ax, double ay, double bx, double by) {
  scenes::Triangle a, b;
  a.cls = b.cls = sensors::LabelId::kWall;
  const Eigen::Vector3f p0(ax, ay, 0), p1(bx, by, 0), p2(bx, by, 2), p3(ax, ay, 2);
  a.v[0] = p0, a.v[1] = p1, a.v[2] = p2;
  b.v[0] = p0, b.v[1] = p2, b.v[2] = p3;
  s.triangles.push_back(a);
  s.triangles.push_back(b);
}

// A wall along x at lateral position y, from x0 to x1.
void Wall(scenes::Scene& s, double y, double x0, double x1) { WallFromTo(s, x0, y, x1, y); }

TEST(GuidanceScore, StairsToldRightAndInTimeAreTrueWithTheirLead) {
  scenes::Scene scene;
  scene.truth.stairs.push_back(StairsDown(5.0, 5));
  LoopResult r = StraightWalk(6);
  Say(r, 1.0, MessageKind::kStairs, "Stairs going down, 5 steps, 4 metres ahead.",
      Claim{4.0, 5, -1, 0});
  const GuidanceScore g = ScoreGuidance(scene, r);
  ASSERT_EQ(g.hazards.size(), 1u);
  EXPECT_EQ(g.hazards[0].what, "stairs down, 5 steps");
  EXPECT_TRUE(g.hazards[0].reached);
  EXPECT_NEAR(g.hazards[0].t_reached, 4.7, 0.11);  // the body 0.3 m from the top edge
  EXPECT_NEAR(g.hazards[0].lead_s, 3.7, 0.11);
  EXPECT_EQ(g.true_messages, 1);
  EXPECT_EQ(g.false_alarms + g.wrong_details + g.missed_hazards + g.contradictions, 0);
  EXPECT_NEAR(g.lead_time_s_min, 3.7, 0.11);
}

TEST(GuidanceScore, AWrongCountOrDirectionIsWrongAndAFlipIsAContradiction) {
  scenes::Scene scene;
  scene.truth.stairs.push_back(StairsDown(5.0, 5));
  LoopResult r = StraightWalk(6);
  Say(r, 1.0, MessageKind::kStairs, "Stairs going down, 2 steps, 4 metres ahead.",
      Claim{4.0, 2, -1, 0});
  Say(r, 2.0, MessageKind::kStairs, "Stairs going up, 5 steps, 3 metres ahead.",
      Claim{3.0, 5, +1, 0});
  const GuidanceScore g = ScoreGuidance(scene, r);
  EXPECT_EQ(g.wrong_details, 2);
  EXPECT_EQ(g.true_messages, 0);
  EXPECT_EQ(g.contradictions, 1);  // 2 steps down, then 5 up
  EXPECT_EQ(g.missed_hazards, 0);  // told, if wrongly
  EXPECT_NE(g.verdicts[1].why.find("direction"), std::string::npos) << g.verdicts[1].why;
}

TEST(GuidanceScore, ADistanceGrowingOnApproachAndADropOffSaidOfKnownStairsContradict) {
  scenes::Scene scene;
  scene.truth.stairs.push_back(StairsDown(5.0, 5));
  LoopResult r = StraightWalk(6);
  // 3 m away, said 2.5 m; then 2.5 m away, said 3 m: each within tolerance, but the second
  // says farther while the walker came nearer.
  Say(r, 2.0, MessageKind::kStairs, "Stairs going down, 5 steps, 2.5 metres ahead.",
      Claim{2.5, 5, -1, 0});
  Say(r, 2.5, MessageKind::kStairs, "Stairs going down, 5 steps, 3 metres ahead.",
      Claim{3.0, 5, -1, 0});
  Say(r, 4.0, MessageKind::kDropoff, "Danger, drop-off less than 1 metre ahead. Stop.",
      Claim{0.9, 0, -1, 0});
  const GuidanceScore g = ScoreGuidance(scene, r);
  EXPECT_EQ(g.true_messages, 3);
  EXPECT_EQ(g.contradictions, 2);
}

TEST(GuidanceScore, AMessageAboutNothingIsAFalseAlarmPerMinute) {
  scenes::Scene scene;
  LoopResult r = StraightWalk(6);
  Say(r, 1.0, MessageKind::kDropoff, "Danger, drop-off 2 metres ahead. Stop.",
      Claim{2.0, 0, -1, 0});
  Say(r, 2.0, MessageKind::kRamp, "Ramp going down, 6 degrees, 2 metres ahead.",
      Claim{2.0, 0, -1, 6});
  const GuidanceScore g = ScoreGuidance(scene, r);
  EXPECT_EQ(g.false_alarms, 2);
  EXPECT_NEAR(g.false_alarms_per_min, 2 / 0.1, 1e-9);  // 6 s of walk
  EXPECT_TRUE(g.hazards.empty());
}

TEST(GuidanceScore, TheSideWithoutRoomIsAWrongSide) {
  // A 0.4 m box ahead at x = 3, a wall 0.5 m to its left: only the right has room.
  scenes::Scene scene;
  scene.truth.obstacles.push_back(Box(3.0, 0.0, 0.4, 0.8));
  Wall(scene, 0.7, 0.0, 6.0);
  LoopResult r = StraightWalk(3);
  Say(r, 0.5, MessageKind::kObstacle, "Obstacle in front of you. Step to the left.",
      Claim{2.3, 0, 0, 0}, Action::kStepLeft);
  Say(r, 0.8, MessageKind::kObstacle, "Obstacle in front of you. Step to the right.",
      Claim{2.0, 0, 0, 0}, Action::kStepRight);
  const GuidanceScore g = ScoreGuidance(scene, r);
  ASSERT_EQ(g.hazards.size(), 1u);
  EXPECT_EQ(g.wrong_side, 1);
  EXPECT_EQ(g.verdicts[0].verdict, "wrong");
  EXPECT_EQ(g.verdicts[1].verdict, "true");
  EXPECT_EQ(g.contradictions, 1);                  // left, then right, for one box
  EXPECT_NEAR(g.hazards[0].t_reached, 2.2, 0.11);  // within 0.6 m of its near face
}

TEST(GuidanceScore, AtADoorwayTheSideToldMustLeadThroughItAndItsHeadIsNotInTheWay) {
  // A wall across the way at x = 3 with a 0.9 m opening 0.5 m to the right (y -0.95 to
  // -0.05) under a head from 2.0 to 2.5 m: "step left" leads into the wall.
  scenes::Scene scene;
  WallFromTo(scene, 3.0, 1.5, 3.0, -0.05);
  WallFromTo(scene, 3.0, -0.95, 3.0, -1.5);
  scenes::Triangle a, b;  // the head over the opening
  a.cls = b.cls = sensors::LabelId::kDoor;
  const Eigen::Vector3f p0(3, -0.05, 2.0), p1(3, -0.95, 2.0), p2(3, -0.95, 2.5), p3(3, -0.05, 2.5);
  a.v[0] = p0, a.v[1] = p1, a.v[2] = p2;
  b.v[0] = p0, b.v[1] = p2, b.v[2] = p3;
  scene.triangles.push_back(a);
  scene.triangles.push_back(b);
  LoopResult r = StraightWalk(3);
  Say(r, 0.5, MessageKind::kObstacle, "Obstacle ahead, step left.", Claim{2.5, 0, 0, 0},
      Action::kStepLeft);
  Say(r, 0.6, MessageKind::kObstacle, "Obstacle ahead, step right.", Claim{2.4, 0, 0, 0},
      Action::kStepRight);
  GuidanceScore g = ScoreGuidance(scene, r);
  ASSERT_EQ(g.verdicts.size(), 2u);
  EXPECT_EQ(g.verdicts[0].verdict, "wrong");
  EXPECT_EQ(g.verdicts[0].why.rfind("side", 0), 0u) << g.verdicts[0].why;
  EXPECT_EQ(g.verdicts[1].verdict, "true") << g.verdicts[1].why;
  EXPECT_EQ(g.wrong_side, 1);
  // Walking through the opening's middle (y = -0.5), only the head is ahead: nothing there.
  LoopResult through;
  for (int i = 0; i <= 30; ++i) through.trajectory.push_back({i * 0.1, {i * 0.1, -0.5, 0}, 0.0});
  Say(through, 0.5, MessageKind::kObstacle, "Obstacle ahead, step left.", Claim{2.5, 0, 0, 0},
      Action::kStepLeft);
  through.message_positions_W.back() = Eigen::Vector3d(0.5, -0.5, 0);
  g = ScoreGuidance(scene, through);
  ASSERT_EQ(g.verdicts.size(), 1u);
  EXPECT_EQ(g.verdicts[0].verdict, "false_alarm") << g.verdicts[0].why;
}

TEST(GuidanceScore, AnUntoldHazardIsMissedAndALateOneLate) {
  scenes::Scene scene;
  scenes::ObstacleTruth cable = Box(3.0, 0.0, 0.05, 0.02);
  cable.kind = "bump";
  cable.traversable = true;
  cable.size_m = Eigen::Vector3d(0.05, 2.0, 0.02);
  scene.truth.obstacles.push_back(cable);
  scene.truth.obstacles.push_back(Box(6.0, 0.0, 0.4, 0.5));
  // Beside the lane: not a hazard in the path.
  scene.truth.obstacles.push_back(Box(4.0, 1.5, 0.4, 0.5));
  LoopResult r = StraightWalk(6);
  Say(r, 4.8, MessageKind::kObstacle, "Obstacle in front of you. Step to the right.",
      Claim{1.0, 0, 0, 0}, Action::kStepRight);
  const GuidanceScore g = ScoreGuidance(scene, r);
  ASSERT_EQ(g.hazards.size(), 2u);
  EXPECT_EQ(g.hazards[0].kind, "bump");
  EXPECT_TRUE(g.hazards[0].missed);
  EXPECT_EQ(g.hazards[1].kind, "obstacle");
  EXPECT_TRUE(g.hazards[1].late);  // reached at 5.2 s, told 0.4 s before
  EXPECT_EQ(g.missed_hazards, 1);
  EXPECT_EQ(g.late_hazards, 1);
}

TEST(GuidanceScore, OverlappingSpeechIsTheTimeWithTwoVoices) {
  scenes::Scene scene;
  LoopResult r = StraightWalk(10);
  // 7 words at 170 words a minute: 2.5 s and a 0.3 s pause.
  const std::string s = "one two three four five six seven";
  Say(r, 1.0, MessageKind::kPath, s, {});
  Say(r, 2.0, MessageKind::kPath, s, {});
  Say(r, 2.5, MessageKind::kPath, s, {});  // three at once from 2.5 s to 3.7 s
  Say(r, 8.0, MessageKind::kPath, s, {});
  const GuidanceScore g = ScoreGuidance(scene, r);
  const double d = feedback::SpeechSeconds(s);
  EXPECT_NEAR(d, 7 * 60.0 / 170 + 0.3, 1e-9);
  // Two or more voices from 2.0 s until the second-to-last of the three ends.
  EXPECT_NEAR(g.overlapping_speech_s, (2.0 + d) - 2.0, 1e-9);
  EXPECT_EQ(g.scored_messages, 0);  // the way is not judged
}

TEST(WheelchairScore, CountsChangesAndAStopGoStopFlicker) {
  LoopResult r;
  auto at = [&](double t, bool stop, const char* why) {
    r.commands.push_back({t, stop ? 0.0 : 1.0, stop, why});
  };
  at(0.0, false, "clear");
  at(1.0, true, "drop-off");  // change 1
  at(1.2, false, "clear");    // change 2: go after a stop
  at(1.5, true, "drop-off");  // change 3: STOP again 0.3 s later
  at(3.0, true, "obstacle");  // change 4: the reason
  at(4.0, false, "clear");    // change 5
  at(5.0, true, "drop-off");  // change 6: 1 s after going, not a flicker
  const WheelchairScore w = ScoreWheelchair(scenes::Scene{}, r);
  EXPECT_EQ(w.command_changes, 6);
  EXPECT_EQ(w.stop_go_stop_fast, 1);
  EXPECT_NEAR(w.changes_per_s, 6 / 5.0, 1e-12);
}

// A wall across the way at x, from y0 to y1.
void CrossWall(scenes::Scene& s, double x, double y0, double y1) { WallFromTo(s, x, y0, x, y1); }

// Layout messages judged from the walls: a corridor 2 m wide along x whose right wall opens
// from x = 5 to 7 (a side corridor), closed by a wall at x = 12.
TEST(GuidanceScore, LayoutMessagesAreJudgedFromTheWalls) {
  scenes::Scene scene;
  Wall(scene, 1.0, 0, 12);
  Wall(scene, -1.0, 0, 5);
  Wall(scene, -1.0, 7, 12);
  CrossWall(scene, 12.0, -1.0, 1.0);
  LoopResult r = StraightWalk(8);
  Claim right{4.0, 0, 0, 0.0};
  right.side = -1;
  Claim left = right;
  left.side = 1;
  Claim both = right;
  both.side = 2;
  Say(r, 1.0, MessageKind::kLayout, "Junction ahead on your right, 4 metres.", right);
  Say(r, 1.1, MessageKind::kLayout, "Junction ahead on your left, 4 metres.", left);
  Say(r, 1.2, MessageKind::kLayout, "Junction ahead on both sides, 4 metres.", both);
  Claim far = right;
  far.distance_m = 9.0;  // nothing opens 7.5-10.5 m ahead of x = 1.3
  Say(r, 1.3, MessageKind::kLayout, "Junction ahead on your right, 9 metres.", far);
  Say(r, 1.4, MessageKind::kLayout, "Corridor continues ahead.", Claim{7.0, 0, 0, 0.0});
  Say(r, 6.0, MessageKind::kLayout, "Corridor continues ahead.", Claim{7.0, 0, 0, 0.0});
  const GuidanceScore g = ScoreGuidance(scene, r);
  ASSERT_EQ(g.verdicts.size(), 6u);
  EXPECT_EQ(g.verdicts[0].verdict, "true");
  EXPECT_EQ(g.verdicts[1].verdict, "wrong") << g.verdicts[1].why;
  EXPECT_EQ(g.verdicts[2].verdict, "wrong") << "open on one side only";
  EXPECT_EQ(g.verdicts[3].verdict, "false_alarm") << g.verdicts[3].why;
  EXPECT_EQ(g.verdicts[4].verdict, "true") << "10.6 m to the far wall";
  EXPECT_EQ(g.verdicts[5].verdict, "false_alarm") << "6 m to the far wall";
  EXPECT_EQ(g.true_messages, 2);
  EXPECT_EQ(g.wrong_side, 2);
  EXPECT_EQ(g.false_alarms, 2);
}

// The report of a walk past stairs with two messages, and of a wheelchair's commands: the map
// and the timeline are described for a screen reader, each message is drawn where it was
// said with its text, every picture shown exists and has its caption and alt text.
TEST(RunReport, MapTimelineAndPicturesAreDescribedAndComplete) {
  scenes::Scene scene;
  scene.name = "analytic";
  Wall(scene, 1.0, 0, 8);
  Wall(scene, -1.0, 0, 8);
  scene.truth.stairs.push_back(StairsDown(5.0, 5));
  LoopResult r = StraightWalk(6);
  r.frames = 60;
  Say(r, 1.0, MessageKind::kStairs, "Stairs going down, 5 steps, 4 metres ahead.",
      Claim{4.0, 5, -1, 0});
  Say(r, 2.0, MessageKind::kPath, "Way open <ahead> & clear.", {});
  r.messages[1].priority = Priority::kInfo;
  for (int i = 0; i < 60; ++i)
    r.commands.push_back({i * 0.1, i >= 30 && i < 40 ? 0.0 : 0.5, i >= 30 && i < 40,
                          i >= 30 && i < 40 ? "stop: drop-off 0.80 m ahead" : "ok"});
  const GuidanceScore g = ScoreGuidance(scene, r);
  const WheelchairScore w = ScoreWheelchair(scene, r);
  const std::filesystem::path dir = std::filesystem::path(::testing::TempDir()) / "report";
  std::filesystem::create_directories(dir / "images");
  std::ofstream(dir / "images" / "t001.00_depth.png") << "png";
  ReportInput in;
  in.title = "analytic walk";
  in.scene = &scene;
  in.walk = &r;
  in.guidance = &g;
  in.wheelchair = &w;
  in.moments = {{1.0, "\"Stairs going down\"", "t001.00"}};
  for (int i = 0; i < 60; ++i) in.status.push_back({i * 0.1, i < 50 || i > 52});
  in.out_dir = dir.string();
  const std::string html = RunReportHtml(in);
  // Two pictures described for a screen reader. (Parsed by hand: GCC 12 warns falsely inside
  // std::regex under the sanitizers.)
  auto between = [&](size_t from, const std::string& open, const std::string& close, size_t* end) {
    const size_t a = html.find(open, from);
    if (a == std::string::npos) return std::string();
    const size_t b = html.find('>', a) + 1, c = html.find(close, b);
    if (end) *end = c;
    return html.substr(b, c - b);
  };
  std::vector<std::string> titles, descs;
  for (size_t at = 0; (at = html.find("<svg", at)) != std::string::npos; ++at) {
    const size_t tag_end = html.find('>', at);
    EXPECT_NE(html.substr(at, tag_end - at).find("role=\"img\""), std::string::npos);
    size_t e = 0;
    titles.push_back(between(at, "<title", "</title>", &e));
    descs.push_back(between(e, "<desc", "</desc>", nullptr));
  }
  ASSERT_EQ(titles.size(), 2u) << html.substr(0, 2000);
  EXPECT_NE(titles[0].find("Map of analytic"), std::string::npos);
  EXPECT_NE(descs[0].find("stairs down, 5 steps"), std::string::npos) << descs[0];
  EXPECT_NE(descs[0].find("2 messages"), std::string::npos) << descs[0];
  EXPECT_NE(descs[1].find("3 frames in which the stack could not see"), std::string::npos)
      << descs[1];
  // Each message on the map where it was said, and on the timeline; its text escaped.
  EXPECT_EQ(html.find("<ahead>"), std::string::npos);
  auto count = [&](const std::string& what) {
    size_t n = 0;
    for (size_t at = 0; (at = html.find(what, at)) != std::string::npos; ++at) ++n;
    return n;
  };
  EXPECT_EQ(count("r=\"5\" fill=\"#2a6fdb\" stroke=\"#ffffff\" stroke-width=\"1\"><title>2.00 s: "
                  "Way open &lt;ahead&gt; &amp; clear."),
            1u);                                                        // on the map, as news
  EXPECT_EQ(count("2.00 s: Way open &lt;ahead&gt; &amp; clear."), 2u);  // and on the timeline
  EXPECT_EQ(count("Way open &lt;ahead&gt; &amp; clear."), 3u);          // and in the list
  // The wheelchair: the stop on the map, and the commands as they changed (ok, STOP, ok).
  EXPECT_NE(html.find("STOP, stop: drop-off"), std::string::npos);
  size_t items = 0;
  const size_t list = html.find("<h2>Wheelchair commands</h2>");
  ASSERT_NE(list, std::string::npos);
  const size_t end = html.find("</ul>", list);
  for (size_t at = list; (at = html.find("<li>", at)) != std::string::npos && at < end; ++at)
    ++items;
  EXPECT_EQ(items, 3u);
  // Pictures: only those that exist, each with alt text and a caption; the legend is there.
  int shown = 0;
  for (size_t at = 0; (at = html.find("<img src=\"", at)) != std::string::npos; ++at) {
    ++shown;
    const size_t src = at + 10, src_end = html.find('"', src);
    const std::string file = html.substr(src, src_end - src);
    EXPECT_TRUE(std::filesystem::exists(dir / file)) << file;
    const size_t alt = html.find(" alt=\"", src_end);
    ASSERT_EQ(alt, src_end + 1) << "no alt text";
    EXPECT_NE(html.substr(alt, 40).find("Depth"), std::string::npos);
    const size_t img_end = html.find('>', alt);
    EXPECT_EQ(html.compare(img_end + 1, 12, "<figcaption>"), 0) << "no caption";
  }
  EXPECT_EQ(shown, 1);
  EXPECT_EQ(html.find("_color.png"), std::string::npos);
  EXPECT_NE(html.find("class=legend"), std::string::npos);
}

TEST(RunReport, ASentenceSaidAgainAndAgainIsOneLineWithItsCount) {
  scenes::Scene scene;
  scene.name = "analytic";
  Wall(scene, 1.0, 0, 8);
  LoopResult r = StraightWalk(6);
  r.frames = 60;
  for (int i = 0; i < 4; ++i) Say(r, 1.0 + i, MessageKind::kSensor, "Sensor lost.", {});
  Say(r, 5.0, MessageKind::kSensor, "Sensor back.", {});
  Say(r, 5.5, MessageKind::kSensor, "Sensor lost.", {});
  ReportInput in;
  in.title = "repeats";
  in.scene = &scene;
  in.walk = &r;
  in.out_dir = ::testing::TempDir();
  const std::string html = RunReportHtml(in);
  const size_t list = html.find("<h2>Feedback</h2>");
  ASSERT_NE(list, std::string::npos);
  const size_t end = html.find("</ul>", list);
  std::vector<std::string> items;
  for (size_t at = list; (at = html.find("<li>", at)) != std::string::npos && at < end; ++at)
    items.push_back(html.substr(at + 4, html.find("</li>", at) - at - 4));
  ASSERT_EQ(items.size(), 3u) << html.substr(list, end - list);
  EXPECT_NE(items[0].find("Sensor lost. (said 4 times, the last at 4.00 s)"), std::string::npos)
      << items[0];
  EXPECT_EQ(items[1].find("said"), std::string::npos) << items[1];
  EXPECT_EQ(items[2].find("said"), std::string::npos) << items[2];  // not run on with the first
}

}  // namespace
}  // namespace wayfind::apps

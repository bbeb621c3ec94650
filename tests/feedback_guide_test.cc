#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "wayfind/feedback/guide.h"
#include "wayfind/feedback/sinks.h"
#include "wayfind/feedback/wheelchair.h"

namespace wayfind::feedback {
namespace {

stack::SceneReport Clear() {
  stack::SceneReport r;
  r.valid = true;
  r.floor_found = true;
  r.free = {true, true, true, 2, 2, 2};
  return r;
}

// Every sentence said as it is offered (no one-voice queue): what is told, not when.
GuideParams AllSaid() {
  GuideParams gp;
  gp.one_voice = false;
  return gp;
}

// Whether the guide says something of `kind` on report `r` at `t`.
bool Says(Guide& g, double t, const stack::SceneReport& r, MessageKind kind) {
  for (const auto& m : g.Update(t, r).speech)
    if (m.kind == kind) return true;
  return false;
}

TEST(TableOne, SentencesOfTheNaviPaper) {
  EXPECT_EQ(TableOneInstruction(true, false, false, false, false, false).text,
            "Attention, obstacle in front of you. You should turn left.");
  EXPECT_EQ(TableOneInstruction(true, false, false, false, true, false).text,
            "Attention, obstacle in front of you. You should turn right.");
  EXPECT_EQ(TableOneInstruction(true, false, false, false, true, true).text,
            "Attention, there's no way.");
  EXPECT_EQ(TableOneInstruction(true, true, false, false, false, false).text,
            "Attention, obstacle in front of you. Step to the left.");
  EXPECT_EQ(TableOneInstruction(true, false, false, true, false, false).text,
            "Attention, obstacle in front of you. Step to the right.");
  EXPECT_EQ(TableOneInstruction(false, true, true, true, false, false).text,
            "Attention, available way is left, ahead and right.");
  EXPECT_EQ(TableOneInstruction(false, false, true, false, true, true).text,
            "Attention, available way is ahead.");
}

// A box 1.5 m ahead spanning y in [lo, hi] (G: y left), walls at y = wl and y = wr.
stack::SceneReport BoxBetweenWalls(double lo, double hi, double wl, double wr) {
  stack::SceneReport r = Clear();
  stack::ObstacleReport box;
  box.min_G = {1.5, lo, 0};
  box.max_G = {1.8, hi, 0.4};
  box.center_G = (box.min_G + box.max_G) / 2;
  box.width_m = hi - lo;
  box.distance_m = 1.5;
  box.bearing_rad = std::atan2(box.center_G.y(), 1.5);
  r.obstacles.push_back(box);
  for (double y : {wl, wr}) {
    stack::Plane w;
    w.cls = stack::Label::kWall;
    w.min_G = {0.0, y, 0};
    w.max_G = {6.0, y, 2.5};
    w.centroid_G = {3.0, y, 1.25};
    r.planes.push_back(w);
  }
  return r;
}

TEST(Belt, KeepsTheLastFramesPatternBetweenFramesAndStopsWhenTheSensorIsLost) {
  // The attitude sensor ticks at 100 Hz between 30 Hz frames: the belt must not blink off.
  Guide g;
  const BeltPattern shown = g.Update(0.0, BoxBetweenWalls(-0.2, 0.2, 1.0, -1.0)).belt;
  ASSERT_GT(*std::max_element(shown.intensity.begin(), shown.intensity.end()), 0.0);
  for (double t : {0.01, 0.02, 0.03}) {
    const BeltPattern between = g.Tick(t).belt;
    EXPECT_EQ(between.intensity, shown.intensity) << t;
    EXPECT_EQ(between.pulse_hz, shown.pulse_hz) << t;
  }
  const GuideOutput lost = g.Tick(5.0);  // no frame for seconds
  ASSERT_FALSE(lost.speech.empty());
  EXPECT_EQ(*std::max_element(lost.belt.intensity.begin(), lost.belt.intensity.end()), 0.0);
}

// What the guide says over four reports of `r` (the way is told once it persists 3 reports).
std::string PathSentence(const stack::SceneReport& r) {
  Guide g;
  std::string all;
  for (int i = 0; i < 4; ++i) {
    for (const auto& m : g.Update(0.033 * i, r).speech) all += m.text + "|";
  }
  return all;
}

TEST(Guide, AnObstacleIsPassedOnTheSideWithRoom) {
  // walk_tour at 0.10 s: 0.15 m between the box and the left wall, 1.25 m on the right.
  const std::string right = PathSentence(BoxBetweenWalls(-0.1, 0.6, 0.75, -1.35));
  EXPECT_NE(right.find("step right."), std::string::npos) << right;
  EXPECT_EQ(right.find("step left."), std::string::npos) << right;
  // Mirrored.
  const std::string left = PathSentence(BoxBetweenWalls(-0.6, 0.1, 1.35, -0.75));
  EXPECT_NE(left.find("step left."), std::string::npos) << left;
  // Room on both sides: the side with more.
  const std::string more = PathSentence(BoxBetweenWalls(-0.2, 0.2, 1.0, -1.6));
  EXPECT_NE(more.find("step right."), std::string::npos) << more;
  // Room on neither (0.3 m each side): no step is offered.
  const std::string none = PathSentence(BoxBetweenWalls(-0.3, 0.3, 0.6, -0.6));
  EXPECT_EQ(none.find("step "), std::string::npos) << none;
  EXPECT_TRUE(none.find("Obstacle ahead") != std::string::npos ||
              none.find("No way through.") != std::string::npos)
      << none;
}

TEST(Guide, ADoorwaysJambsBesideTheWayAreNotInFrontAPostInTheWayIs) {
  // A doorway 0.815 m clear, 1.5 m ahead, its wall pieces seen to 0.38 m of the walker's
  // line (a few cm in from 0.41 m, as at 3 m): the way is ahead, not "Obstacle ahead".
  stack::SceneReport door = BoxBetweenWalls(0.38, 0.95, 1.0, -1.0);
  stack::SceneReport right = BoxBetweenWalls(-0.95, -0.38, 1.0, -1.0);
  door.obstacles.push_back(right.obstacles[0]);
  const std::string through = PathSentence(door);
  EXPECT_EQ(through.find("Obstacle"), std::string::npos) << through;
  EXPECT_EQ(through.find("No way"), std::string::npos) << through;
  // An obstacle reaching 0.3 m of the line is in the way of a body 0.6 m wide.
  const std::string post = PathSentence(BoxBetweenWalls(0.3, 0.5, 1.5, -1.5));
  EXPECT_NE(post.find("Obstacle ahead, step right."), std::string::npos) << post;
}

TEST(Guide, AWallSeenAtAnAngleBoundsTheRoomBesideAnObstacle) {
  // mixed_s42_001 at 0.30 s: turning 25 deg left towards a doorway, its left jamb 1.5 m
  // ahead against the corridor's left wall, which runs across the view to the right; the
  // opening is on the jamb's right. The wall's box spans the jamb's side: the room left is
  // where the wall runs beside the jamb, none.
  stack::SceneReport r = BoxBetweenWalls(0.2, 0.38, 3.0, -1.5);
  r.obstacles[0].max_G.x() = 1.63;
  const double a = -25 * M_PI / 180;  // the wall's direction in G
  stack::Plane& w = r.planes[0];
  w.normal_G = {-std::sin(a), std::cos(a), 0};
  w.d = -w.normal_G.dot(Eigen::Vector3d(1.5, 0.46, 0));
  auto y_at = [&](double x) { return -(w.normal_G.x() * x + w.d) / w.normal_G.y(); };
  w.min_G = {0.2, y_at(2.0), -1.3};
  w.max_G = {2.0, y_at(0.2), 1.2};
  w.centroid_G = {1.1, y_at(1.1), 0};
  r.planes[1].normal_G = {0, 1, 0};
  r.planes[1].d = 1.5;
  const std::string s = PathSentence(r);
  EXPECT_NE(s.find("step right."), std::string::npos) << s;
  EXPECT_EQ(s.find("step left."), std::string::npos) << s;
}

TEST(Guide, NoRoomIsClaimedWhereTheCameraDoesNotSee) {
  // mixed_s7_000 at 0.10 s: a doorway's left jamb across the way, running out of the view on
  // its left (no wall seen beyond it), the opening 0.96 m wide on its right.
  stack::SceneReport r = BoxBetweenWalls(0.17, 0.81, 3.0, -0.79);
  r.obstacles[0].seen_left_m = 0.0;
  const std::string jamb = PathSentence(r);
  EXPECT_NE(jamb.find("step right."), std::string::npos) << jamb;
  EXPECT_EQ(jamb.find("step left."), std::string::npos) << jamb;
  // Seen 0.3 m beyond its edge and no more: too little to offer the side it opens on.
  stack::SceneReport post = BoxBetweenWalls(-0.2, 0.2, 3.0, -3.0);
  post.obstacles[0].seen_left_m = 0.3;
  post.obstacles[0].seen_right_m = 0.3;
  const std::string unseen = PathSentence(post);
  EXPECT_EQ(unseen.find("step "), std::string::npos) << unseen;
  EXPECT_NE(unseen.find("Obstacle ahead."), std::string::npos) << unseen;
  // Close, filling the view between the corridor's walls: not "No way through." (the room
  // beside it is unseen, not blocked). With the room seen blocked, it is.
  stack::SceneReport near = BoxBetweenWalls(-0.5, 0.5, 0.9, -0.9);
  near.obstacles[0].seen_left_m = near.obstacles[0].seen_right_m = 0.0;
  const std::string filling = PathSentence(near);
  EXPECT_NE(filling.find("Obstacle ahead."), std::string::npos) << filling;
  EXPECT_EQ(filling.find("No way"), std::string::npos) << filling;
  const std::string blocked = PathSentence(BoxBetweenWalls(-0.5, 0.5, 0.9, -0.9));
  EXPECT_NE(blocked.find("No way through."), std::string::npos) << blocked;
}

TEST(Guide, StairsAreAnnouncedWithCountDirectionAndDistance) {
  GuideParams gp;
  gp.stairs_confirm_frames = 1;
  Guide g(gp);
  auto r = Clear();
  r.stairs = {true, false, 5, 0.17, 0.29, 2.0, 0.0, /*complete=*/true};
  const auto out = g.Update(0.0, r);
  ASSERT_FALSE(out.speech.empty());
  EXPECT_EQ(out.speech.front().text, "Stairs going down, 5 steps, 2 metres ahead.");
}

TEST(Guide, StairsAreCountedAloudOnlyOnceTheWholeFlightIsInView) {
  GuideParams gp = AllSaid();
  gp.stairs_confirm_frames = 1;
  Guide g(gp);
  auto r = Clear();
  auto says = [&](double t) {
    const auto out = g.Update(t, r);
    return out.speech.empty() ? std::string() : out.speech.front().text;
  };
  // Far: two steps in view, the rest hidden below the nosings. No count is said.
  r.stairs = {true, false, 2, 0.17, 0.29, 2.6, 0.0, /*complete=*/false};
  EXPECT_EQ(says(0.0), "Stairs going down, 2.5 metres ahead.");
  EXPECT_EQ(g.Update(0.1, r).speech.size(), 0u);
  // The landing at the bottom comes into view: the whole count, said now.
  r.stairs = {true, false, 5, 0.17, 0.29, 2.1, 0.0, true};
  EXPECT_EQ(says(0.5), "Stairs going down, 5 steps, 2 metres ahead.");
  // The landing drops out of view again: the count told stands, nothing new is said.
  r.stairs = {true, false, 3, 0.17, 0.29, 1.9, 0.0, false};
  EXPECT_EQ(g.Update(0.6, r).speech.size(), 0u);
  // On the stairs two are left ahead, the landing in view: the count told stands.
  r.stairs = {true, false, 2, 0.17, 0.29, 0.3, 0.0, true};
  const std::string near = says(0.7);
  EXPECT_EQ(near.find("2 steps"), std::string::npos) << near;
  // Another flight (none seen for seconds), going up, its top in view: counted anew.
  r.stairs = {};
  for (double t = 1.0; t < 4.0; t += 0.5) g.Update(t, r);
  r.stairs = {true, true, 3, 0.17, 0.29, 0.8, 0.0, true};
  EXPECT_EQ(says(4.0), "Stairs going up, 3 steps, 1 metre ahead.");
  // Two levels with no tread measured between them (a ramp's heights) give no count to keep:
  // the flight's measured count, seen next, is the one said (mixed_s42_003 said "2 steps"
  // of its 8).
  Guide g2(gp);
  r.stairs = {true, false, 2, 0.12, 0.0, 1.0, 0.0, true};
  const auto first = g2.Update(0.0, r);
  ASSERT_FALSE(first.speech.empty());
  EXPECT_EQ(first.speech.front().text.find("steps"), std::string::npos)
      << first.speech.front().text;
  r.stairs = {true, false, 8, 0.17, 0.27, 2.0, 0.0, true};
  const auto second = g2.Update(0.5, r);
  ASSERT_FALSE(second.speech.empty());
  EXPECT_EQ(second.speech.front().text, "Stairs going down, 8 steps, 2 metres ahead.");
}

TEST(Guide, AtAFlightGoingDownItsEdgeIsNoDropOffButADeeperEdgeIs) {
  GuideParams gp = AllSaid();
  gp.stairs_confirm_frames = 1;
  Guide g(gp);
  auto r = Clear();
  auto dropoff_said = [&](double t) { return Says(g, t, r, MessageKind::kDropoff); };
  r.stairs = {true, false, 5, 0.17, 0.29, 1.2, 0.0, true};  // near the top of the flight
  EXPECT_FALSE(dropoff_said(0.0));
  r.stairs = {};
  r.dropoff = {true, 0.3, 0.85, 0.0};  // on the flight: the floor ends, the bottom 0.85 m down
  for (double t = 0.1; t < 3.0; t += 0.1) EXPECT_FALSE(dropoff_said(t)) << t;
  r.dropoff = {true, 0.8, 1.6, 0.0};  // a platform edge right after the flight is told
  EXPECT_TRUE(dropoff_said(3.0));
  // Off the flight, on level floor for seconds: a drop no deeper than the flight is told too.
  r.dropoff = {};
  for (double t = 3.1; t < 9.0; t += 0.1) g.Update(t, r);
  r.dropoff = {true, 0.8, 0.17, 0.0};
  EXPECT_TRUE(dropoff_said(9.0));
}

// A kerb (15 cm onto level ground) is a step down: a warning to take it with care, once it
// holds. As deep onto ground not seen level (the top of a face), or deeper, is a danger.
TEST(Guide, AKerbIsAStepDownToTakeWithCareADeepDropIsADanger) {
  auto first = [](const stack::DropoffReport& d) {
    Guide g(AllSaid());
    auto r = Clear();
    r.dropoff = d;
    for (double t = 0; t < 1.0; t += 0.1) {
      for (const auto& m : g.Update(t, r).speech)
        if (m.kind == MessageKind::kDropoff) return m;
    }
    return Message{};
  };
  const Message kerb = first({true, 2.0, 0.15, 0.0, true});
  EXPECT_EQ(kerb.text, "Step down, 2 metres ahead.");
  EXPECT_EQ(kerb.priority, Priority::kWarning);
  EXPECT_EQ(kerb.action, Action::kStairsDown);
  EXPECT_NEAR(kerb.t, 0.2, 1e-9);  // the third report running
  for (const auto& d : {stack::DropoffReport{true, 2.0, 0.15, 0.0, false},
                        stack::DropoffReport{true, 2.0, 0.45, 0.0, true},
                        stack::DropoffReport{true, 2.0, 0.0, 0.0, false}}) {
    const Message m = first(d);
    EXPECT_EQ(m.text, "Danger, drop-off 2 metres ahead. Stop.") << d.drop_m << " " << d.level_below;
    EXPECT_EQ(m.priority, Priority::kDanger);
    EXPECT_NEAR(m.t, 0.0, 1e-9);  // at once
  }
}

TEST(Guide, OneFrameOfStairsIsNotToldTwoRunningAre) {
  Guide g(AllSaid());
  auto r = Clear();
  auto stairs_said = [&](double t) { return Says(g, t, r, MessageKind::kStairs); };
  const stack::StairReport up{true, true, 4, 0.17, 0.29, 0.3, 0.0, false};
  r.stairs = up;  // a wall's foot or a person's legs, for one frame
  EXPECT_FALSE(stairs_said(0.0));
  r.stairs = {};
  EXPECT_FALSE(stairs_said(0.1));
  r.stairs = up;
  EXPECT_FALSE(stairs_said(0.2));
  r.stairs.up = false;  // the other way: a new run
  EXPECT_FALSE(stairs_said(0.3));
  EXPECT_TRUE(stairs_said(0.4));
}

TEST(Guide, AFlightToldFarWhoseEdgeComesNearUnseenIsToldAsStairsNearOnce) {
  Guide g(AllSaid());
  auto r = Clear();
  std::vector<Message> said;
  auto update = [&](double t) {  // what is said of stairs and drop-offs
    for (const auto& m : g.Update(t, r).speech)
      if (m.kind == MessageKind::kStairs || m.kind == MessageKind::kDropoff) said.push_back(m);
  };
  r.stairs = {true, false, 5, 0.17, 0.29, 2.6, 0.0, true};  // told far: a warning
  update(0.0);
  update(0.1);
  ASSERT_EQ(said.size(), 1u);
  EXPECT_EQ(said[0].text, "Stairs going down, 5 steps, 2.5 metres ahead.");
  // People on the flight hide its steps; the stack sees only where the floor ends.
  r.stairs = {};
  r.dropoff = {true, 2.0, 0.6, 0.0};
  update(0.5);  // within the flight's reach, no deeper: the stairs, told already
  r.dropoff = {true, 1.2, 0.7, 0.0};
  update(1.0);  // near: a danger, as the stairs
  r.dropoff = {true, 0.9, 0.7, 0.0};
  for (double t = 1.1; t < 2.0; t += 0.1) update(t);
  // Stairs going up seen for a moment on the way down do not end the flight.
  r.dropoff = {};
  r.stairs = {true, true, 3, 0.17, 0.29, 1.7, 0.0, false};
  update(2.0);
  update(2.05);
  r.stairs = {};
  r.dropoff = {true, 0.4, 0.5, 0.0};
  update(2.2);
  ASSERT_GE(said.size(), 2u);
  EXPECT_EQ(said[1].text, "Stairs going down, 5 steps, 1 metre ahead.");
  EXPECT_EQ(said[1].kind, MessageKind::kStairs);
  EXPECT_EQ(said[1].priority, Priority::kDanger);
  for (const auto& m : said) EXPECT_NE(m.kind, MessageKind::kDropoff) << m.text;
  for (size_t i = 2; i < said.size(); ++i)  // the stairs going up, and no flight down again
    EXPECT_EQ(said[i].text.find("down"), std::string::npos) << said[i].text;
}

TEST(Guide, RepeatsOnlyWhenTheSituationChangesOrAfterTheHold) {
  GuideParams gp;
  gp.one_voice = false;  // repetition alone, not the one voice
  Guide g(gp);
  auto r = Clear();
  // Three reports a step (the way is told once it persists three reports running).
  auto said = [&](double t) {
    size_t n = 0;
    for (int i = 0; i < 3; ++i) n += g.Update(t + 0.033 * i, r).speech.size();
    return n;
  };
  EXPECT_EQ(said(0.0), 1u);
  EXPECT_EQ(said(1.0), 0u);
  EXPECT_EQ(said(5.0), 0u);   // routine news: not again after the 4 s hold,
  EXPECT_EQ(said(21.0), 1u);  // but after path_repeat_s (20 s)
  // One noisy report with another way says nothing.
  r.free.right = false;
  EXPECT_TRUE(g.Update(21.2, r).speech.empty());
  r.free.right = true;
  EXPECT_EQ(said(21.3), 0u);
  r.free.right = false;
  EXPECT_EQ(said(21.5), 1u);  // the way changed, and stayed changed
}

TEST(Guide, ASecondObstacleIsToldThoughItsSentenceIsTheFirstOnes) {
  // A box told at 1.5 m; walking on, it comes nearer (not told again); then a person 1.9 m
  // ahead, farther than the box was: another obstacle, told within the 4 s hold.
  GuideParams gp;
  gp.one_voice = false;  // repetition alone, not the one voice
  Guide g(gp);
  int told = 0;
  auto obstacle_messages = [&](const GuideOutput& o) {
    int n = 0;
    for (const auto& m : o.speech) n += m.kind == MessageKind::kObstacle;
    return n;
  };
  double t = 0;
  for (double d : {1.5, 1.45, 1.4, 1.35, 1.3, 1.25, 1.2}) {
    auto r = BoxBetweenWalls(-0.2, 0.2, 1.5, -1.5);
    r.obstacles[0].distance_m = d;
    told += obstacle_messages(g.Update(t, r));
    t += 0.1;
  }
  EXPECT_EQ(told, 1);
  for (int i = 0; i < 4; ++i) {
    auto r = BoxBetweenWalls(-0.2, 0.2, 1.5, -1.5);
    r.obstacles[0].distance_m = 1.9;
    told += obstacle_messages(g.Update(t, r));
    t += 0.1;
  }
  EXPECT_EQ(told, 2);
}

TEST(Guide, ARampIsToldOnceItPersistsNotWhenTheFloorFlickersNorAgainToOneStandingStill) {
  GuideParams gp;
  gp.one_voice = false;  // repetition alone, not the one voice
  Guide g(gp);
  auto r = Clear();
  int said = 0;
  auto ramp_messages = [&](const GuideOutput& o) {
    int n = 0;
    for (const auto& m : o.speech) n += m.kind == MessageKind::kRamp;
    return n;
  };
  // A rough floor: a "ramp" flipping up and down every frame is never announced.
  for (int i = 0; i < 30; ++i) {
    r.ramp = {true, i % 2 == 0, 6.0, 2.0, 0.0};
    said += ramp_messages(g.Update(i / 30.0, r));
  }
  EXPECT_EQ(said, 0);
  // A real ramp, seen steadily: told on its third frame, once.
  for (int i = 30; i < 60; ++i) {
    r.ramp = {true, true, 4.8, 2.5, 0.0};
    const int n = ramp_messages(g.Update(i / 30.0, r));
    if (n) {
      EXPECT_EQ(i, 32);
    }
    said += n;
  }
  EXPECT_EQ(said, 1);
  // Standing before it for 15 s more (mixed_s9_000's walker, halted): not said again; then
  // walking 1.2 m nearer, it is.
  int standing = 0, nearer = 0;
  for (int i = 60; i < 510; ++i) {
    r.ramp = {true, true, 4.8, 2.5, 0.0};
    standing += ramp_messages(g.Update(i / 30.0, r));
  }
  EXPECT_EQ(standing, 0);
  for (int i = 510; i < 540; ++i) {
    r.ramp = {true, true, 4.8, 2.5 - 1.2 * (i - 510) / 29.0, 0.0};
    nearer += ramp_messages(g.Update(i / 30.0, r));
  }
  EXPECT_EQ(nearer, 1);
}

TEST(Guide, ABumpInTheWayIsToldOnceItPersists) {
  GuideParams gp;
  gp.one_voice = false;  // repetition alone, not the one voice
  Guide g(gp);
  auto r = Clear();
  stack::ObstacleReport cable;
  cable.distance_m = 1.6;
  cable.min_G = {1.6, -0.9, -1.3};
  cable.max_G = {1.64, 0.9, -1.28};
  cable.height_m = 0.02;
  auto bumps_said = [](const GuideOutput& o) {
    int n = 0;
    for (const auto& m : o.speech) n += m.text.rfind("Bump ahead", 0) == 0;
    return n;
  };
  // Two reports, then none: noise, not told.
  r.bumps = {cable};
  EXPECT_EQ(bumps_said(g.Update(0.0, r)), 0);
  EXPECT_EQ(bumps_said(g.Update(0.1, r)), 0);
  r.bumps.clear();
  EXPECT_EQ(bumps_said(g.Update(0.2, r)), 0);
  // Three running: told once.
  r.bumps = {cable};
  int said = 0;
  std::string text;
  for (int i = 0; i < 10; ++i) {
    const auto out = g.Update(0.3 + 0.1 * i, r);
    said += bumps_said(out);
    for (const auto& m : out.speech)
      if (m.kind == MessageKind::kBump) text = m.text;
  }
  EXPECT_EQ(said, 1);
  EXPECT_EQ(text, "Bump ahead, step over it.");
  // The floor's noise: a bump in every report, but never twice at one place, is no bump.
  // One approached (5 cm nearer a report) is.
  Guide g3(gp);
  for (int i = 0; i < 30; ++i) {
    stack::ObstacleReport b = cable;
    b.distance_m = i % 3 == 0 ? 1.0 : (i % 3 == 1 ? 1.7 : 2.3);
    b.min_G.y() = i % 2 ? 0.3 : -0.5;
    b.max_G.y() = b.min_G.y() + 0.2;
    r.bumps = {b};
    EXPECT_EQ(bumps_said(g3.Update(0.1 * i, r)), 0) << i;
  }
  said = 0;
  for (int i = 0; i < 10; ++i) {
    stack::ObstacleReport b = cable;
    b.distance_m = 2.0 - 0.05 * i;  // a hose seen in pieces, nearest now left, now right
    b.min_G.y() = i % 2 ? 0.0 : -0.4;
    b.max_G.y() = b.min_G.y() + 0.3;
    r.bumps = {b};
    said += bumps_said(g3.Update(3.0 + 0.1 * i, r));
  }
  EXPECT_EQ(said, 1);
  // A cable with a noise bump nearer now and then is told too.
  Guide g4(gp);
  said = 0;
  for (int i = 0; i < 12; ++i) {
    stack::ObstacleReport b = cable;
    b.distance_m = 2.0 - 0.05 * i;
    r.bumps = {b};
    if (i % 3 == 1) {
      b.distance_m = 0.8;
      r.bumps.push_back(b);
    }
    said += bumps_said(g4.Update(5.0 + 0.1 * i, r));
  }
  EXPECT_EQ(said, 1);
  // Off to the side it is not in the way.
  Guide g2;
  cable.min_G.y() = 0.7;
  r.bumps = {cable};
  for (int i = 0; i < 5; ++i) EXPECT_EQ(bumps_said(g2.Update(0.1 * i, r)), 0);
}

// The colour floor's layout: a junction farther than Table I looks is told once it persists,
// once, with its side and distance; the corridor going on past the depth's end is told once;
// neither without the colour floor, nor a junction nearer than 2.5 m (Table I's) or past 6 m.
TEST(Guide, TheLayoutBeyondTheDepthIsToldOnce) {
  auto layout_said = [](Guide& g, const stack::SceneReport& r, double t0, int n,
                        std::vector<Message>* said = nullptr) {
    int k = 0;
    for (int i = 0; i < n; ++i) {
      for (const auto& m : g.Update(t0 + 0.1 * i, r).speech) {
        if (m.kind != MessageKind::kLayout) continue;
        ++k;
        if (said) said->push_back(m);
      }
    }
    return k;
  };
  auto r = Clear();
  r.color_floor = true;
  r.junction_m = 4.2;
  r.junction_right = true;
  r.lane_floor_m = 4.5;
  r.range_lane_floor_m = 4.0;
  {
    Guide g;
    std::vector<Message> said;
    EXPECT_EQ(layout_said(g, r, 0.0, 4, &said), 0) << "not yet: 4 reports";
    EXPECT_EQ(layout_said(g, r, 0.4, 30, &said), 1);
    ASSERT_EQ(said.size(), 1u);
    EXPECT_EQ(said[0].text, "Junction ahead on your right, 4 metres.");
    EXPECT_EQ(said[0].claim.side, -1);
    EXPECT_NEAR(said[0].claim.distance_m, 4.2, 1e-9);
  }
  {
    Guide g;  // both sides
    auto b = r;
    b.junction_left = true;
    std::vector<Message> said;
    layout_said(g, b, 0.0, 10, &said);
    ASSERT_EQ(said.size(), 1u);
    EXPECT_EQ(said[0].text, "Junction ahead on both sides, 4 metres.");
    EXPECT_EQ(said[0].claim.side, 2);
  }
  for (double d : {1.5, 7.0}) {
    Guide g;
    auto n = r;
    n.junction_m = d;
    EXPECT_EQ(layout_said(g, n, 0.0, 20), 0) << d << " m";
  }
  {
    Guide g;
    auto off = r;
    off.color_floor = false;
    EXPECT_EQ(layout_said(g, off, 0.0, 20), 0) << "no colour floor, no layout";
  }
  {
    Guide g;  // the corridor going on: 9 m of floor down the lane, the depth's 5 m
    auto c = Clear();
    c.color_floor = true;
    c.lane_floor_m = 9.0;
    c.range_lane_floor_m = 5.0;
    std::vector<Message> said;
    EXPECT_EQ(layout_said(g, c, 0.0, 100, &said), 1) << "once in 10 s";
    ASSERT_EQ(said.size(), 1u);
    EXPECT_EQ(said[0].text, "Corridor continues ahead.");
    EXPECT_NEAR(said[0].claim.distance_m, 7.0, 1e-9) << "past the depth's end by 2 m";
    auto near = c;
    near.lane_floor_m = 6.0;  // only 1 m past the depth's end
    Guide g2;
    EXPECT_EQ(layout_said(g2, near, 0.0, 20), 0);
  }
}

TEST(Guide, OneVoiceDangerFirstTheRestAfterItAndSensorLossIsSaid) {
  GuideParams gp;
  gp.ramp_confirm_frames = 1;  // the ramp is told at once here
  Guide g(gp);
  auto r = Clear();
  r.dropoff = {true, 1.2, 0.9, 0.0};
  r.ramp = {true, true, 4.8, 2.0, 0.0};
  const auto out = g.Update(0.0, r);
  ASSERT_EQ(out.speech.size(), 1u);  // one voice
  EXPECT_EQ(out.speech.front().priority, Priority::kDanger);
  EXPECT_NE(out.speech.front().text.find("drop-off"), std::string::npos);
  const double busy = SpeechSeconds(out.speech.front().text);
  EXPECT_TRUE(g.Tick(0.3).speech.empty());  // 0.3 s since the last report
  // The sensor goes silent while the danger is said: its warning waits for the voice (a
  // danger does not cut a danger), and is then said although no report renews it.
  for (double t = 0.6; t < busy - 0.01; t += 0.1) EXPECT_TRUE(g.Tick(t).speech.empty()) << t;
  const auto lost = g.Tick(busy + 0.01);
  ASSERT_EQ(lost.speech.size(), 1u);
  EXPECT_EQ(lost.speech[0].text, "Sensor lost. Stop.");
  EXPECT_NEAR(lost.speech[0].t, busy + 0.01, 1e-9);  // the time it is said
  stack::SceneReport bad;
  bad.status = "frame empty";
  EXPECT_EQ(Guide().Update(0, bad).speech.at(0).text, "Cannot see: frame empty. Stop.");
}

TEST(Guide, AnObstacleCutsASentenceAboutABumpShortButABumpWaits) {
  GuideParams gp;
  gp.bump_confirm_frames = 1;
  gp.path_confirm_frames = 1;
  Guide g(gp);
  stack::ObstacleReport cable;  // a cable across the way, 1.5 m ahead
  cable.min_G = {1.5, -1.0, 0.0};
  cable.max_G = {1.52, 1.0, 0.02};
  cable.center_G = (cable.min_G + cable.max_G) / 2;
  cable.distance_m = 1.5;
  cable.width_m = 2.0;
  cable.height_m = 0.02;
  auto r = Clear();
  r.bumps = {cable};
  const auto bump = g.Update(0.0, r);
  ASSERT_EQ(bump.speech.size(), 1u);
  EXPECT_EQ(bump.speech[0].kind, MessageKind::kBump);
  // A box 1.5 m ahead while the bump is being said: said now, the bump cut short.
  r = BoxBetweenWalls(-0.2, 0.2, 1.0, -1.6);
  const auto box = g.Update(0.3, r);
  ASSERT_EQ(box.speech.size(), 1u);
  EXPECT_EQ(box.speech[0].kind, MessageKind::kObstacle);
  EXPECT_TRUE(box.cut_speech);
  // A bump while the obstacle is being said waits for the voice.
  r.bumps = {cable};
  r.bumps[0].distance_m = 1.0;
  const auto waits = g.Update(0.6, r);
  for (const auto& m : waits.speech) EXPECT_NE(m.kind, MessageKind::kBump) << m.text;
  EXPECT_FALSE(waits.cut_speech);
}

TEST(Guide, ADangerCutsNewsShortAndStaleNewsIsDropped) {
  GuideParams gp;
  gp.ramp_confirm_frames = 1;
  Guide g(gp);
  auto r = Clear();
  r.ramp = {true, true, 4.8, 2.5, 0.0};
  const auto first = g.Update(0.0, r);
  ASSERT_EQ(first.speech.size(), 1u);
  EXPECT_EQ(first.speech[0].kind, MessageKind::kRamp);
  // A drop-off while the ramp is being said: said at once, cutting it short.
  r.dropoff = {true, 1.2, 0.9, 0.0};
  const auto cut = g.Update(0.5, r);
  ASSERT_EQ(cut.speech.size(), 1u);
  EXPECT_EQ(cut.speech[0].kind, MessageKind::kDropoff);
  EXPECT_TRUE(cut.cut_speech);
  // The way, offered while the danger is said, is gone by the time the voice is free (the
  // reports after it flicker, so no way is offered again): dropped, never said late.
  r = Clear();
  for (double t = 0.6; t < 0.7; t += 0.033) g.Update(t, r);
  size_t later = 0;
  bool right = false;
  for (double t = 0.7; t < 6.0; t += 0.1) {
    r.free.right = right = !right;
    later += g.Update(t, r).speech.size();
  }
  EXPECT_EQ(later, 0u);
}

// In a corridor 2 m wide, a box 1.5 m ahead left of the way: "step right" is said. While it
// is said, a person 2.1 m ahead on the right (another obstacle: "step left") crosses out of
// the way. Once nothing has been in front for a few frames, "step left" is stale: it is
// never said, and the way is.
TEST(Guide, ASentenceAboutAnObstacleThatLeftTheWayIsNeverSaidLate) {
  Guide g;
  std::vector<Message> said;
  auto update = [&](double t, const stack::SceneReport& r) {
    for (const auto& m : g.Update(t, r).speech) said.push_back(m);
  };
  double t = 0;
  for (; t < 0.3; t += 0.033) update(t, BoxBetweenWalls(0.1, 0.6, 1.0, -1.0));
  for (; t < 1.0; t += 0.033) {
    auto r = BoxBetweenWalls(-0.6, -0.1, 1.0, -1.0);
    r.obstacles[0].distance_m = r.obstacles[0].min_G.x() = 2.1;
    r.obstacles[0].max_G.x() = 2.4;
    update(t, r);
  }
  for (; t < 4.0; t += 0.033) update(t, BoxBetweenWalls(-0.95, -0.75, 1.0, -1.0));
  int obstacle = 0;
  for (const auto& m : said) {
    if (m.kind != MessageKind::kObstacle) continue;
    ++obstacle;
    EXPECT_EQ(m.action, Action::kStepRight) << m.text << " at " << m.t;
  }
  EXPECT_EQ(obstacle, 1);
  ASSERT_FALSE(said.empty());
  EXPECT_EQ(said.back().kind, MessageKind::kPath) << said.back().text;
}

TEST(Guide, CannotSeeStopsWhenTheSensorIsBack) {
  Guide g;
  stack::SceneReport bad;
  bad.status = "no floor found";
  ASSERT_EQ(g.Update(0.0, bad).speech.at(0).text, "Cannot see: no floor found. Stop.");
  const auto back = g.Update(0.1, Clear());
  EXPECT_TRUE(back.cut_speech);  // no longer true: not said to its end
  ASSERT_EQ(back.speech.size(), 1u);
  EXPECT_EQ(back.speech[0].text, "Sensor back.");
}

TEST(Belt, MotorsFollowTheBearingAndDistance) {
  EXPECT_EQ(*MotorForBearing(0.0), 3);
  EXPECT_EQ(*MotorForBearing(1.5), 0);
  EXPECT_EQ(*MotorForBearing(-1.5), 6);
  EXPECT_FALSE(MotorForBearing(2.0).has_value());
  const auto p = BeltFor({{0.0, 0.4}, {1.2, 2.5}});
  EXPECT_GT(p.intensity[3], p.intensity[0]);
  EXPECT_GT(p.pulse_hz[3], p.pulse_hz[0]);
  EXPECT_EQ(p.intensity[6], 0.0);
  EXPECT_EQ(BeltLine(p).substr(0, 5), "BELT ");
}

TEST(Wheelchair, AFasterChairIsHeldBackMoreBeforeTheSameHazard) {
  // A drop-off 1.2 m from the camera leaves 0.4 m after front (0.45) and margin (0.35); at
  // 1 m/s the 0.1 s reaction eats 0.1 m of it, so the limit falls from sqrt(2 0.8 0.4) to
  // sqrt(2 0.8 0.3) m/s.
  WheelchairAdvisor adv;
  auto r = Clear();
  r.dropoff = {true, 1.2, 0.9, 0.0};
  EXPECT_NEAR(adv.Update(0.0, r, 0.0).speed_limit_mps, std::sqrt(2 * 0.8 * 0.4), 1e-6);
  EXPECT_NEAR(adv.Update(0.1, r, 1.0).speed_limit_mps, std::sqrt(2 * 0.8 * 0.3), 1e-6);
  r.dropoff = {true, 0.85, 0.9, 0.0};  // 5 cm of room at rest, none at 0.5 m/s
  EXPECT_FALSE(adv.Update(0.2, r, 0.0).stop);
  EXPECT_TRUE(adv.Update(0.3, r, 0.5).stop);
}

TEST(Wheelchair, AHazardMissedInAFrameDoesNotFlipTheStopToGo) {
  // A box 0.75 m ahead (inside front + margin) that the stack loses every other frame: the
  // chair stays stopped.
  WheelchairAdvisor adv;
  auto with = Clear();
  stack::ObstacleReport box;
  box.distance_m = 0.75;
  box.width_m = 0.4;
  box.center_G = {0.85, 0.0, 0.2};
  with.obstacles.push_back(box);
  const auto without = Clear();
  int go = 0;
  for (int i = 0; i < 30; ++i) go += !adv.Update(i / 30.0, i % 2 ? without : with, 0.0).stop;
  EXPECT_EQ(go, 0);
  // Gone for good, the way is free again after hazard_hold_s.
  for (int i = 30; i < 60; ++i) go += !adv.Update(i / 30.0, without, 0.0).stop;
  EXPECT_GT(go, 10);
}

TEST(Wheelchair, StopsWithinTheBrakingDistanceAndOnTheWatchdog) {
  WheelchairAdvisor adv;
  auto r = Clear();
  EXPECT_FALSE(adv.Update(0.0, r, 0.5).stop);
  r.dropoff = {true, 0.7, 0.9, 0.0};  // 0.7 m from the camera: less than front + margin
  const auto c = adv.Update(0.1, r, 0.5);
  EXPECT_TRUE(c.stop);
  EXPECT_NE(c.reason.find("drop-off"), std::string::npos);
  // A hazard seen nearer holds for hazard_hold_s (0.5 s) against a farther reading.
  r.dropoff = {true, 1.1, 0.9, 0.0};
  EXPECT_TRUE(adv.Update(0.2, r, 0.0).stop);
  const auto slow = adv.Update(0.7, r, 0.5);
  EXPECT_FALSE(slow.stop);
  EXPECT_LT(slow.speed_limit_mps, 1.0);
  EXPECT_FALSE(adv.Tick(0.85).stop);     // 150 ms since the last frame
  EXPECT_TRUE(adv.Tick(0.95).stop);      // 250 ms: the watchdog
  r.ramp = {true, true, 7.1, 1.0, 0.0};  // 1:8, steeper than ADA's 1:12
  r.dropoff = {};
  EXPECT_TRUE(adv.Update(1.0, r, 0.3).speed_limit_mps < 1.0);
}

// A chair driving at up to 0.8 m/s (taking each limit at once) toward things fixed on the
// ground, 30 frames a second; `see(x)` gives the report with the camera x m along the way.
constexpr double kTop = 0.8;
struct Drive {
  std::vector<double> x, v;  // camera position and speed per frame
  std::vector<std::string> reason;
};
template <typename See>
Drive DriveThrough(See see, double until_m, WheelchairAdvisor& adv) {
  Drive d;
  double x = 0, v = kTop;
  for (int i = 0; i < 30 * 60 && x < until_m; ++i) {
    const auto c = adv.Update(i / 30.0, see(x), v);
    v = std::min(kTop, c.speed_limit_mps);
    d.x.push_back(x);
    d.v.push_back(v);
    d.reason.push_back(c.reason);
    x += v / 30.0;
  }
  return d;
}

// A bump `h` m high across y in [y0, y1], from x0 to x0 + depth along the way, seen while
// between 0.6 m (the camera loses it under the chair) and 3 m ahead.
stack::ObstacleReport BumpAt(double camera_x, double x0, double depth, double y0, double y1) {
  stack::ObstacleReport b;
  b.min_G = {x0 - camera_x, y0, -1.0};
  b.max_G = {x0 + depth - camera_x, y1, -0.98};
  b.center_G = (b.min_G + b.max_G) / 2;
  b.distance_m = x0 - camera_x;
  b.width_m = y1 - y0;
  b.height_m = 0.02;
  return b;
}

TEST(Wheelchair, CrossesACableAtBumpSpeedFrontAndRearWheelsAndThenGoesOn) {
  // A 2 cm cable across the way at 3 m, 4 cm deep.
  WheelchairAdvisor adv;
  const WheelchairParams p;
  const Drive d = DriveThrough(
      [](double x) {
        auto r = Clear();
        const double ahead = 3.0 - x;
        if (ahead > 0.6 && ahead < 3.0) r.bumps.push_back(BumpAt(x, 3.0, 0.04, -1.0, 1.0));
        return r;
      },
      6.0, adv);
  double fastest_over = 0, slow_from = 1e9;
  for (size_t i = 0; i < d.x.size(); ++i) {
    // The chair's front (0.45 m ahead of the camera) to its rear (0.8 m behind) over it.
    if (d.x[i] + p.front_m >= 3.0 && d.x[i] <= 3.04 + p.chair_length_m)
      fastest_over = std::max(fastest_over, d.v[i]);
    if (d.v[i] < kTop && slow_from > 1e8) slow_from = d.x[i];
  }
  EXPECT_LE(fastest_over, p.bump_speed_mps + 1e-9);
  EXPECT_GT(slow_from, 3.0 - p.front_m - 0.5);  // it braked late, not from far away
  EXPECT_NE(d.reason[d.x.size() / 2].find("bump"), std::string::npos);
  EXPECT_DOUBLE_EQ(d.v.back(), kTop);  // past it, full speed again
  EXPECT_EQ(d.reason.back(), "ok");
}

TEST(Wheelchair, ABumpBesideTheLaneSeenInOneFrameOrKeepingAheadDoesNotSlowTheChair) {
  WheelchairAdvisor adv;
  int frame = 0;
  const Drive d = DriveThrough(
      [&](double x) {
        auto r = Clear();
        // Beside the lane (0.45 m either side) all the way; in it, for one frame only.
        if (3.0 - x > 0.6) r.bumps.push_back(BumpAt(x, 3.0, 0.2, 0.7, 1.2));
        if (++frame == 20) r.bumps.push_back(BumpAt(x, 2.0, 0.1, -0.2, 0.2));
        return r;
      },
      5.0, adv);
  for (double v : d.v) EXPECT_DOUBLE_EQ(v, kTop);
  // A ghost of the floor's noise that stays 1.2 m ahead of the camera.
  WheelchairAdvisor adv2;
  const Drive g = DriveThrough(
      [&](double x) {
        auto r = Clear();
        r.bumps.push_back(BumpAt(x, x + 1.2, 0.1, -0.2, 0.2));
        return r;
      },
      5.0, adv2);
  for (double v : g.v) EXPECT_DOUBLE_EQ(v, kTop);
}

// A drivability grid with ramp cells across `cells` of the lane's cells from x0 to x1 ahead.
stack::DrivabilityGrid GridWithRamp(double x0, double x1, int cells) {
  stack::DrivabilityGrid g;
  g.cell_m = 0.05;
  g.nx = 80;
  g.ny = 80;
  g.y0 = -2.0;
  g.cells.assign(static_cast<size_t>(g.nx) * g.ny, stack::Drivability::kFloor);
  for (int i = 0; i < g.nx; ++i) {
    const double x = (i + 0.5) * g.cell_m;
    if (x < x0 || x > x1) continue;
    for (int k = 0; k < cells; ++k)
      g.cells[static_cast<size_t>(38 + k) * g.nx + i] = stack::Drivability::kRamp;
  }
  return g;
}

TEST(Wheelchair, AtTheEdgeOfItsBrakingDistanceTheChairDoesNotFlickerAndSaysWhatItDoes) {
  // A drop-off seen 0.78 m and 0.84 m ahead in turn (front 0.45 + margin 0.35 = 0.8 m), and
  // the chair creeping toward it as told: at most one change of command a second, no
  // STOP -> go -> STOP within 0.5 s, and a stop always says "stop" with a zero limit.
  WheelchairAdvisor adv;
  bool was_stop = false;
  int changes = 0, flickers = 0;
  double go_since = -1;
  double v = 0;
  for (int i = 0; i < 90; ++i) {
    const double t = i / 30.0;
    auto r = Clear();
    r.dropoff = {true, i % 2 ? 0.78 : 0.84, 0.9, 0.0};
    const auto c = adv.Update(t, r, v);
    v = c.speed_limit_mps;
    if (c.stop) {
      EXPECT_EQ(c.speed_limit_mps, 0.0);
      EXPECT_EQ(c.reason.rfind("stop: ", 0), 0u) << c.reason;
    } else {
      EXPECT_GE(c.speed_limit_mps, 0.05);
    }
    if (i > 0 && c.stop != was_stop) {
      ++changes;
      if (!c.stop) go_since = t;
      if (c.stop && go_since >= 0 && t - go_since < 0.5) ++flickers;
    }
    was_stop = c.stop;
  }
  EXPECT_EQ(flickers, 0);
  EXPECT_LE(changes, 3);
}

TEST(Wheelchair, OneThingSeenByTwoDetectorsKeepsItsName) {
  // A box the obstacle stage and the grid see by turns, 0.1 m apart: the reason stays.
  WheelchairAdvisor adv;
  stack::ObstacleReport box;
  box.distance_m = 2.0;
  box.width_m = 0.4;
  box.center_G = {2.1, 0.0, 0.2};
  std::set<std::string> gists;
  for (int i = 0; i < 30; ++i) {
    auto r = Clear();
    if (i % 2) {
      r.obstacles.push_back(box);
    } else {
      r.grid = GridWithRamp(0, 0, 0);
      r.grid.cells[static_cast<size_t>(40) * r.grid.nx + 38] = stack::Drivability::kObstacle;
    }
    if (i % 3 == 0) r.obstacles.push_back(box);
    gists.insert(ReasonGist(adv.Update(i / 30.0, r, 0.5).reason));
  }
  EXPECT_EQ(gists.size(), 1u) << *gists.begin();
}

TEST(Wheelchair, TheGridsRampClassSlowsTheChairOntoTheRampNotItsScatteredCells) {
  const WheelchairParams p;
  for (int cells : {2, 12}) {
    WheelchairAdvisor adv;
    // A ramp from 2.5 m to 5.5 m along the way that the plane stage never reports.
    const Drive d = DriveThrough(
        [&](double x) {
          auto r = Clear();
          if (2.5 - x < 3.0) r.grid = GridWithRamp(std::max(0.5, 2.5 - x), 5.5 - x, cells);
          return r;
        },
        3.5, adv);
    double entry = 0;
    for (size_t i = 0; i < d.x.size(); ++i)
      if (d.x[i] + p.front_m >= 2.5 && d.x[i] + p.front_m < 2.6) entry = d.v[i];
    if (cells == 2) {
      EXPECT_DOUBLE_EQ(entry, kTop) << "two cells of the lane's 18 are noise, not a ramp";
    } else {
      EXPECT_LE(entry, p.ramp_speed_mps + 1e-9);
      EXPECT_NE(d.reason.back().find("slow: on ramp"), std::string::npos) << d.reason.back();
    }
  }
}

TEST(Wheelchair, ABumpAtARampsFootIsTheRampAndRoughGroundIsDrivenSlowly) {
  const WheelchairParams p;
  {
    // The foot of a ramp at 2 m looks like a bump until the ramp's plane is found.
    WheelchairAdvisor adv;
    const Drive d = DriveThrough(
        [](double x) {
          auto r = Clear();
          const double ahead = 2.0 - x;
          if (ahead > 1.4 && ahead < 3.0) r.bumps.push_back(BumpAt(x, 2.0, 0.3, -0.9, 0.9));
          if (ahead < 1.4) r.ramp = {true, true, 4.0, std::max(0.0, ahead), 0.0};
          return r;
        },
        3.0, adv);
    double over = 0;
    for (size_t i = 0; i < d.x.size(); ++i)
      if (d.x[i] + p.front_m >= 2.0 && d.x[i] + p.front_m < 2.3) over = std::max(over, d.v[i]);
    EXPECT_NEAR(over, p.ramp_speed_mps, 1e-9);
    for (const auto& why : d.reason) EXPECT_EQ(why.find("on bump"), std::string::npos) << why;
  }
  {
    // Grass across the way from 2 m, 2 m long.
    WheelchairAdvisor adv;
    const Drive d = DriveThrough(
        [](double x) {
          auto r = Clear();
          const double ahead = 2.0 - x;
          if (ahead > 0.5 && ahead < 3.0) {
            stack::RoughReport g;
            g.distance_m = ahead;
            g.min_y_m = -1.0;
            g.max_y_m = 1.0;
            g.area_m2 = 4.0;
            g.in_path = true;
            r.rough.push_back(g);
          }
          return r;
        },
        3.5, adv);
    for (size_t i = 0; i < d.x.size(); ++i) {
      if (d.x[i] + p.front_m >= 2.0) {
        EXPECT_LE(d.v[i], p.rough_speed_mps + 1e-9);
      }
    }
  }
}

}  // namespace
}  // namespace wayfind::feedback

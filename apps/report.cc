#include "report.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <sstream>

#include "wayfind/feedback/guide.h"
#include "wayfind/feedback/wheelchair.h"

namespace wayfind::apps {

namespace {

namespace fs = std::filesystem;
using Eigen::Vector2d;

std::string Fixed(double v, int digits) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(digits) << v;
  return o.str();
}

const char* PriorityColour(feedback::Priority p) {
  switch (p) {
    case feedback::Priority::kDanger:
      return "#d62020";
    case feedback::Priority::kWarning:
      return "#f08c00";
    default:
      return "#2a6fdb";
  }
}

const char* HazardColour(const std::string& kind) {
  if (kind == "stairs") return "#b03cc8";
  if (kind == "ramp") return "#e0a000";
  if (kind == "dropoff") return "#d62020";
  if (kind == "bump") return "#c8b400";
  return "#8b1a1a";  // obstacle
}

// Map fills by surface class: what one walks on light, what blocks dark.
const char* ClassFill(scenes::SurfaceClass c) {
  using C = scenes::SurfaceClass;
  switch (c) {
    case C::kFloor:
      return "#e8e8e8";
    case C::kRamp:
      return "#f6dd9a";
    case C::kStairTread:
    case C::kStairRiser:
      return "#e2c4ec";
    case C::kRough:
      return "#b9dcb0";
    case C::kBump:
      return "#e6da70";
    case C::kWall:
    case C::kDoor:
      return "#555555";
    case C::kObstacle:
      return "#8b1a1a";
    default:
      return nullptr;  // ceilings, background: not drawn
  }
}

// World to picture: x to the right, y up, `scale` px a metre.
struct View {
  double x0 = 0, y1 = 0, scale = 50, pad = 10;
  int width = 0, height = 0;
  double X(double x) const { return pad + (x - x0) * scale; }
  double Y(double y) const { return pad + (y1 - y) * scale; }
};

}  // namespace

std::string EscapeHtml(const std::string& in) {
  std::string o;
  for (char c : in) {
    if (c == '<')
      o += "&lt;";
    else if (c == '>')
      o += "&gt;";
    else if (c == '&')
      o += "&amp;";
    else if (c == '"')
      o += "&quot;";
    else
      o += c;
  }
  return o;
}

std::string MapSvg(const ReportInput& in) {
  const scenes::Scene& scene = *in.scene;
  const LoopResult& walk = *in.walk;
  // The extent: the ground the scene has below 2.2 m, and the walk.
  double x0 = 1e9, x1 = -1e9, y0 = 1e9, y1 = -1e9;
  auto grow = [&](double x, double y) {
    x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
  };
  for (const auto& tri : scene.triangles) {
    if (!ClassFill(tri.cls)) continue;
    for (const auto& v : tri.v)
      if (v.z() < 2.2) grow(v.x(), v.y());
  }
  for (const auto& p : walk.trajectory) grow(p.position_W.x(), p.position_W.y());
  if (x0 > x1) x0 = y0 = -1, x1 = y1 = 1;
  // At most 26 m by 12 m shown at 36 px a metre or more; larger scenes scale down to 940 px.
  View v;
  v.scale = std::clamp(920.0 / std::max(1.0, x1 - x0), 8.0, 60.0);
  v.x0 = x0;
  v.y1 = y1;
  v.width = static_cast<int>(std::ceil(2 * v.pad + (x1 - x0) * v.scale));
  v.height = static_cast<int>(std::ceil(2 * v.pad + (y1 - y0) * v.scale));
  const std::vector<HazardOutline> hazards = HazardOutlines(scene);
  std::ostringstream o;
  o << std::fixed << std::setprecision(1);
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" role=\"img\" aria-labelledby=\"map-title "
       "map-desc\" width=\""
    << v.width << "\" height=\"" << v.height << "\" viewBox=\"0 0 " << v.width << " " << v.height
    << "\">\n<title id=\"map-title\">Map of " << EscapeHtml(scene.name)
    << " from above</title>\n<desc id=\"map-desc\">";
  // The description a screen reader gives: the walk, the hazards, the messages.
  {
    std::ostringstream d;
    d << std::fixed << std::setprecision(1);
    if (!walk.trajectory.empty()) {
      const auto& a = walk.trajectory.front().position_W;
      const auto& b = walk.trajectory.back().position_W;
      d << "The walk goes from (" << a.x() << ", " << a.y() << ") to (" << b.x() << ", " << b.y()
        << ") m, " << (walk.goal_reached ? "reaching" : "not reaching") << " the goal. ";
    }
    d << hazards.size() << " hazards in the scene";
    for (size_t i = 0; i < hazards.size() && i < 12; ++i) d << (i ? ", " : ": ") << hazards[i].what;
    d << ". " << walk.messages.size() << " messages said along the way.";
    o << EscapeHtml(d.str());
  }
  o << "</desc>\n<rect width=\"100%\" height=\"100%\" fill=\"#ffffff\"/>\n";
  // The floor plan: walkable surfaces first, then what blocks.
  for (int pass = 0; pass < 2; ++pass) {
    o << "<g>";
    for (const auto& tri : scene.triangles) {
      const char* fill = ClassFill(tri.cls);
      if (!fill) continue;
      const bool blocks = tri.cls == scenes::SurfaceClass::kWall ||
                          tri.cls == scenes::SurfaceClass::kDoor ||
                          tri.cls == scenes::SurfaceClass::kObstacle;
      if (blocks != (pass == 1)) continue;
      if (std::min({tri.v[0].z(), tri.v[1].z(), tri.v[2].z()}) > 2.2f) continue;
      o << "<polygon points=\"";
      for (const auto& p : tri.v) o << v.X(p.x()) << "," << v.Y(p.y()) << " ";
      o << "\" fill=\"" << fill << "\" stroke=\"" << fill << "\" stroke-width=\"0.6\"/>";
    }
    o << "</g>\n";
  }
  // The hazards' footprints.
  for (const auto& h : hazards) {
    o << "<g><title>" << EscapeHtml(h.what) << (h.moving ? " (where it starts)" : "") << "</title>";
    for (const auto& part : h.parts) {
      if (part.size() == 2) {
        o << "<line x1=\"" << v.X(part[0].x()) << "\" y1=\"" << v.Y(part[0].y()) << "\" x2=\""
          << v.X(part[1].x()) << "\" y2=\"" << v.Y(part[1].y()) << "\" stroke=\""
          << HazardColour(h.kind) << "\" stroke-width=\"4\"/>";
      } else {
        o << "<polygon points=\"";
        for (const auto& p : part) o << v.X(p.x()) << "," << v.Y(p.y()) << " ";
        o << "\" fill=\"" << HazardColour(h.kind) << "\" fill-opacity=\"0.35\" stroke=\""
          << HazardColour(h.kind) << "\" stroke-width=\"2\""
          << (h.moving ? " stroke-dasharray=\"4 3\"" : "") << "/>";
      }
    }
    o << "</g>\n";
  }
  // The walked path, its start and end.
  if (!walk.trajectory.empty()) {
    o << "<polyline fill=\"none\" stroke=\"#1b7f3a\" stroke-width=\"2.5\" points=\"";
    const size_t step = std::max<size_t>(1, walk.trajectory.size() / 600);
    for (size_t i = 0; i < walk.trajectory.size(); i += step)
      o << v.X(walk.trajectory[i].position_W.x()) << "," << v.Y(walk.trajectory[i].position_W.y())
        << " ";
    o << v.X(walk.trajectory.back().position_W.x()) << ","
      << v.Y(walk.trajectory.back().position_W.y()) << "\"><title>the walked path</title>"
      << "</polyline>\n";
    const auto& a = walk.trajectory.front().position_W;
    const auto& b = walk.trajectory.back().position_W;
    o << "<circle cx=\"" << v.X(a.x()) << "\" cy=\"" << v.Y(a.y())
      << "\" r=\"6\" fill=\"#1b7f3a\"><title>start</title></circle>\n"
      << "<rect x=\"" << v.X(b.x()) - 6 << "\" y=\"" << v.Y(b.y()) - 6
      << "\" width=\"12\" height=\"12\" fill=\"none\" stroke=\"#1b7f3a\" stroke-width=\"2.5\">"
      << "<title>end</title></rect>\n";
  }
  // Each message where it was said, coloured by priority.
  for (size_t i = 0; i < walk.messages.size() && i < walk.message_positions_W.size(); ++i) {
    const auto& m = walk.messages[i];
    const auto& p = walk.message_positions_W[i];
    o << "<circle cx=\"" << v.X(p.x()) << "\" cy=\"" << v.Y(p.y()) << "\" r=\"5\" fill=\""
      << PriorityColour(m.priority) << "\" stroke=\"#ffffff\" stroke-width=\"1\"><title>"
      << Fixed(m.t, 2) << " s: " << EscapeHtml(m.text) << "</title></circle>\n";
  }
  // The wheelchair's stops where each began.
  bool stopped = false;
  for (const auto& c : walk.commands) {
    if (c.stop && !stopped && !walk.trajectory.empty()) {
      const PoseSample& ps = PoseAt(walk.trajectory, c.t);
      o << "<rect x=\"" << v.X(ps.position_W.x()) - 4 << "\" y=\"" << v.Y(ps.position_W.y()) - 4
        << "\" width=\"8\" height=\"8\" fill=\"#d62020\"><title>" << Fixed(c.t, 2) << " s: STOP, "
        << EscapeHtml(c.reason) << "</title></rect>\n";
    }
    stopped = c.stop;
  }
  o << "</svg>\n";
  return o.str();
}

std::string TimelineSvg(const ReportInput& in) {
  const LoopResult& walk = *in.walk;
  double t1 = 1;
  if (!walk.trajectory.empty()) t1 = std::max(t1, walk.trajectory.back().t);
  if (!walk.commands.empty()) t1 = std::max(t1, walk.commands.back().t);
  constexpr int kW = 940, kLeft = 50, kRight = 10, kPlotTop = 10, kPlotH = 120, kMsgY = 150,
                kStatusY = 175, kAxisY = 200, kH = 215;
  double vmax = 0.5;
  std::vector<std::pair<double, double>> speed;  // t, m/s over 0.3 s
  for (const auto& p : walk.trajectory) {
    speed.emplace_back(p.t, SpeedAt(walk.trajectory, p.t));
    vmax = std::max(vmax, speed.back().second);
  }
  vmax = std::ceil(vmax * 2) / 2;
  auto X = [&](double t) { return kLeft + (kW - kLeft - kRight) * t / t1; };
  auto Yv = [&](double s) { return kPlotTop + kPlotH * (1 - std::min(s, vmax) / vmax); };
  std::ostringstream o;
  o << std::fixed << std::setprecision(1);
  int warnings = 0, dangers = 0, blind = 0;
  for (const auto& m : walk.messages) {
    warnings += m.priority == feedback::Priority::kWarning;
    dangers += m.priority == feedback::Priority::kDanger;
  }
  for (const auto& f : in.status) blind += !f.valid;
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" role=\"img\" aria-labelledby=\"tl-title "
       "tl-desc\" width=\""
    << kW << "\" height=\"" << kH << "\" viewBox=\"0 0 " << kW << " " << kH
    << "\">\n<title id=\"tl-title\">Timeline of the walk</title>\n<desc id=\"tl-desc\">"
    << "Speed over " << Fixed(t1, 1) << " s (at most " << Fixed(vmax, 1) << " m/s), "
    << walk.messages.size() << " messages (" << warnings << " warnings, " << dangers
    << " dangers), " << blind << " frames in which the stack could not see.</desc>\n"
    << "<rect width=\"100%\" height=\"100%\" fill=\"#ffffff\"/>\n";
  // Axes and labels.
  o << "<g font-family=\"sans-serif\" font-size=\"11\" fill=\"#333\">"
    << "<text x=\"2\" y=\"" << kPlotTop + 10 << "\">" << Fixed(vmax, 1) << " m/s</text>"
    << "<text x=\"2\" y=\"" << kPlotTop + kPlotH << "\">0</text>"
    << "<text x=\"2\" y=\"" << kMsgY + 4 << "\">said</text>"
    << "<text x=\"2\" y=\"" << kStatusY + 4 << "\">stack</text>";
  const double tick = t1 > 120 ? 30 : t1 > 40 ? 10 : 5;
  for (double t = 0; t <= t1 + 1e-9; t += tick)
    o << "<text x=\"" << X(t) - 6 << "\" y=\"" << kAxisY + 12 << "\">" << Fixed(t, 0)
      << "</text><line x1=\"" << X(t) << "\" y1=\"" << kPlotTop << "\" x2=\"" << X(t) << "\" y2=\""
      << kAxisY << "\" stroke=\"#ddd\"/>";
  o << "<text x=\"" << kW - 60 << "\" y=\"" << kAxisY + 12 << "\">time (s)</text></g>\n";
  o << "<line x1=\"" << kLeft << "\" y1=\"" << kPlotTop + kPlotH << "\" x2=\"" << kW - kRight
    << "\" y2=\"" << kPlotTop + kPlotH << "\" stroke=\"#999\"/>\n";
  // The wheelchair's speed limit (capped at the plot's top), then the speed.
  if (!walk.commands.empty()) {
    o << "<polyline fill=\"none\" stroke=\"#f08c00\" stroke-width=\"1.5\" points=\"";
    double last = -1;
    for (const auto& c : walk.commands) {
      if (last >= 0) o << X(c.t) << "," << Yv(last) << " ";
      o << X(c.t) << "," << Yv(c.speed_limit) << " ";
      last = c.speed_limit;
    }
    o << "\"><title>the advisor's speed limit</title></polyline>\n";
  }
  if (!speed.empty()) {
    o << "<polyline fill=\"none\" stroke=\"#1b7f3a\" stroke-width=\"2\" points=\"";
    const size_t step = std::max<size_t>(1, speed.size() / 900);
    for (size_t i = 0; i < speed.size(); i += step)
      o << X(speed[i].first) << "," << Yv(speed[i].second) << " ";
    o << "\"><title>speed</title></polyline>\n";
  }
  // Messages as marks on their own row; frames the stack could not see in red below.
  for (const auto& m : walk.messages) {
    o << "<rect x=\"" << X(m.t) - 2 << "\" y=\"" << kMsgY - 8 << "\" width=\"4\" height=\"16\" "
      << "fill=\"" << PriorityColour(m.priority) << "\"><title>" << Fixed(m.t, 2)
      << " s: " << EscapeHtml(m.text) << "</title></rect>\n";
  }
  for (size_t i = 0; i < in.status.size();) {
    if (in.status[i].valid) {
      ++i;
      continue;
    }
    size_t j = i;
    while (j + 1 < in.status.size() && !in.status[j + 1].valid) ++j;
    o << "<rect x=\"" << X(in.status[i].t) << "\" y=\"" << kStatusY - 6 << "\" width=\""
      << std::max(2.0, X(in.status[j].t) - X(in.status[i].t)) << "\" height=\"12\" "
      << "fill=\"#d62020\"><title>" << Fixed(in.status[i].t, 2) << "-" << Fixed(in.status[j].t, 2)
      << " s: cannot see</title></rect>\n";
    i = j + 1;
  }
  if (!in.status.empty() && blind == 0) {
    o << "<rect x=\"" << kLeft << "\" y=\"" << kStatusY - 2 << "\" width=\"" << kW - kLeft - kRight
      << "\" height=\"4\" fill=\"#9ccf9c\"><title>the stack saw in every "
      << "frame</title></rect>\n";
  }
  o << "</svg>\n";
  return o.str();
}

std::string RunReportHtml(const ReportInput& in) {
  const LoopResult& walk = *in.walk;
  int warnings = 0, dangers = 0;
  for (const auto& m : walk.messages) {
    warnings += m.priority == feedback::Priority::kWarning;
    dangers += m.priority == feedback::Priority::kDanger;
  }
  auto swatch = [](const char* colour, const std::string& what) {
    return std::string("<li><span class=sw style=\"background:") + colour + "\"></span>" + what +
           "</li>";
  };
  std::ostringstream h;
  h << "<!doctype html><html lang=en><head><meta charset=utf-8><title>wayfind run "
    << EscapeHtml(in.title) << "</title><style>body{font-family:sans-serif;max-width:980px}"
    << "figure{display:inline-block;margin:4px;vertical-align:top}figure img{height:180px}"
    << "figcaption{font-size:12px;max-width:260px}.sw{display:inline-block;width:12px;"
    << "height:12px;margin-right:4px;border:1px solid #888}ul.legend{list-style:none;padding:0;"
    << "columns:3;font-size:13px}td,th{padding:3px 6px}</style></head><body>\n"
    << "<h1>wayfind run: " << EscapeHtml(in.title) << "</h1>\n<p>" << walk.frames << " frames ("
    << Fixed(in.frames_per_s, 0) << " frames/s), " << walk.messages.size()
    << " messages: " << warnings << " warnings and " << dangers << " dangers; " << walk.collisions
    << " collisions, " << walk.falls << " falls; goal "
    << (walk.goal_reached ? "reached" : "not reached") << ".</p>\n";
  if (in.audio) h << "<p><audio controls src=\"audio.wav\"></audio> (what was heard)</p>\n";
  h << "<h2>Map</h2>\n"
    << MapSvg(in) << "<ul class=legend>" << swatch("#e8e8e8", "floor") << swatch("#f6dd9a", "ramp")
    << swatch("#e2c4ec", "stairs") << swatch("#b9dcb0", "rough ground")
    << swatch("#555555", "wall, door") << swatch("#8b1a1a", "obstacle")
    << swatch("#1b7f3a", "path walked (dot: start, square: end)")
    << swatch("#2a6fdb", "message: news") << swatch("#f08c00", "message: warning")
    << swatch("#d62020", "message: danger; drop-off; wheelchair stop (square)")
    << swatch("#b03cc8", "hazard: stairs") << swatch("#e0a000", "hazard: ramp")
    << swatch("#c8b400", "hazard: bump") << "</ul>\n<p>Seen from above, x to the right. Hover "
    << "a mark for what was said there, a hazard for what it is; a dashed outline is a person "
       "walking, where it starts.</p>\n";
  h << "<h2>Timeline</h2>\n"
    << TimelineSvg(in) << "<ul class=legend>" << swatch("#1b7f3a", "speed")
    << swatch("#f08c00", "wheelchair's speed limit") << swatch("#2a6fdb", "news")
    << swatch("#f08c00", "warning") << swatch("#d62020", "danger; stack cannot see") << "</ul>\n";
  if (const GuidanceScore* g = in.guidance) {
    h << "<h2>Guidance score</h2>\n<p>Each message about stairs, a ramp, a drop-off, an "
         "obstacle or a bump, checked against the scene's truth where it was said.</p>\n"
      << "<table border=1><tr><th>hazards in the path</th><th>missed</th>"
         "<th>told under 1.5 s before</th><th>messages judged</th><th>true</th>"
         "<th>false alarms</th><th>wrong details</th><th>wrong side</th>"
         "<th>contradictions</th><th>overlapping speech (s)</th><th>shortest lead (s)</th>"
         "</tr>\n<tr><td>"
      << g->hazards.size() << "</td><td>" << g->missed_hazards << "</td><td>" << g->late_hazards
      << "</td><td>" << g->scored_messages << "</td><td>" << g->true_messages << "</td><td>"
      << g->false_alarms << "</td><td>" << g->wrong_details << "</td><td>" << g->wrong_side
      << "</td><td>" << g->contradictions << "</td><td>" << Fixed(g->overlapping_speech_s, 1)
      << "</td><td>"
      << (g->lead_time_s_min < 0 ? std::string("none") : Fixed(g->lead_time_s_min, 1))
      << "</td></tr></table>\n<ul>\n";
    for (const auto& hz : g->hazards) {
      h << "<li>" << EscapeHtml(hz.what) << ": "
        << (hz.missed ? "<b>missed</b>" : "told at " + Fixed(hz.t_announced, 2) + " s")
        << (hz.reached ? ", reached at " : ", nearest at ") << Fixed(hz.t_reached, 2) << " s"
        << (hz.late ? " (<b>late</b>)" : "")
        << (hz.contradictions ? ", " + std::to_string(hz.contradictions) + " contradictions" : "")
        << "</li>\n";
    }
    h << "</ul>\n";
  }
  if (const WheelchairScore* w = in.wheelchair) {
    h << "<h2>Wheelchair score</h2>\n<table border=1><tr><th>command changes</th>"
         "<th>a second</th><th>STOP-go-STOP within 0.5 s</th><th>bumps crossed fast</th>"
         "<th>ramps entered fast</th><th>slow-downs (for nothing)</th></tr>\n<tr><td>"
      << w->command_changes << "</td><td>" << Fixed(w->changes_per_s, 2) << "</td><td>"
      << w->stop_go_stop_fast << "</td><td>" << w->bumps_crossed_fast << " of " << w->bumps_crossed
      << "</td><td>" << w->ramps_entered_fast << " of " << w->ramps_entered << "</td><td>"
      << w->slow_downs << " (" << w->false_slow_downs << ")</td></tr></table>\n"
      << "<h2>Wheelchair commands</h2>\n<p>Each change of the command (go or STOP, or its "
         "reason).</p><ul>\n";
    std::string last;
    bool last_stop = false;
    int shown = 0, hidden = 0;
    for (const auto& c : walk.commands) {
      const std::string gist = feedback::ReasonGist(c.reason);
      if (!last.empty() && gist == last && c.stop == last_stop) continue;
      last = gist;
      last_stop = c.stop;
      if (++shown > 200) {
        ++hidden;
        continue;
      }
      feedback::WheelchairCommand wc;
      wc.stop = c.stop;
      wc.speed_limit_mps = c.speed_limit;
      wc.reason = c.reason;
      h << "<li>" << EscapeHtml(feedback::CommandLine(c.t, wc)) << "</li>\n";
    }
    if (hidden) h << "<li>... and " << hidden << " more changes</li>\n";
    h << "</ul>\n";
  }
  if (!walk.messages.empty()) {
    // A sentence said again and again (the same words and verdict, nothing else between) is
    // one line with its count; at most 300 lines.
    const GuidanceScore* g = in.guidance;
    auto verdict = [&](size_t i) -> std::string {
      if (!g || i >= g->verdicts.size() || g->verdicts[i].verdict == "not_scored") return "";
      const auto& v = g->verdicts[i];
      return " &mdash; " +
             (v.verdict == "true" ? std::string("true") : "<b>" + v.verdict + "</b>") +
             (v.why.empty() ? "" : ": " + EscapeHtml(v.why));
    };
    h << "<h2>Feedback</h2>\n<ul>\n";
    int lines = 0, hidden = 0;
    for (size_t i = 0; i < walk.messages.size();) {
      const std::string v = verdict(i);
      size_t j = i + 1;
      while (j < walk.messages.size() && walk.messages[j].text == walk.messages[i].text &&
             walk.messages[j].priority == walk.messages[i].priority && verdict(j) == v)
        ++j;
      if (++lines > 300) {
        hidden += static_cast<int>(j - i);
      } else {
        h << "<li>" << EscapeHtml(feedback::ConsoleLine(walk.messages[i]));
        if (j - i > 1)
          h << " (said " << j - i << " times, the last at " << Fixed(walk.messages[j - 1].t, 2)
            << " s)";
        h << v << "</li>\n";
      }
      i = j;
    }
    if (hidden) h << "<li>... and " << hidden << " more messages</li>\n";
    h << "</ul>\n";
  }
  h << "<h2>Key moments</h2>\n<p>The start, every warning and danger, stairs near, a stop "
       "of the wheelchair, frames the stack could not see, and a picture now and then.</p>\n"
    << "<ul class=legend>" << swatch("#78c850", "floor") << swatch("#466edc", "wall")
    << swatch("#c8c8c8", "ceiling") << swatch("#f0a028", "ramp") << swatch("#e63cc8", "tread")
    << swatch("#962878", "riser") << swatch("#dc2828", "obstacle") << swatch("#fae614", "bump")
    << swatch("#000000", "no class") << "</ul>\n";
  struct Kind {
    const char* suffix;
    const char* caption;
  };
  static const Kind kKinds[] = {
      {"_color", "What the camera saw (colour; the depth image where no colour was rendered)."},
      {"_depth", "Depth: blue near (0.4 m) through green to red far (5 m); black, no reading."},
      {"_labels", "What the stack made of each pixel (colours above)."},
      {"_grid",
       "Drivability from above, ahead up, 4 m wide: light blue floor, yellow ramp, orange "
       "bump, dark red obstacle, dark blue unknown."},
      {"_smooth",
       "Smoothness over the floor: UPD, VAR and DNV (blue smooth to red rough) and rough "
       "ground (magenta; green smooth)."}};
  for (const auto& m : in.moments) {
    h << "<h3>" << Fixed(m.t, 2) << " s: " << EscapeHtml(m.why) << "</h3>\n";
    for (const auto& k : kKinds) {
      const std::string file = "images/" + m.prefix + k.suffix + ".png";
      std::error_code ec;
      if (!fs::exists(fs::path(in.out_dir) / file, ec)) continue;
      h << "<figure><img src=\"" << file << "\" alt=\"" << EscapeHtml(k.caption) << " At "
        << Fixed(m.t, 2) << " s.\"><figcaption>" << k.caption << "</figcaption></figure>";
    }
    h << "\n";
  }
  h << "</body></html>\n";
  return h.str();
}

}  // namespace wayfind::apps

// The HTML report of `wayfind run`: what happened, at a glance and for a screen reader.
// A top-down map of the scene (floor plan from its truth, the walked path, the hazards, each
// message where it was said coloured by priority, the wheelchair's stops), a timeline (speed,
// the wheelchair's limit, messages, frames the stack could not see), the guidance or
// wheelchair score, the feedback, and key moments with captioned pictures and legends.
// World frame W (REP-103: x forward along the scene, y left, z up), metres and seconds.
#pragma once

#include <string>
#include <vector>

#include "guidance.h"
#include "loop.h"
#include "wayfind/scenes/scene.h"

namespace wayfind::apps {

/// A moment with pictures: images/<prefix>_{color,depth,labels,grid,smooth}.png (those that
/// exist are shown).
struct ReportMoment {
  double t = 0;
  std::string why, prefix;
};

/// The stack's verdict per frame: whether it could see.
struct FrameStatus {
  double t = 0;
  bool valid = true;
};

struct ReportInput {
  std::string title;  // the scenario's name
  const scenes::Scene* scene = nullptr;
  const LoopResult* walk = nullptr;
  const GuidanceScore* guidance = nullptr;      // pedestrian walks
  const WheelchairScore* wheelchair = nullptr;  // wheelchair drives
  std::vector<ReportMoment> moments;
  std::vector<FrameStatus> status;
  std::string out_dir;  // where images/ is, to show only the pictures that exist
  bool audio = false;
  double frames_per_s = 0;
};

std::string EscapeHtml(const std::string& in);
/// An inline SVG of the scene seen from above, with its title and description for alt text.
std::string MapSvg(const ReportInput& in);
/// An inline SVG of the walk against time.
std::string TimelineSvg(const ReportInput& in);
/// The whole page.
std::string RunReportHtml(const ReportInput& in);

}  // namespace wayfind::apps

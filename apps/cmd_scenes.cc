#include <filesystem>
#include <iostream>

#include "commands.h"
#include "wayfind/scenes/scene.h"
#include "wayfind/sim/scenario.h"

namespace wayfind::apps {
namespace {
int g_exit = 0;
}
void SetExitCode(int code) { g_exit = code; }
int ExitCode() { return g_exit; }

void RegisterScenes(CLI::App& app) {
  auto* scenes = app.add_subcommand("scenes", "List, check and export scene files");
  scenes->require_subcommand(1);

  auto* list = scenes->add_subcommand("list", "List the bundled scenes and scenarios");
  list->callback([] {
    const std::string dir = scenes::BundledSceneDir();
    if (dir.empty()) {
      std::cerr << "error: bundled scene directory not found (set WAYFIND_SCENE_DIR)\n";
      SetExitCode(3);
      return;
    }
    std::cout << "bundled scenes in " << dir << ":\n";
    for (const auto& name : scenes::ListBundledScenes()) {
      try {
        const auto s = scenes::LoadScene(scenes::ResolveScene(name));
        std::cout << "  " << name << " - " << s.description << "\n";
      } catch (const scenes::SceneError& e) {
        std::cout << "  " << name << " - INVALID: " << e.what() << "\n";
        SetExitCode(1);
      }
    }
    std::cout << "bundled scenarios (for run and dataset) in " << dir << "/scenarios:\n";
    for (const auto& name : sim::ListBundledScenarios()) std::cout << "  " << name << "\n";
  });

  static std::vector<std::string> check_files;
  auto* check = scenes->add_subcommand("check", "Parse, validate and summarise scene files");
  check
      ->add_option("FILE", check_files,
                   "Scene files or bundled scene names; 'all' for every bundled scene")
      ->required();
  check->callback([] {
    std::vector<std::string> files;
    for (const auto& f : check_files) {
      if (f == "all") {
        for (const auto& n : scenes::ListBundledScenes()) files.push_back(n);
      } else {
        files.push_back(f);
      }
    }
    for (const auto& f : files) {
      try {
        const auto s = scenes::LoadScene(scenes::ResolveScene(f));
        std::cout << scenes::Summarize(s);
      } catch (const scenes::SceneError& e) {
        std::cerr << "error: " << e.what() << "\n";
        SetExitCode(1);
      }
    }
  });

  static std::string export_file, export_obj;
  auto* exp =
      scenes->add_subcommand("export", "Export a scene's triangles as OBJ (classes as materials)");
  exp->add_option("FILE", export_file, "Scene file or bundled scene name")->required();
  exp->add_option("--obj", export_obj, "Output OBJ path (an .mtl is written beside it)")
      ->required();
  exp->callback([] {
    try {
      const auto s = scenes::LoadScene(scenes::ResolveScene(export_file));
      scenes::ExportObj(s, export_obj);
      std::cout << "wrote " << export_obj << ": " << s.triangles.size() << " triangles\n";
    } catch (const scenes::SceneError& e) {
      std::cerr << "error: " << e.what() << "\n";
      SetExitCode(1);
    } catch (const std::exception& e) {
      std::cerr << "error: " << e.what() << "\n";
      SetExitCode(3);
    }
  });
}

}  // namespace wayfind::apps

#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "commands.h"
#include "wayfind/scenes/families.h"
#include "wayfind/scenes/scene.h"
#include "wayfind/sensors/safe_io.h"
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
  static bool only_scenarios = false, only_scenes = false;
  list->add_flag(
      "--scenarios", only_scenarios,
      "Only the bundled scenarios' names, one a line (what run, dataset and sweep take)");
  list->add_flag("--scenes", only_scenes, "Only the bundled scenes' names, one a line");
  list->callback([] {
    if (only_scenarios || only_scenes) {
      for (const auto& name :
           only_scenarios ? sim::ListBundledScenarios() : scenes::ListBundledScenes())
        std::cout << name << "\n";
      return;
    }
    const std::string dir = scenes::BundledSceneDir();
    if (dir.empty()) {
      std::cerr << "error: bundled scene directory not found (set WAYFIND_SCENE_DIR)\n";
      SetExitCode(3);
      return;
    }
    if (only_scenarios || only_scenes) {
      for (const auto& name :
           only_scenarios ? sim::ListBundledScenarios() : scenes::ListBundledScenes())
        std::cout << name << "\n";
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
        std::istringstream lines(e.what());  // one error a line
        for (std::string l; std::getline(lines, l);) std::cerr << "error: " << l << "\n";
        SetExitCode(1);
      }
    }
  });

  static std::vector<std::string> gen_families;
  static int gen_count = 10;
  static uint64_t gen_seed = 1;
  static std::string gen_out;
  auto* gen = scenes->add_subcommand(
      "generate", "Write scene and scenario files of procedural families (seeded, reproducible)");
  gen->add_option("FAMILY", gen_families,
                  "stairs, ramps, dropoffs, clutter, junctions, mixed; 'all' for every family")
      ->required();
  gen->add_option("--count", gen_count, "Sequences per family")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  gen->add_option("--seed", gen_seed, "Seed: one family, seed and count give the same files")
      ->check(CLI::Range(uint64_t{0}, uint64_t{1} << 40))
      ->capture_default_str();
  gen->add_option("--out", gen_out,
                  "Output folder: <name>.yaml scenarios, scenes/<name>.yaml, index.txt")
      ->required();
  gen->callback([] {
    std::vector<std::string> families;
    for (const auto& f : gen_families) {
      if (f == "all") {
        for (const auto& n : scenes::FamilyNames()) families.push_back(n);
      } else {
        families.push_back(f);
      }
    }
    try {
      for (const auto& f : families) scenes::GenerateSequence(f, gen_seed, 0);  // names valid
    } catch (const std::invalid_argument& e) {
      std::cerr << "error: " << e.what() << "\n";
      SetExitCode(2);
      return;
    }
    try {
      const std::filesystem::path out(gen_out);
      std::filesystem::create_directories(out / "scenes");
      std::string index;
      int written = 0;
      for (const auto& f : families) {
        for (int i = 0; i < gen_count; ++i) {
          const auto g = scenes::GenerateSequence(f, gen_seed, i);
          // Both files are checked as the other commands will read them.
          const std::string scene_path = (out / "scenes" / (g.name + ".yaml")).string();
          scenes::LoadSceneFromString(g.scene_yaml, scene_path, (out / "scenes").string());
          sensors::AtomicFile sf(scene_path);
          sf.Write(g.scene_yaml.data(), g.scene_yaml.size());
          sf.Commit(sensors::Sync::kLater);
          const std::string scenario_path = (out / (g.name + ".yaml")).string();
          sim::LoadScenarioFromString(g.scenario_yaml, scenario_path, out.string());
          sensors::AtomicFile cf(scenario_path);
          cf.Write(g.scenario_yaml.data(), g.scenario_yaml.size());
          cf.Commit(sensors::Sync::kLater);
          index += g.summary + "\n";
          ++written;
        }
      }
      sensors::AtomicFile idx((out / "index.txt").string());
      idx.Write(index.data(), index.size());
      idx.Commit(sensors::Sync::kLater);
      sensors::SyncFileSystem(out.string());
      std::cout << "wrote " << written << " scenarios to " << gen_out
                << " (scenes in scenes/, one line per sequence in index.txt)\n";
    } catch (const scenes::SceneError& e) {
      // A generated file the loaders reject is a generator bug: say which.
      std::cerr << "error: generated file rejected: " << e.what() << "\n";
      SetExitCode(3);
    } catch (const std::exception& e) {
      std::cerr << "error: " << e.what() << "\n";
      SetExitCode(3);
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

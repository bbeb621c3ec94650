// wayfind: the command-line program. Subcommands are registered by the modules that work.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <iostream>
#include <new>
#include <string>

#include "commands.h"
#include "wayfind/sensors/safe_io.h"

int main(int argc, char** argv) {
  CLI::App app{
      "wayfind - navigation aid for blind pedestrians and smart wheelchairs from RGB-D and tilt,\n"
      "with a simulation harness (scenes, rendering, sensor noise).",
      "wayfind"};
  app.set_version_flag("--version", std::string("wayfind ") + WAYFIND_VERSION);
  app.require_subcommand(1);
  wayfind::apps::RegisterScenes(app);
  wayfind::apps::RegisterRender(app);
  wayfind::apps::RegisterDataset(app);
  wayfind::apps::RegisterEval(app);
  wayfind::apps::RegisterDetect(app);
  wayfind::apps::RegisterRun(app);
  wayfind::apps::RegisterReplay(app);
  wayfind::apps::RegisterLive(app);
  wayfind::apps::RegisterNoiseStats(app);
  wayfind::apps::RegisterSweep(app);

  // Bare `wayfind` and `wayfind help` show the help rather than an error about it.
  if (argc == 1 || (argc == 2 && std::string(argv[1]) == "help")) {
    std::cout << app.help();
    return argc == 1 ? 2 : 0;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);  // prints help, version or the parse error
    return code == 0 ? 0 : 2;      // usage errors exit 2
  } catch (const std::bad_alloc&) {
    std::cerr << "error: out of memory\n";
    return 1;
  } catch (const std::exception& e) {
    // Whatever a command did not catch itself (a file system error, a bad input deep in a
    // reader) is still an error with its reason, never an abort.
    std::cerr << "error: " << wayfind::sensors::Printable(e.what(), 2000) << "\n";
    return 1;
  }
  return wayfind::apps::ExitCode();
}

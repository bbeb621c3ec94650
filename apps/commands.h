// Subcommand registration for the wayfind program. Each Register* adds one subcommand whose
// callback runs the work and records the exit code (0 ok, 1 bad input, 2 usage, 3 runtime).
#pragma once

#include <CLI/CLI.hpp>

namespace wayfind::apps {

void RegisterScenes(CLI::App& app);
void RegisterRender(CLI::App& app);
void RegisterDataset(CLI::App& app);
void RegisterEval(CLI::App& app);
void RegisterDetect(CLI::App& app);
void RegisterRun(CLI::App& app);
void RegisterReplay(CLI::App& app);
void RegisterLive(CLI::App& app);

void SetExitCode(int code);
int ExitCode();

}  // namespace wayfind::apps

// Subcommand registration for the wayfind program. Each Register* adds one subcommand whose
// callback runs the work and records the exit code (0 ok, 1 bad input, 2 usage, 3 runtime).
#pragma once

#include <CLI/CLI.hpp>
#include <memory>
#include <string>

#include "wayfind/feedback/sinks.h"

namespace wayfind::apps {

void RegisterScenes(CLI::App& app);
void RegisterRender(CLI::App& app);
void RegisterDataset(CLI::App& app);
void RegisterEval(CLI::App& app);
void RegisterDetect(CLI::App& app);
void RegisterRun(CLI::App& app);
void RegisterReplay(CLI::App& app);
void RegisterLive(CLI::App& app);
void RegisterNoiseStats(CLI::App& app);

/// --belt DEVICE on `cmd`, into `path` (docs/belt.md).
void AddBeltOption(CLI::App* cmd, std::string& path);
/// Opens the belt at `path` into `belt` (nothing when `path` is empty). On failure prints
/// "error: <why>" and returns false; the caller exits 3.
bool OpenBelt(const std::string& path, int baud, std::unique_ptr<feedback::BeltLink>& belt);

void SetExitCode(int code);
int ExitCode();

}  // namespace wayfind::apps

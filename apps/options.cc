// Options and openings shared by several subcommands.
#include <iostream>

#include "commands.h"

namespace wayfind::apps {

void AddBeltOption(CLI::App* cmd, std::string& path) {
  cmd->add_option("--belt", path,
                  "Send the belt's patterns to this serial device, FIFO or file (docs/belt.md)");
}

bool OpenBelt(const std::string& path, int baud, std::unique_ptr<feedback::BeltLink>& belt) {
  if (path.empty()) return true;
  try {
    belt = std::make_unique<feedback::BeltLink>(path, baud);
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return false;
  }
  return true;
}

}  // namespace wayfind::apps

// Shared by the harnesses: the errors a reader may throw for bad input. Anything else that
// escapes (std::length_error, std::out_of_range, an abort, a sanitizer report) is a finding.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

namespace wayfind::fuzz {

template <typename F>
void ExpectOnlyInputErrors(F&& f) {
  try {
    f();
  } catch (const std::runtime_error&) {  // SceneError, filesystem_error, reader errors
  } catch (const std::invalid_argument&) {
  }
}

/// A scratch folder of this process, made once.
inline const std::filesystem::path& Scratch() {
  static const std::filesystem::path p = [] {
    const auto d =
        std::filesystem::temp_directory_path() / ("wayfind_fuzz_" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return p;
}

inline void WriteFile(const std::filesystem::path& p, const std::string& data) {
  std::ofstream(p, std::ios::binary | std::ios::trunc)
      .write(data.data(), static_cast<std::streamsize>(data.size()));
}

}  // namespace wayfind::fuzz

// What the harnesses share: the input as a file (the readers take paths), and the errors a
// reader may answer bad input with. Anything else (a crash, a sanitizer report, another
// exception type, a hang past libFuzzer's -timeout) is a defect.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "pipeline/scene/scene_error.h"

namespace drape::fuzz {

/// A folder of this process's own under the system's temporary folder.
inline const std::filesystem::path& work_dir() {
  static const std::filesystem::path dir = [] {
    const std::filesystem::path d =
        std::filesystem::temp_directory_path() / ("drape_fuzz_" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

/// Writes the input to `name` in work_dir() and returns its path.
inline std::string write_input(const std::uint8_t* data, std::size_t size, const std::string& name) {
  const std::filesystem::path p = work_dir() / name;
  std::ofstream(p, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(data),
                                                             static_cast<std::streamsize>(size));
  return p.string();
}

/// Runs `read`; the documented answers to bad input (SceneError, std::runtime_error,
/// std::invalid_argument, std::out_of_range, std::length_error) are fine.
template <class Read>
void expect_clean(Read&& read) {
  try {
    read();
  } catch (const SceneError&) {
  } catch (const std::runtime_error&) {
  } catch (const std::invalid_argument&) {
  } catch (const std::out_of_range&) {
  } catch (const std::length_error&) {
  }
}

}  // namespace drape::fuzz

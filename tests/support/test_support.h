// Helpers shared by the tests: temporary folders, scene files and running drape.
#pragma once

#include <filesystem>
#include <string>

namespace drape::test {

/// A fresh empty folder under the system temp dir, removed when this object dies.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

/// Writes text to dir/<scene>/scene.toml and returns that path.
std::filesystem::path write_scene(const std::filesystem::path& dir, const std::string& scene,
                                  const std::string& text);

/// Output and exit status of a shell command.
struct CommandResult {
  int exit_code = -1;
  std::string output;  ///< stdout and stderr together
};

/// Runs `drape <args>` through the shell in `cwd`.
CommandResult run_drape(const std::string& args, const std::filesystem::path& cwd);

/// The whole content of a file ("" if it cannot be read).
std::string read_text(const std::filesystem::path& path);

/// A small valid scene (a 6 x 5 sheet, 0.25 s) for tests to edit with replace_once().
std::string small_scene_text();

/// The bundled A-line skirt copied to dir/skirt (scene.toml, pattern.toml, the fabric
/// presets beside in dir/fabrics), with its front panel's trapezoid also written as a DXF
/// polyline in millimetres, dir/skirt/front.dxf. Returns the folder. kALineFrontPoints is
/// the pattern's line the DXF replaces, kALineFrontFile the line that reads the DXF.
std::filesystem::path a_line_skirt_with_dxf_front(const std::filesystem::path& dir);
inline constexpr const char* kALineFrontPoints = "points_m = [[0.0, 0.0], [0.80, 0.0], [0.585, 0.55], [0.215, 0.55]]";
inline constexpr const char* kALineFrontFile = "outline_file = \"front.dxf\"\noutline_units = \"mm\"";

/// text with the first occurrence of `from` replaced by `to`; fails the test if absent.
std::string replace_once(const std::string& text, const std::string& from, const std::string& to);

}  // namespace drape::test

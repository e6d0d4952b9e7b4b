// SceneError: an input error that names the file, the line and the key.
#pragma once

#include <stdexcept>
#include <string>

namespace drape {

/// Printed as `file:line: key: message` (without `line:` when it is unknown, 0).
class SceneError : public std::runtime_error {
 public:
  SceneError(std::string file, int line, std::string key, std::string message);
  std::string file;
  int line;
  std::string key;
  std::string message;
};

}  // namespace drape

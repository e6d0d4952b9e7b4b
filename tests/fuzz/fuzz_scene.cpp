// The scene reader on arbitrary bytes (parse_scene_text).
#include "pipeline/scene/scene.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  drape::fuzz::expect_clean([&] { drape::parse_scene_text(text, (drape::fuzz::work_dir() / "scene.toml").string()); });
  return 0;
}

// The OBJ cache-frame reader on arbitrary bytes (read_obj_frame).
#include "pipeline/cache/obj_cache.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = drape::fuzz::write_input(data, size, "frame_0001.obj");
  drape::fuzz::expect_clean([&] { drape::read_obj_frame(path); });
  return 0;
}

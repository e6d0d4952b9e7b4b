// The DXF outline reader on arbitrary bytes (import_outline), in millimetres.
#include "pipeline/io/outline_import.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = drape::fuzz::write_input(data, size, "outline.dxf");
  drape::fuzz::expect_clean([&] { drape::import_outline(path, 0.001, 0.001); });
  return 0;
}

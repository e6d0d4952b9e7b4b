// The body measurement reader (GarmentCode's YAML) on arbitrary bytes, and the waist
// height it gives.
#include "pipeline/scene/body_measurements.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = drape::fuzz::write_input(data, size, "body.yaml");
  drape::fuzz::expect_clean([&] { drape::waist_height_cm(drape::read_body_measurements(path)); });
  return 0;
}

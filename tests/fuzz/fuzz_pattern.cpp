// The pattern reader on arbitrary bytes: a garment scene whose pattern file is the input
// (fuzz_garmentcode: named pattern.json, read as GarmentCode's JSON when it starts with
// '{', as drape's TOML otherwise).
#include <string>

#include "pipeline/scene/scene.h"
#include "tests/fuzz/fuzz_support.h"

#ifndef DRAPE_FUZZ_PATTERN_FILE
#define DRAPE_FUZZ_PATTERN_FILE "pattern.toml"
#endif

namespace {
const std::string kScene = std::string(R"([garment]
pattern = ")") + DRAPE_FUZZ_PATTERN_FILE + R"("
spacing_m = 0.05

[fabric]
density_kg_m2 = 0.15
tensile_N_per_m = 5000.0
kes_shear_gf_cm_deg = 2.0
kes_bending_weft_gf_cm2_cm = 0.1
kes_bending_warp_gf_cm2_cm = 0.1

[[colliders]]
type = "dress_form"

[simulation]
integrator = "implicit_euler"
step_s = 0.004
duration_s = 0.25
)";
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  drape::fuzz::write_input(data, size, DRAPE_FUZZ_PATTERN_FILE);
  drape::fuzz::expect_clean([&] { drape::parse_scene_text(kScene, (drape::fuzz::work_dir() / "scene.toml").string()); });
  return 0;
}

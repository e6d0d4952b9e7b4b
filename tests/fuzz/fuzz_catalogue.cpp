// The catalogue manifest reader on arbitrary bytes (load_catalogue); the files a manifest
// may name (a scene, a fabric) exist beside it.
#include "pipeline/jobs/catalogue.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const bool files = [] {
    const std::string fabric = "[fabric]\ndensity_kg_m2 = 0.15\ntensile_N_per_m = 5000.0\nkes_shear_gf_cm_deg = 2.0\n"
                               "kes_bending_weft_gf_cm2_cm = 0.1\nkes_bending_warp_gf_cm2_cm = 0.1\n";
    drape::fuzz::write_input(reinterpret_cast<const std::uint8_t*>(fabric.data()), fabric.size(), "denim.toml");
    const std::string scene = "[cloth]\nwidth_m = 0.5\nheight_m = 0.4\nparticles_weft = 6\nparticles_warp = 5\n"
                              "[fabric]\npreset = \"denim\"\n[simulation]\nintegrator = \"leapfrog\"\nstep_s = 2e-4\n"
                              "duration_s = 0.25\n";
    drape::fuzz::write_input(reinterpret_cast<const std::uint8_t*>(scene.data()), scene.size(), "scene.toml");
    return true;
  }();
  (void)files;
  const std::string path = drape::fuzz::write_input(data, size, "catalogue.toml");
  drape::fuzz::expect_clean([&] { drape::load_catalogue(path, (drape::fuzz::work_dir() / "out").string()); });
  return 0;
}

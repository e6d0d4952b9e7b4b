// The DXF-AAMA / ASTM pattern reader on arbitrary bytes (read_aama in millimetres, and
// each piece's outline of its sew and cut lines).
#include "pipeline/io/aama_import.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = drape::fuzz::write_input(data, size, "pattern.dxf");
  drape::fuzz::expect_clean([&] {
    const drape::AamaStyle s = drape::read_aama(path, 0.001);
    for (const drape::AamaPiece& p : s.pieces) {
      for (bool sew : {false, true}) {
        if (sew && p.sew_m.empty()) continue;
        const drape::AamaOutline o = drape::aama_outline(p, sew);
        drape::aama_edge_lengths(o);
        drape::aama_piece_svg(p, o);
      }
    }
  });
  return 0;
}

// `drape stretch-study`: the seed's Table 1 kind of table (stretch of a hanging sheet
// against its stiffness), as Markdown, CSV and a PNG plot.
#pragma once

#include <string>
#include <vector>

#include "pipeline/scene/scene.h"

namespace drape {

struct StretchStudyOptions {
  std::vector<Real> tensile_N_per_m;  ///< tensile stiffness of each run (weft and warp alike)
  bool quiet = false;
  std::string output_dir;             ///< overrides the scene's output folder when not empty
};

/// One run of the study: the stretch metrics of the final frame.
struct StretchRow {
  Real tensile_N_per_m = 0;
  Real max_pct = 0, mean_pct = 0, max_vertical_pct = 0, max_horizontal_pct = 0;
};

/// Simulates the scene once per stiffness (all of the scene's duration, no caches) and
/// writes `<output>/stretch_study/table.md`, `table.csv` and `stretch.png`, each
/// atomically. Returns the rows. Throws std::invalid_argument for an empty or
/// non-positive list, DivergenceError when a run diverges.
std::vector<StretchRow> run_stretch_study(const SceneDesc& scene, const StretchStudyOptions& options);

}  // namespace drape

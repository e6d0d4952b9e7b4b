// Turns a SceneDesc into a Simulator with exactly the components the scene names.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "pipeline/scene/bodies.h"
#include "pipeline/scene/scene.h"
#include "sim/assembly/assembly.h"
#include "sim/simulator.h"

namespace drape {

/// Builds the model, the forces (springs of each existing link family; gravity and air
/// drag only when the scene has them, as the scene gives them, and for a garment with
/// seams an air drag force, of 0 when the scene has none, that its first stage sets:
/// Assembly, with assembly_settings()), the colliders and the integrator. The energy
/// divergence limit is the scene's whole energy budget: M |g| times the diagonal of the
/// box holding the cloth and colliders, plus 1 J.
std::unique_ptr<Simulator> build_simulation(const SceneDesc& scene);

/// A garment scene's two stages as its [assembly] and the scene's fields give them: stage
/// 1's gravity scale, drag and friction scale, the stitch and weld gaps, stage 2's gravity
/// and drag.
AssemblySettings assembly_settings(const SceneDesc& scene);

/// A garment scene's panels meshed as [garment] asks (the Coons grid or the uniform
/// grid). Throws std::invalid_argument naming the pattern file and the panel when an
/// outline cannot be meshed.
std::vector<PanelGrid> garment_grids(const SceneDesc& scene);

/// A panel's placement "around" a body part: a vertical cylinder through the dress
/// form's axis, its radius the form's widest reach at the part's level plus the
/// clearance, the pattern's pattern_y_m at that level and the panel's middle (of its x
/// extent) at centre_deg. Throws std::invalid_argument when the scene has no dress form.
PanelPlacement placement_around(const SceneDesc& scene, const PanelDesc& panel);

/// The integrator settings a scene gives (Merson's tolerance, the CG stop), and for the
/// implicit methods whether the bending goes in the matrix: [simulation] bending, "auto"
/// deciding by explicit_bending_stable(model, h_s) at the run's step h_s.
IntegratorOptions integrator_options(const SceneDesc& scene, const ClothModel& model, Real h_s);

}  // namespace drape

// Fabric: the material of a panel in SI units, as the link springs use it.
#pragma once

#include "sim/core/types.h"

namespace drape {

/// Material constants of a panel. For now each family's value is the spring constant
/// of every link of that family; the calibration from measured fabric properties
/// (tensile, shear and bending rigidity) to these constants is sim/fabric's next step.
struct Fabric {
  Real density_kg_m2 = 0.15;        ///< areal density, kg/m^2
  Real stretch_N_per_m = 1000;      ///< spring constant of the 4 stretch links, N/m
  Real shear_N_per_m = 100;         ///< spring constant of the 4 shear (diagonal) links, N/m
  Real bend_N_per_m = 10;           ///< spring constant of the 4 bend (second) links, N/m
  Real damping_N_s_per_m = 0.01;    ///< dashpot along every link, N.s/m
};

}  // namespace drape

// Body meshes from files (assimp: OBJ, STL, PLY, glTF/GLB, FBX, COLLADA, DXF, ...), in
// metres, placed by the scene, repaired for contact.
#pragma once

#include <stdexcept>
#include <string>

#include "sim/collision/triangle_mesh.h"

namespace drape {

/// Where a body goes: the file's unit, then scale, rotation (degrees about x, y, z,
/// applied as R = Rz Ry Rx) and translation.
struct BodyPlacement {
  Real unit_m = 1;           ///< metres per file unit (1 m, 0.01 cm, 0.001 mm)
  Real scale = 1;            ///< dimensionless
  Vec3 rotation_deg = Vec3::Zero();
  Vec3 translation_m = Vec3::Zero();
};

/// The loaded mesh and what repair_mesh() did to it.
struct ImportedBody {
  TriangleMesh mesh;
  MeshRepair repair;
};

/// Reads every triangle of every mesh in the file (polygons triangulated, points and
/// lines ignored, the transforms of nodes below the root applied; the root's, where
/// importers put an up-axis conversion, left out, so coordinates are the file's own),
/// places it and repairs it (vertices within 1e-6 m merged). Throws std::runtime_error naming the file when it cannot be read or
/// holds no triangles.
ImportedBody import_body(const std::string& path, const BodyPlacement& placement);

/// Metres per unit for "m", "cm", "mm"; throws std::invalid_argument otherwise.
inline Real unit_in_metres(const std::string& unit) {
  if (unit == "m") return 1;
  if (unit == "cm") return 0.01;
  if (unit == "mm") return 0.001;
  throw std::invalid_argument("expected \"m\", \"cm\" or \"mm\", got \"" + unit + "\"");
}

}  // namespace drape

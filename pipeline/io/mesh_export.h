// Exports of a cached garment frame for CAD and 3D tools: OBJ, DXF (3DFACE and LINE, mm),
// binary glTF and FBX (through assimp).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "pipeline/cache/obj_cache.h"

namespace drape {

/// The formats export_mesh() writes.
std::vector<std::string> export_formats();

/// Writes `frame` (positions in m, triangles, rest-layout UVs in m, groups) to `out`:
/// - "obj": the cache's own OBJ (metres, UVs in metres of the pattern, a group per panel,
///   a group of `l` polylines per seam: its two sides);
/// - "dxf": AutoCAD R12 ASCII DXF, one 3DFACE entity per triangle (its fourth corner
///   repeating the third), in millimetres, z up (a scene's (x, y, z) with y up goes to
///   (x, -z, y)), each panel on a layer of its name (the seed's route to AutoCAD), and
///   each seam's sides as LINE entities on a layer of the seam's name;
/// - "glb" (binary glTF 2.0, one self-contained file) and "fbx" (ASCII FBX 7.4: assimp
///   5.2.5's binary FBX writer makes files its own reader rejects): through assimp's
///   exporters, in metres, y up, one mesh per panel with its UVs (no seam lines).
/// The file is written atomically. Throws std::invalid_argument for an unknown format
/// and std::runtime_error naming the file when writing fails.
void export_mesh(const MeshFrame& frame, const std::string& format, const std::filesystem::path& out);

}  // namespace drape

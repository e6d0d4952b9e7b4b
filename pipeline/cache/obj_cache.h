// Per-frame OBJ caches: positions, normals, rest-layout texture coordinates, triangles.
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "sim/core/types.h"

namespace drape {

/// One frame of a cached mesh. N vertices, T triangles.
struct MeshFrame {
  Matrix3X positions_m;                      ///< 3 x N, m
  Matrix3X normals;                          ///< 3 x N unit normals (may be empty: 3 x 0)
  Eigen::Matrix<Real, 2, Eigen::Dynamic> uv_m;  ///< 2 x N rest-layout coordinates, m
  Eigen::Matrix<Index, 3, Eigen::Dynamic> triangles;  ///< 3 x T zero-based vertex indices
  /// Named groups (a garment's panels): each name and its first triangle, increasing;
  /// a group runs to the next one's first triangle. Empty: no `g` lines.
  std::vector<std::pair<std::string, Index>> groups;
  /// Named polylines (a garment's seams: the particles along each side), written after
  /// the faces, each name's lines as `l` elements in a `g name` group of their own.
  struct Lines {
    std::string name;
    std::vector<std::vector<Index>> polylines;  ///< zero-based vertex indices, 2 or more each
  };
  std::vector<Lines> lines;
};

/// Area-weighted vertex normals of a triangle mesh (3 x N, unit length; zero for
/// vertices on no triangle or only on degenerate ones).
Matrix3X vertex_normals(const Matrix3X& positions_m,
                        const Eigen::Matrix<Index, 3, Eigen::Dynamic>& triangles);

/// The OBJ text of a frame: `v` with 9 significant digits, `vn` with 6, `vt` with 9,
/// faces `f a/a/a ...` (1-based), each group's faces after its `g name` line, then the
/// named polylines (`g name`, `l a b ...`, 1-based). `comment`
/// goes on the first line after "# ".
std::string format_obj(const MeshFrame& frame, const std::string& comment);

/// Writes format_obj() atomically to `path` (see write_file_atomic).
void write_obj_frame(const std::filesystem::path& path, const MeshFrame& frame,
                     const std::string& comment);

/// Reads a cache frame with tinyobjloader (double precision). Throws std::runtime_error
/// naming the file on a missing or malformed file, or one whose vertices carry
/// different position, normal and texture indices (not a drape cache).
MeshFrame read_obj_frame(const std::filesystem::path& path);

}  // namespace drape

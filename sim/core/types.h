// Basic numeric types shared by every part of sim/.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>

namespace drape {

/// Scalar type of the simulation; SI units throughout (m, kg, s, N).
using Real = double;
using Vec3 = Eigen::Matrix<Real, 3, 1>;
using Mat3 = Eigen::Matrix<Real, 3, 3>;
/// 3 x N matrix: one column per particle (positions in m, velocities in m/s, ...).
using Matrix3X = Eigen::Matrix<Real, 3, Eigen::Dynamic>;
using VectorX = Eigen::Matrix<Real, Eigen::Dynamic, 1>;
using Index = std::int32_t;

}  // namespace drape

// Image-based ambient light: an equirectangular HDR environment and the spherical-harmonic
// irradiance the renderer lights surfaces with.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "render/image/vec3f.h"

namespace drape::render {

/// An equirectangular environment: linear radiance, rows from the zenith (+y) down to the
/// nadir, columns around +y. Column u (0..1 across the image) and row v (0..1 down) look
/// along d = (sin t sin p, cos t, sin t cos p) with t = pi v (from +y) and p = 2 pi (u - 1/2):
/// the image's centre is +z (towards a front camera), its left quarter -x.
struct Environment {
  int width = 0, height = 0;
  std::vector<float> rgb;  ///< 3 floats a pixel, row by row
};

/// Reads a Radiance RGBE (.hdr) file through stb_image. Throws std::runtime_error naming
/// the file when it cannot be read, is not an HDR image or is not about 2:1 (equirectangular).
Environment read_hdr_file(const std::string& path);

/// The bundled studio (scenes/environments/studio.hdr, compiled in): a 128 x 64 grey
/// room with an overhead diffuser and soft boxes where the studio lights stand.
const Environment& studio_environment();

/// The irradiance an environment gives a surface of normal n, divided by pi (what an
/// albedo multiplies: a uniform environment of radiance L gives L), as its 9-term
/// spherical-harmonic approximation (Ramamoorthi and Hanrahan, "An Efficient Representation
/// for Irradiance Environment Maps", SIGGRAPH 2001): coefficients[k] times basis k at n.
struct IrradianceSH {
  std::array<Vec3f, 9> coefficients;  ///< in the order of sh_basis(); all zero: no environment
  IrradianceSH() {
    for (Vec3f& c : coefficients) c.setZero();  // Eigen leaves its vectors uninitialised
  }
  Vec3f at(const Vec3f& n) const;
};

/// The 9 real spherical harmonics of bands 0-2 at the unit vector n: 0.282095; 0.488603 y,
/// z, x; 1.092548 xy, yz; 0.315392 (3 z^2 - 1); 1.092548 xz; 0.546274 (x^2 - y^2).
std::array<float, 9> sh_basis(const Vec3f& n);

/// The environment projected on the harmonics (each pixel weighted by its solid angle),
/// turned by rotation_deg about +y (positive: counter-clockwise seen from above) and scaled
/// by intensity, then convolved with the clamped cosine (bands times pi, 2 pi / 3, pi / 4)
/// and divided by pi.
IrradianceSH irradiance_sh(const Environment& env, float rotation_deg = 0, float intensity = 1);

}  // namespace drape::render

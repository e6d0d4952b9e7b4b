#include "render/image/environment.h"

#include <cmath>
#include <stdexcept>

#include <stb_image.h>

namespace drape::render {

Environment read_hdr_file(const std::string& path) {
  if (!stbi_is_hdr(path.c_str()))
    throw std::runtime_error(path + ": not a Radiance HDR (.hdr) image, or unreadable");
  int w = 0, h = 0, channels = 0;
  float* data = stbi_loadf(path.c_str(), &w, &h, &channels, 3);
  if (data == nullptr) throw std::runtime_error(path + ": cannot read the HDR image: " + stbi_failure_reason());
  Environment env;
  env.width = w;
  env.height = h;
  env.rgb.assign(data, data + static_cast<size_t>(w) * static_cast<size_t>(h) * 3);
  stbi_image_free(data);
  if (w < 4 || h < 2 || std::abs(float(w) / float(h) - 2.0f) > 0.05f)
    throw std::runtime_error(path + ": expected an equirectangular environment (width twice the height), got " +
                             std::to_string(w) + "x" + std::to_string(h));
  for (float v : env.rgb)
    if (!std::isfinite(v) || v < 0) throw std::runtime_error(path + ": the environment holds a negative or non-finite radiance");
  return env;
}

std::array<float, 9> sh_basis(const Vec3f& n) {
  const float x = n.x(), y = n.y(), z = n.z();
  return {0.282095f,          0.488603f * y,     0.488603f * z,
          0.488603f * x,      1.092548f * x * y, 1.092548f * y * z,
          0.315392f * (3 * z * z - 1), 1.092548f * x * z, 0.546274f * (x * x - y * y)};
}

Vec3f IrradianceSH::at(const Vec3f& n) const {
  const std::array<float, 9> y = sh_basis(n);
  Vec3f e = Vec3f::Zero();
  for (int k = 0; k < 9; ++k) e += coefficients[static_cast<size_t>(k)] * y[static_cast<size_t>(k)];
  return e;
}

IrradianceSH irradiance_sh(const Environment& env, float rotation_deg, float intensity) {
  std::array<Eigen::Vector3d, 9> sum;
  for (auto& s : sum) s.setZero();
  const double pi = M_PI, turn = rotation_deg * pi / 180;
  for (int j = 0; j < env.height; ++j) {
    const double t = pi * (j + 0.5) / env.height;
    // the pixel's solid angle: sin t dt dp
    const double d_omega = std::sin(t) * (pi / env.height) * (2 * pi / env.width);
    for (int i = 0; i < env.width; ++i) {
      const double p = 2 * pi * ((i + 0.5) / env.width - 0.5) + turn;
      const Vec3f d(float(std::sin(t) * std::sin(p)), float(std::cos(t)), float(std::sin(t) * std::cos(p)));
      const std::array<float, 9> y = sh_basis(d);
      const float* L = &env.rgb[(static_cast<size_t>(j) * static_cast<size_t>(env.width) + static_cast<size_t>(i)) * 3];
      const Eigen::Vector3d radiance(L[0], L[1], L[2]);
      for (size_t k = 0; k < 9; ++k) sum[k] += radiance * (double(y[k]) * d_omega);
    }
  }
  // the clamped cosine's bands, over pi
  const double band[9] = {1, 2.0 / 3, 2.0 / 3, 2.0 / 3, 0.25, 0.25, 0.25, 0.25, 0.25};
  IrradianceSH out;
  for (size_t k = 0; k < 9; ++k) out.coefficients[k] = (sum[k] * band[k] * intensity).cast<float>();
  return out;
}

}  // namespace drape::render

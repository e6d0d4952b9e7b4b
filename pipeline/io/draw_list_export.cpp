#include "pipeline/io/draw_list_export.h"

#include <cstdio>
#include <string>

#include <nlohmann/json.hpp>

#include <stb_image_write.h>  // Debian's libstb holds its implementation

#include "pipeline/io/atomic_file.h"

namespace drape {

namespace {

nlohmann::json vec(const render::Vec3f& v) { return {v.x(), v.y(), v.z()}; }

std::string obj_text(const render::Mesh& m) {
  std::string out = "# drape draw list mesh (metres)\n";
  char line[128];
  const size_t n = m.positions.size() / 3;
  for (size_t v = 0; v < n; ++v) {
    std::snprintf(line, sizeof line, "v %.9g %.9g %.9g\n", m.positions[3 * v], m.positions[3 * v + 1], m.positions[3 * v + 2]);
    out += line;
  }
  const bool normals = m.normals.size() == m.positions.size(), uvs = m.uvs.size() == 2 * n;
  for (size_t v = 0; normals && v < n; ++v) {
    std::snprintf(line, sizeof line, "vn %.6g %.6g %.6g\n", m.normals[3 * v], m.normals[3 * v + 1], m.normals[3 * v + 2]);
    out += line;
  }
  for (size_t v = 0; uvs && v < n; ++v) {
    std::snprintf(line, sizeof line, "vt %.9g %.9g\n", m.uvs[2 * v], m.uvs[2 * v + 1]);
    out += line;
  }
  for (size_t k = 0; k + 2 < m.indices.size(); k += 3) {
    out += "f";
    for (size_t i = 0; i < 3; ++i) {
      const unsigned idx = m.indices[k + i] + 1;
      if (normals && uvs)
        std::snprintf(line, sizeof line, " %u/%u/%u", idx, idx, idx);
      else if (normals)
        std::snprintf(line, sizeof line, " %u//%u", idx, idx);
      else if (uvs)
        std::snprintf(line, sizeof line, " %u/%u", idx, idx);
      else
        std::snprintf(line, sizeof line, " %u", idx);
      out += line;
    }
    out += "\n";
  }
  return out;
}

}  // namespace

void write_draw_list(const render::DrawList& list, const render::RenderSettings& settings,
                     const std::filesystem::path& dir, const EnvironmentSource& environment) {
  std::filesystem::create_directories(dir);
  const render::Camera& c = list.camera;
  nlohmann::json j;
  j["width_px"] = settings.width;
  j["height_px"] = settings.height;
  j["camera"] = {{"position_m", vec(c.position)},     {"target_m", vec(c.target)},
                 {"up", vec(c.up)},                  {"fov_y_deg", c.fov_y_deg},
                 {"orthographic", c.orthographic},   {"ortho_half_height_m", c.ortho_half_height_m}};
  j["ambient_linear"] = vec(list.ambient_linear);
  j["background_linear"] = vec(list.background_linear);
  j["exposure_ev"] = list.exposure_ev;
  j["filmic"] = list.filmic;
  j["environment_sh"] = nlohmann::json::array();
  for (const render::Vec3f& k : list.environment.coefficients) j["environment_sh"].push_back(vec(k));
  if (const render::Environment* e = environment.image) {
    std::string hdr;
    const auto append = [](void* out, void* data, int n) { static_cast<std::string*>(out)->append(static_cast<char*>(data), size_t(n)); };
    if (e->width < 1 || e->height < 1 || e->rgb.size() != size_t(e->width) * size_t(e->height) * 3 ||
        !stbi_write_hdr_to_func(append, &hdr, e->width, e->height, 3, e->rgb.data()))
      throw std::runtime_error((dir / "environment.hdr").string() + ": could not encode the environment image");
    write_file_atomic(dir / "environment.hdr", hdr);
    j["environment"] = {{"file", "environment.hdr"},
                        {"rotation_deg", environment.rotation_deg},
                        {"intensity", environment.intensity}};
  }
  j["lights"] = nlohmann::json::array();
  for (const render::Light& l : list.lights)
    j["lights"].push_back({{"direction", vec(l.direction.normalized())},
                           {"color_linear", vec(l.color_linear)},
                           {"casts_shadow", l.casts_shadow},
                           {"angular_diameter_deg", l.angular_diameter_deg}});
  j["materials"] = nlohmann::json::array();
  for (const render::Material& m : list.materials)
    j["materials"].push_back({{"front_linear", vec(m.front_linear)},
                              {"back_linear", vec(m.back_linear)},
                              {"shading", m.shading == render::Material::Shading::cloth ? "cloth" : "blinn_phong"},
                              {"specular", m.specular},
                              {"shininess", m.shininess},
                              {"roughness", m.roughness},
                              {"sheen", m.sheen},
                              {"sheen_roughness", m.sheen_roughness},
                              {"unlit", m.unlit}});
  j["meshes"] = nlohmann::json::array();
  for (size_t i = 0; i < list.meshes.size(); ++i) {
    const render::Mesh& m = list.meshes[i];
    const std::string file = "mesh_" + std::to_string(i) + ".obj";
    write_file_atomic(dir / file, obj_text(m));
    j["meshes"].push_back({{"file", file},
                           {"material", m.material},
                           {"two_sided", m.two_sided},
                           {"casts_shadow", m.casts_shadow},
                           {"subdivision_levels", m.subdivision_levels}});
  }
  write_file_atomic(dir / "scene.json", j.dump(1) + "\n");
}

}  // namespace drape

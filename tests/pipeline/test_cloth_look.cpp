// The cloth shading model with the fabric presets' [look]: fabrics told apart by their
// highlights alone (one colour for all), the scene keys and their bad values.
#include <gtest/gtest.h>

#include "render/image/weave.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "pipeline/draw/draw_scene.h"
#include "pipeline/io/draw_list_export.h"
#include "render/gl/renderer.h"
#include "tests/support/test_support.h"

namespace drape {
namespace {

namespace fs = std::filesystem;

// a folded curtain: a sheet waved along x (amplitude 4 cm, wavelength 12 cm), 40 cm wide
// and 40 cm tall, facing +z, with its exact normals
render::Mesh curtain() {
  render::Mesh m;
  const int nu = 121, nv = 41;
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      const float x = -0.2f + 0.4f * float(i) / float(nu - 1), y = 0.4f * float(j) / float(nv - 1);
      const float k = 2 * float(M_PI) / 0.12f, z = 0.04f * std::sin(k * x);
      const render::Vec3f n = render::Vec3f(-0.04f * k * std::cos(k * x), 0, 1).normalized();
      m.positions.insert(m.positions.end(), {x, y, z});
      m.normals.insert(m.normals.end(), {n.x(), n.y(), n.z()});
    }
  for (int j = 0; j + 1 < nv; ++j)
    for (int i = 0; i + 1 < nu; ++i) {
      const std::uint32_t a = std::uint32_t(i + nu * j), b = a + 1, c = a + 1 + std::uint32_t(nu), d = a + std::uint32_t(nu);
      m.indices.insert(m.indices.end(), {a, b, c, a, c, d});
    }
  m.two_sided = true;
  return m;
}

// Silk, cotton shirting, denim and leather in one colour under the studio lights: every
// pair of pictures differs in the curtain's highlights (measured on the 8-bit pictures:
// the mean absolute difference over the cloth's pixels, and the share of pixels that
// differ by more than 8 levels)
TEST(ClothLook, FabricsOfOneColourAreToldApartByTheirHighlights) {
  const std::string fabrics = std::string(DRAPE_SOURCE_DIR) + "/scenes/fabrics/";
  const std::vector<std::string> names = {"silk", "cotton_shirting", "denim", "leather"};
  render::RenderSettings rs;
  rs.width = 320;
  rs.height = 320;
  render::Renderer renderer(rs);
  std::vector<render::Image> pictures;
  for (const std::string& name : names) {
    FabricLook look;
    load_fabric_file(fabrics + name + ".toml", nullptr, &look);
    render::Material m;
    m.shading = render::Material::Shading::cloth;
    m.front_linear = m.back_linear = render::Vec3f(0.06f, 0.06f, 0.07f);  // a dark cloth: highlights show
    m.roughness = float(look.roughness);
    m.specular = float(look.specular);
    m.sheen = float(look.sheen);
    m.sheen_roughness = float(look.sheen_roughness);
    render::DrawList d;
    d.materials = {m};
    d.meshes = {curtain()};
    d.lights = render::studio_lights();
    d.camera.position = render::Vec3f(0.35f, -0.25f, 1.0f);  // below the key light's mirror direction
    d.camera.target = render::Vec3f(0, 0.2f, 0);
    d.camera.fov_y_deg = 28;
    d.filmic = true;
    pictures.push_back(renderer.render(d));
  }
  // the background (DrawList's default, 0.18 linear red, not tone-mapped) in sRGB
  const int bg_red = int(std::lround(255 * (1.055 * std::pow(0.18, 1 / 2.4) - 0.055)));
  for (std::size_t a = 0; a < names.size(); ++a)
    for (std::size_t b = a + 1; b < names.size(); ++b) {
      double sum = 0;
      long cloth = 0, differ = 0;
      for (int y = 0; y < rs.height; ++y)
        for (int x = 0; x < rs.width; ++x) {
          const std::uint8_t* p = pictures[a].pixel(x, y);
          const std::uint8_t* q = pictures[b].pixel(x, y);
          // the background is the same in both; count where either shows cloth
          const bool same_bg = p[0] == q[0] && p[1] == q[1] && p[2] == q[2] && std::abs(p[0] - bg_red) <= 1;
          if (same_bg) continue;
          ++cloth;
          const int d = std::max({std::abs(p[0] - q[0]), std::abs(p[1] - q[1]), std::abs(p[2] - q[2])});
          sum += d;
          differ += d > 8 ? 1 : 0;
        }
      ASSERT_GT(cloth, 20000);
      const double mean = sum / double(cloth), share = double(differ) / double(cloth);
      std::printf("[ look ] %s vs %s: mean difference %.1f levels, %.0f %% of the pixels by more than 8\n",
                  names[a].c_str(), names[b].c_str(), mean, 100 * share);
      // measured at least 14.0 levels and 44 % (cotton vs denim, silk vs leather); under one
      // Blinn-Phong lobe for all four both would be 0
      EXPECT_GT(mean, 10.0) << names[a] << " vs " << names[b];
      EXPECT_GT(share, 0.3) << names[a] << " vs " << names[b];
    }
}

// a scene whose [render] holds `line` is refused, naming `key` and its line
void expect_render_error(const fs::path& dir, const std::string& line, const std::string& key) {
  test::write_scene(dir, "bad", test::small_scene_text() + "\n[render]\n" + line + "\n");
  try {
    parse_scene_file((dir / "bad/scene.toml").string());
    ADD_FAILURE() << line << " was accepted";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.key, key) << e.what();
    EXPECT_GT(e.line, 0) << e.what();
  }
}

// [render] shading, exposure_ev, tone_map, the occlusion and the cloth_* look keys reach the cloth's
// material; bad values name the file, the line and the key; a fabric file's [look] is
// checked the same way
TEST(ClothLook, SceneKeysAndBadValues) {
  test::TempDir dir;
  const std::string render = "\n[render]\nshading = \"cloth\"\nexposure_ev = 0.5\ntone_map = \"filmic\"\ncloth_sheen = 0.9\n"
                             "key_light_diameter_deg = 12.0\nambient_occlusion = true\nocclusion_radius_m = 0.08\n"
                             "occlusion_strength = 1.5\ncloth_thickness_m = 0.001\ncloth_weave = \"twill\"\n"
                             "cloth_weave_repeat_m = 0.003\ncloth_weave_strength = 1.5\n";
  test::write_scene(dir.path(), "look", test::small_scene_text() + render);
  const SceneDesc s = parse_scene_file((dir.path() / "look/scene.toml").string());
  EXPECT_TRUE(s.render.cloth_shading);
  EXPECT_TRUE(s.render.filmic);
  EXPECT_DOUBLE_EQ(s.render.exposure_ev, 0.5);
  EXPECT_DOUBLE_EQ(s.render.cloth_look.sheen, 0.9);
  const SceneLook look = make_scene_look(s, render::Box{render::Vec3f::Zero(), render::Vec3f::Ones()}, "", 1.0f);
  const render::Material& cloth = look.base.materials[kClothMaterial];
  EXPECT_EQ(cloth.shading, render::Material::Shading::cloth);
  EXPECT_FLOAT_EQ(cloth.sheen, 0.9f);
  EXPECT_FLOAT_EQ(look.base.exposure_ev, 0.5f);
  EXPECT_TRUE(look.base.filmic);
  EXPECT_TRUE(look.base.occlusion.enabled);
  EXPECT_FLOAT_EQ(look.base.occlusion.radius_m, 0.08f);
  EXPECT_FLOAT_EQ(look.base.occlusion.strength, 1.5f);
  EXPECT_FLOAT_EQ(look.cloth_thickness_m, 0.001f);
  // the weave: a twill normal map on the cloth's material
  ASSERT_EQ(look.base.normal_maps.size(), 1u);
  EXPECT_EQ(cloth.normal_map, 0);
  EXPECT_FLOAT_EQ(cloth.normal_tile_m, 0.003f);
  EXPECT_FLOAT_EQ(cloth.normal_strength, 1.5f);
  EXPECT_EQ(look.base.normal_maps[0].rgba, render::weave_normal_map(render::Weave::twill).rgba);
  // without the key: the fabric's thickness (none here), no weave
  test::write_scene(dir.path(), "plain", test::small_scene_text());
  const SceneLook plain = make_scene_look(parse_scene_file((dir.path() / "plain/scene.toml").string()),
                                         render::Box{render::Vec3f::Zero(), render::Vec3f::Ones()}, "", 1.0f);
  EXPECT_EQ(plain.cloth_thickness_m, 0.0f);
  EXPECT_TRUE(plain.base.normal_maps.empty());
  EXPECT_EQ(plain.base.materials[kClothMaterial].normal_map, -1);
  int soft = 0;
  for (const render::Light& l : look.base.lights) soft += l.casts_shadow && l.angular_diameter_deg == 12.0f ? 1 : 0;
  EXPECT_EQ(soft, 1);  // the key light
  for (const auto& [bad, key] : {std::pair<std::string, std::string>{"shading = \"pbr\"", "render.shading"},
                                 {"cloth_roughness = 0.0", "render.cloth_roughness"},
                                 {"cloth_sheen = 1.5", "render.cloth_sheen"},
                                 {"exposure_ev = 30.0", "render.exposure_ev"},
                                 {"tone_map = \"aces\"", "render.tone_map"},
                                 {"key_light_diameter_deg = 90.0", "render.key_light_diameter_deg"},
                                 {"ambient_occlusion = \"yes\"", "render.ambient_occlusion"},
                                 {"occlusion_radius_m = 2.0", "render.occlusion_radius_m"},
                                 {"occlusion_radius_m = 0.0", "render.occlusion_radius_m"},
                                 {"occlusion_strength = 5.0", "render.occlusion_strength"},
                                 {"cloth_thickness_m = 0.1", "render.cloth_thickness_m"},
                                 {"body_depth_offset_m = 0.1", "render.body_depth_offset_m"},
                                 {"body_depth_offset_m = -0.001", "render.body_depth_offset_m"},
                                 {"display_subdivision = 3", "render.display_subdivision"},
                                 {"cloth_weave = \"satin\"", "render.cloth_weave"},
                                 {"cloth_weave_repeat_m = 0.5", "render.cloth_weave_repeat_m"},
                                 {"cloth_weave_strength = 9.0", "render.cloth_weave_strength"}}) {
    expect_render_error(dir.path(), bad, key);
  }
  // a fabric file's [look]
  fs::create_directories(dir.path() / "fabrics");
  std::ofstream(dir.path() / "fabrics/f.toml") << "[fabric]\ndensity_kg_m2 = 0.1\ntensile_N_per_m = 1000.0\n"
                                                  "shear_N_per_m = 10.0\nbending_N_m = 1e-6\n\n[look]\nsheen = 2.0\n";
  try {
    load_fabric_file((dir.path() / "fabrics/f.toml").string());
    ADD_FAILURE() << "sheen 2 was accepted";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.key, "look.sheen") << e.what();
    EXPECT_EQ(e.line, 8) << e.what();
  }
}

// [render] environment lights the scene in place of the constant ambient light; the file
// is in the pictures' key (a new image redraws the frames) and not in the cache's; a missing
// file, a picture that is not HDR and out-of-range numbers are named
TEST(ClothLook, TheEnvironmentLightsTheSceneAndItsFileIsInThePicturesKey) {
  test::TempDir dir;
  const fs::path studio = fs::path(DRAPE_SOURCE_DIR) / "scenes/environments/studio.hdr";
  fs::copy_file(studio, dir.path() / "room.hdr");
  const std::string render = "\n[render]\nenvironment = \"../room.hdr\"\nenvironment_intensity = 2.0\n";
  test::write_scene(dir.path(), "env", test::small_scene_text() + render);
  const SceneDesc s = parse_scene_file((dir.path() / "env/scene.toml").string());
  const SceneLook look = make_scene_look(s, render::Box{render::Vec3f::Zero(), render::Vec3f::Ones()}, "", 1.0f);
  EXPECT_EQ(look.base.ambient_linear, render::Vec3f::Zero());
  const render::IrradianceSH once = render::irradiance_sh(render::read_hdr_file(studio.string()));
  EXPECT_NEAR(look.base.environment.at(render::Vec3f::UnitY()).x(), 2 * once.at(render::Vec3f::UnitY()).x(), 1e-5f);
  // another image: the same simulation key, another pictures' key
  {
    std::fstream f(dir.path() / "room.hdr", std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(-4, std::ios::end);
    f.put(char(200));  // one pixel brighter
  }
  const SceneDesc changed = parse_scene_file((dir.path() / "env/scene.toml").string());
  EXPECT_EQ(changed.hash, s.hash);
  EXPECT_NE(changed.render_hash, s.render_hash);
  std::ofstream(dir.path() / "fake.hdr") << "#?RADIANCE\nnot a picture\n";
  for (const auto& [bad, key] : {std::pair<std::string, std::string>{"environment = \"../none.hdr\"", "render.environment"},
                                 {"environment = \"../fake.hdr\"", "render.environment"},
                                 {"environment_intensity = -1.0", "render.environment_intensity"},
                                 {"environment_rotation_deg = 400.0", "render.environment_rotation_deg"}}) {
    expect_render_error(dir.path(), bad, key);
  }
}

// A saved draw list (what `drape still --save-draw-list` writes for Cycles) carries the
// environment image itself, its rotation and intensity: the image read back is the one
// given within RGBE's precision (8 bits of mantissa: 1 %); without one, none is written
TEST(ClothLook, ASavedDrawListCarriesTheEnvironmentImage) {
  test::TempDir dir;
  render::DrawList list;
  list.materials = {render::Material{}};
  render::Mesh m;
  m.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  m.indices = {0, 1, 2};
  list.meshes = {m};
  render::Environment env;
  env.width = 8, env.height = 4;
  for (int k = 0; k < 8 * 4; ++k) env.rgb.insert(env.rgb.end(), {0.5f + float(k), 0.25f * float(k % 5), 3.0f});
  write_draw_list(list, render::RenderSettings{}, dir.path() / "with", EnvironmentSource{&env, 30.0f, 2.5f});
  const nlohmann::json j = nlohmann::json::parse(std::ifstream(dir.path() / "with/scene.json"));
  EXPECT_EQ(j["environment"]["file"], "environment.hdr");
  EXPECT_FLOAT_EQ(j["environment"]["rotation_deg"].get<float>(), 30.0f);
  EXPECT_FLOAT_EQ(j["environment"]["intensity"].get<float>(), 2.5f);
  const render::Environment back = render::read_hdr_file((dir.path() / "with/environment.hdr").string());
  ASSERT_EQ(back.width, 8);
  ASSERT_EQ(back.height, 4);
  for (size_t k = 0; k < env.rgb.size(); ++k) {
    const float largest = std::max({env.rgb[k / 3 * 3], env.rgb[k / 3 * 3 + 1], env.rgb[k / 3 * 3 + 2]});
    EXPECT_NEAR(back.rgb[k], env.rgb[k], 0.01f * largest) << k;  // RGBE: one exponent a pixel
  }
  write_draw_list(list, render::RenderSettings{}, dir.path() / "without");
  EXPECT_FALSE(fs::exists(dir.path() / "without/environment.hdr"));
  EXPECT_FALSE(nlohmann::json::parse(std::ifstream(dir.path() / "without/scene.json")).contains("environment"));
  // an image whose pixels disagree with its size is refused
  env.rgb.pop_back();
  EXPECT_THROW(write_draw_list(list, render::RenderSettings{}, dir.path() / "bad", EnvironmentSource{&env}),
               std::runtime_error);
}

}  // namespace
}  // namespace drape

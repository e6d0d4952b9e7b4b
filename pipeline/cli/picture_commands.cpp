#include <cstdio>
#include <filesystem>
#include <memory>

#include "pipeline/cache/obj_cache.h"
#include "pipeline/cli/subcommand.h"
#include "pipeline/draw/data_map.h"
#include "pipeline/io/mesh_export.h"
#include "pipeline/jobs/render.h"
#include "render/image/image.h"
#include "sim/mesh/dress_form.h"

namespace drape::cli {
namespace {

// the options of a picture of one cached frame: frame, camera, size, look, data map
struct PictureArgs {
  SceneArgs scene;
  long long frame = 0;
  std::string camera, size, out;
  StillOptions still;
  std::vector<double> color;
  TurntableOptions turn;
};

void add_picture(CLI::App& sub, PictureArgs& a) {
  add_scene(sub, a.scene);
  StillOptions& o = a.still;
  sub.add_option("--frame", a.frame, "Cache frame, 1-based (default: the last)")->check(CLI::Range(1LL, 1LL << 40));
  sub.add_option("--size", a.size, "Image size WxH, each side 1..4096 (default: the scene's size)");
  sub.add_option("--output", a.scene.output_dir, "Results folder holding the cache (default: the scene's)");
  sub.add_option("--map", o.map,
                 "Colour the cloth by a data map: stretch (largest principal, % over rest), stretch_weft, "
                 "stretch_warp, or distance (to the body, mm); a legend is drawn at the right")
      ->check(CLI::IsMember(map_kind_names()));
  sub.add_option("--map-min", o.map_min, "The map scale's bottom, % or mm (default 0)");
  sub.add_option("--map-max", o.map_max, "The map scale's top, % or mm (default 5 % or 50 mm)");
  sub.add_flag("--map-shaded", o.map_shaded, "Light the map's colours (default: flat, exactly the legend's)");
  sub.add_flag("!--no-legend", o.legend, "Leave the legend out");
  sub.add_flag("--studio", o.look.studio, "Seamless light-grey backdrop and floor (catalogue look)");
  sub.add_flag("--fit-garment", o.fit_garment, "Frame this frame's garment alone (default: the clip's cloth and the bodies)");
  sub.add_flag("--hide-body", o.look.hide_body, "Leave the body and spheres out (the floor and shadows stay)");
  sub.add_option("--color", a.color, "Fabric colour, sRGB R,G,B each in [0, 1] (default: the scene's)")
      ->delimiter(',')
      ->expected(3)
      ->check(CLI::Range(0.0, 1.0));
  sub.add_option("--texture", o.look.texture_file,
                 "Fabric image (PNG, JPEG, ...) on the pattern's uvs, in its own colours unless --color is given");
  sub.add_option("--texture-tile-m", o.look.texture_tile_m, "Metres of pattern one repeat of the image covers (default 0.1)")
      ->check(CLI::PositiveNumber);
}

// the still's options from the command line; throws std::invalid_argument naming the flag
StillOptions picture_options(const PictureArgs& a) {
  StillOptions o = a.still;
  if (a.color.size() == 3) o.look.cloth_srgb = Vec3(a.color[0], a.color[1], a.color[2]);
  o.frame = a.frame;
  o.quiet = a.scene.quiet;
  o.camera = a.camera;
  o.out_path = a.out;
  o.output_dir = a.scene.output_dir;
  if (!o.look.texture_file.empty()) {
    try {
      render::read_image_file(o.look.texture_file);  // a bad image is bad input, named by its flag
    } catch (const std::exception& e) {
      throw std::invalid_argument(std::string("--texture: ") + e.what());
    }
  }
  if (!a.size.empty() && !parse_size(a.size, o.width, o.height))
    throw std::invalid_argument("--size: expected WxH such as 1920x1080, each side 1 to 4096 pixels, got '" + a.size + "'");
  return o;
}

}  // namespace

std::vector<Subcommand> picture_commands() {
  std::vector<Subcommand> c;
  c.push_back({"still", "Render one cached frame to a PNG (catalogue stills, strain maps)", [](CLI::App& sub) {
                 auto a = std::make_shared<PictureArgs>();
                 add_picture(sub, *a);
                 add_frame_over(sub, a->scene);
                 sub.add_option("--camera", a->camera,
                                "Camera preset: front, back, left, right, side, three_quarter, detail (default: the "
                                "scene's camera)");
                 sub.add_option("-o,--out", a->out, "PNG file to write")->required();
                 sub.add_option("--save-draw-list", a->still.draw_list_dir,
                                "Also write what is drawn (meshes as OBJ, camera, lights, materials as scene.json) "
                                "into this folder, for another renderer (tests/bench/blender_reference.py)");
                 return Runner([a] {
                   const SceneDesc scene = load_scene(a->scene);
                   return run_still(scene, picture_options(*a));
                 });
               }});
  c.push_back({"turntable", "An MP4 of the camera orbiting one cached frame (the last by default), framing the garment",
               [](CLI::App& sub) {
                 auto a = std::make_shared<PictureArgs>();
                 TurntableOptions& t = a->turn;
                 add_picture(sub, *a);
                 sub.add_option("--frames", t.frames, "Pictures in one turn (default 120)")->check(CLI::Range(2, 100000));
                 sub.add_option("--fps", t.fps, "Clip frame rate, Hz (default 30)")->check(CLI::PositiveNumber);
                 sub.add_option("--elevation-deg", t.elevation_deg, "Orbit height, degrees above the horizontal (default 12)")
                     ->check(CLI::Range(-89.0, 89.0));
                 sub.add_option("--start-deg", t.start_deg, "First view's azimuth, degrees: 0 front, 90 right (default 0)");
                 sub.add_option("-o,--out", t.out_path, "MP4 file to write")->required();
                 sub.add_flag("-q,--quiet", a->scene.quiet, "No progress lines on stderr");
                 return Runner([a] {
                   const SceneDesc scene = load_scene(a->scene);
                   TurntableOptions t = a->turn;
                   t.still = picture_options(*a);
                   t.still.fit_garment = true;  // the orbit frames the garment
                   return run_turntable(scene, t);
                 });
               }});
  c.push_back({"export",
               "Write one cached frame for CAD and 3D tools: OBJ, DXF (3DFACE, mm, z up), GLB (m, y up) or ASCII FBX "
               "(cm, y up)",
               [](CLI::App& sub) {
                 auto a = std::make_shared<PictureArgs>();
                 auto format = std::make_shared<std::string>("dxf");
                 add_scene(sub, a->scene);
                 sub.add_option("--format", *format, "obj, dxf, glb or fbx (default dxf)")
                     ->check(CLI::IsMember(export_formats()));
                 sub.add_option("--frame", a->frame, "Cache frame, 1-based (default: the last)")
                     ->check(CLI::Range(1LL, 1LL << 40));
                 sub.add_option("-o,--out", a->out, "File to write")->required();
                 sub.add_option("--output", a->scene.output_dir, "Results folder holding the cache (default: the scene's)");
                 return Runner([a, format] {
                   const SceneDesc scene = load_scene(a->scene);
                   const std::string& dir = a->scene.output_dir.empty() ? scene.output_dir : a->scene.output_dir;
                   const CacheInfo cache = load_cache(std::filesystem::path(dir) / "cache");
                   const std::int64_t k = a->frame > 0 ? a->frame : static_cast<std::int64_t>(cache.files.size());
                   export_mesh(load_frame_checked(cache, k), *format, a->out);
                   std::fprintf(stderr, "export %s: frame %lld to %s (%s)\n", scene.name.c_str(), static_cast<long long>(k),
                                a->out.c_str(), format->c_str());
                   return int(kExitOk);
                 });
               }});
  c.push_back({"mannequin", "Write the parametric dress form for body measurements as an OBJ file (metres)",
               [](CLI::App& sub) {
                 auto form = std::make_shared<DressFormSpec>();
                 auto out = std::make_shared<std::string>();
                 // (the ranges make_dress_form() checks, here so that the message names the flag)
                 sub.add_option("--height-m", form->height_m, "Stature, m, 0.5 to 2.5 (default 1.68)")
                     ->check(CLI::Range(0.5, 2.5));
                 sub.add_option("--bust-m", form->bust_m, "Bust girth, m, 0.3 to 2.5 (default 0.88)")
                     ->check(CLI::Range(0.3, 2.5));
                 sub.add_option("--waist-m", form->waist_m, "Waist girth, m, 0.3 to 2.5, under bust and hip (default 0.70)")
                     ->check(CLI::Range(0.3, 2.5));
                 sub.add_option("--hip-m", form->hip_m, "Hip girth, m, 0.3 to 2.5 (default 0.96)")
                     ->check(CLI::Range(0.3, 2.5));
                 sub.add_option("--triangles", form->triangles, "About this many triangles, at least 1000 (default 15000)")
                     ->check(CLI::Range(1000, 4000000));
                 sub.add_option("-o,--out", *out, "OBJ file to write")->required();
                 return Runner([form, out] {
                   const TriangleMesh m = make_dress_form(*form);
                   MeshFrame obj;
                   obj.positions_m = m.vertices_m;
                   obj.triangles = m.faces;
                   write_obj_frame(*out, obj,
                                   "drape mannequin: height " + std::to_string(form->height_m) + " m, bust " +
                                       std::to_string(form->bust_m) + " m, waist " + std::to_string(form->waist_m) +
                                       " m, hip " + std::to_string(form->hip_m) + " m; units: metres");
                   std::fprintf(stderr, "mannequin: %d triangles -> %s\n", int(m.num_faces()), out->c_str());
                   return int(kExitOk);
                 });
               }});
  return c;
}

}  // namespace drape::cli

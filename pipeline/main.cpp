// The drape command: one subcommand per pipeline stage, and `run` for all of them.
#include <algorithm>
#include <cstdio>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <string>

#include <CLI/CLI.hpp>

#include "pipeline/draw/data_map.h"
#include "pipeline/jobs/catalogue.h"
#include "pipeline/jobs/compare.h"
#include "pipeline/jobs/golden.h"
#include "pipeline/jobs/run.h"
#include "pipeline/jobs/simulate.h"
#include "pipeline/jobs/drape_test.h"
#include "pipeline/jobs/stretch_study.h"
#include "pipeline/jobs/study.h"
#include "pipeline/io/atomic_file.h"
#include "pipeline/cache/obj_cache.h"
#include "pipeline/io/mesh_export.h"
#include "pipeline/jobs/render.h"
#include "sim/collision/mesh_collider.h"
#include "sim/forces/seam_force.h"
#include "sim/mesh/dress_form.h"
#include "pipeline/scene/build_simulation.h"
#include "pipeline/scene/scene.h"
#include "render/image/image.h"

namespace {

// prints what a scene builds without simulating it
int check_scene(const drape::SceneDesc& scene) {
  const auto sim = drape::build_simulation(scene);
  const drape::ClothModel& m = sim->model();
  std::printf("%s: scene '%s' is valid\n", scene.path.c_str(), scene.name.c_str());
  std::printf("  particles %d, triangles %lld, total mass %.4g kg\n", m.num_particles,
              static_cast<long long>(m.triangles.cols()), m.mass_kg.sum());
  for (const drape::LinkSet& s : m.links) std::printf("  %s links %d\n", s.family.c_str(), s.size());
  std::printf("  bend hinges %d\n", m.hinges.size());
  if (scene.garment) {
    // a garment: each panel's grid, each seam's pairs
    std::printf("  garment %s, %s grid at %.3g m\n", scene.garment->pattern_file.c_str(), scene.garment->mesh.c_str(),
                scene.garment->spacing_m);
    for (const drape::PanelRange& p : m.panels) {
      drape::Index nodes = 0;
      for (drape::Index q : p.node) nodes += q >= 0 ? 1 : 0;
      std::printf("    panel %s: %d particles on a %d x %d lattice", p.name.c_str(), nodes, p.count_u, p.count_v);
      if (p.cells_off_grain > 0)
        std::printf(", %d cells fitted nearer the grain (up to %.1f degrees)", p.cells_off_grain,
                    p.worst_grain_error_rad * 180 / M_PI);
      std::printf("\n");
    }
    if (const auto* seams = sim->forces().find<drape::SeamForce>()) {
      std::vector<int> pairs(static_cast<std::size_t>(seams->pairs().num_seams()), 0);
      for (drape::Index s : seams->pairs().seam) ++pairs[static_cast<std::size_t>(s)];
      for (std::size_t s = 0; s < pairs.size(); ++s)
        std::printf("    seam %s: %d pairs\n", seams->pairs().seam_names[s].c_str(), pairs[s]);
    }
  }
  std::printf("  forces:");
  for (const std::string& f : sim->forces().names()) std::printf(" %s", f.c_str());
  std::printf("\n  colliders:");
  for (const auto& c : sim->colliders()) {
    std::printf(" %s", c->name().c_str());
    if (const auto* m = dynamic_cast<const drape::MeshCollider*>(c.get()))
      std::printf(" (%d triangles, grid %dx%dx%d)", int(m->mesh().num_faces()), int(m->grid().cells()[0]),
                  int(m->grid().cells()[1]), int(m->grid().cells()[2]));
  }
  std::printf("%s\n", sim->colliders().empty() ? " none" : "");
  std::printf("  integrator %s, step %.4g s (stable bound %.4g s), %lld steps per frame, %lld frames\n",
              sim->integrator().name().c_str(), sim->step_s(), sim->stable_step_s(),
              std::llround(1 / (scene.frame_rate_hz * sim->step_s())),
              static_cast<long long>(scene.frame_count()));
  // each method's largest stable step on these links, next to the chosen step
  const drape::Real rate = drape::stiffness_rate_bound(m);
  std::printf("  largest stable steps (Gershgorin bound):");
  for (const std::string& name : drape::integrator_names()) {
    const drape::Real limit = drape::make_integrator(name)->stability_limit();
    if (!std::isfinite(limit)) std::printf(" %s any;", name.c_str());
    else if (limit > 0 && rate > 0) std::printf(" %s %.3g s;", name.c_str(), limit / rate);
    else std::printf(" %s none;", name.c_str());
  }
  std::printf(" chosen %.3g s\n", sim->step_s());
  std::printf("  render %dx%d, %dx MSAA, camera %s\n", scene.render.width_px, scene.render.height_px,
              scene.render.msaa, scene.render.camera_position_m ? "explicit" : scene.render.camera.c_str());
  std::printf("  output %s\n", scene.output_dir.c_str());
  return drape::kExitOk;
}

// runs a command, turning its exceptions into an "error:" line and an exit status:
// divergence 3, bad input 2, anything else `other`
template <typename Command>
int guarded(Command&& command, int other = drape::kExitFailure) {
  auto report = [](const std::exception& e) { std::fprintf(stderr, "error: %s\n", e.what()); };
  try {
    return command();
  } catch (const drape::DivergenceError& e) {
    report(e);
    return drape::kExitDiverged;
  } catch (const drape::SceneError& e) {
    report(e);
    return drape::kExitInput;
  } catch (const std::invalid_argument& e) {
    report(e);
    return drape::kExitInput;
  } catch (const std::exception& e) {
    report(e);
    return other;
  }
}

// "1920x1080" -> width, height; false when malformed
bool parse_size(const std::string& text, int& w, int& h) {
  char x = 0, extra = 0;
  return std::sscanf(text.c_str(), "%d%c%d%c", &w, &x, &h, &extra) == 3 && (x == 'x' || x == 'X') && w >= 1 &&
         w <= 4096 && h >= 1 && h <= 4096;
}

}  // namespace

int main(int argc, char** argv) {
  drape::install_signal_cleanup();  // SIGINT/SIGTERM leave no temporary file
  CLI::App app{"drape: sews, drapes and renders garments from their cutting patterns.\n"
               "Exit status: 0 success, 1 I/O, render or internal failure, 2 bad input, 3 the "
               "simulation diverged (frames written so far are kept), 4 a garment's seams did not close in its assembly time."};
  app.set_version_flag("--version", std::string("drape ") + DRAPE_VERSION);
  app.require_subcommand(1);

  std::string scene_path, output_dir, camera, size, still_out, dt;
  bool partial = false;
  bool quiet = false, force = false;
  int jobs = 0;
  long long frame = 0;
  auto add_scene = [&](CLI::App* sub) {
    sub->add_option("scene", scene_path, "Scene file, e.g. scenes/drape_sphere/scene.toml")->required();
  };
  auto add_output = [&](CLI::App* sub) {
    sub->add_option("-o,--output", output_dir,
                    "Results folder (default: the scene's [output] folder, output/<scene folder name>)");
    sub->add_flag("-q,--quiet", quiet, "No progress lines on stderr");
  };
  auto add_jobs = [&](CLI::App* sub) {
    sub->add_option("-j,--jobs", jobs, "Render processes (default: one per core)")->check(CLI::Range(0, 256));
  };
  CLI::App* simulate = app.add_subcommand(
      "simulate", "Simulate a scene: <output>/cache/frame_NNNN.obj and manifest.json");
  add_scene(simulate);
  add_output(simulate);
  auto add_dt = [&](CLI::App* sub) {
    sub->add_option("--dt", dt, "Step size in s, or 'auto' (0.9 x the integrator's stable step bound); "
                                "overrides the scene's simulation.step_s");
  };
  add_dt(simulate);
  bool resume = false;
  double checkpoint_s = 1.0;
  simulate->add_flag("--resume", resume,
                     "Continue an interrupted run of the same inputs from its checkpoint, with the same results as "
                     "a run that was not interrupted (from the start where there is none)");
  auto add_checkpoint = [&](CLI::App* sub) {
    sub->add_option("--checkpoint-s", checkpoint_s,
                    "Wall time between checkpoints, s (default 1; 0: after every frame; -1: none)")
        ->check(CLI::Range(-1.0, 1e6));
  };
  add_checkpoint(simulate);
  CLI::App* render = app.add_subcommand(
      "render", "Render the cache to <output>/frames/NNNN.png at the scene's [render] size");
  add_scene(render);
  add_output(render);
  add_jobs(render);
  CLI::App* encode = app.add_subcommand(
      "encode", "Encode <output>/frames/*.png into <output>/<scene>.mp4 (H.264, yuv420p, BT.709)");
  add_scene(encode);
  add_output(encode);
  for (CLI::App* sub : {render, encode})
    sub->add_flag("--partial", partial,
                  "Also a cache whose simulation did not complete (diverged, stopped or killed): its frames so far");
  CLI::App* run = app.add_subcommand(
      "run", "Simulate, render and encode; a stage whose outputs are current is skipped");
  add_scene(run);
  add_output(run);
  add_jobs(run);
  add_dt(run);
  run->add_flag("-f,--force", force,
                "Redo every stage even when its outputs are current (from the start: an interrupted simulation is not "
                "resumed); the earlier results stay until the new ones are complete");
  add_checkpoint(run);
  // the options of a catalogue picture: frame, camera, size, look, data map
  drape::StillOptions still_opt;
  std::vector<double> still_color;
  auto add_picture = [&](CLI::App* sub) {
    add_scene(sub);
    sub->add_option("--frame", frame, "Cache frame, 1-based (default: the last)")->check(CLI::Range(1LL, 1LL << 40));
    sub->add_option("--size", size, "Image size WxH, each side 1..4096 (default: the scene's size)");
    sub->add_option("--output", output_dir, "Results folder holding the cache (default: the scene's)");
    sub->add_option("--map", still_opt.map,
                    "Colour the cloth by a data map: stretch (largest principal, % over rest), stretch_weft, "
                    "stretch_warp, or distance (to the body, mm); a legend is drawn at the right")
        ->check(CLI::IsMember(drape::map_kind_names()));
    sub->add_option("--map-min", still_opt.map_min, "The map scale's bottom, % or mm (default 0)");
    sub->add_option("--map-max", still_opt.map_max, "The map scale's top, % or mm (default 5 % or 50 mm)");
    sub->add_flag("--map-shaded", still_opt.map_shaded, "Light the map's colours (default: flat, exactly the legend's)");
    sub->add_flag("!--no-legend", still_opt.legend, "Leave the legend out");
    sub->add_flag("--studio", still_opt.look.studio, "Seamless light-grey backdrop and floor (catalogue look)");
    sub->add_flag("--fit-garment", still_opt.fit_garment,
                  "Frame this frame's garment alone (default: the clip's cloth and the bodies)");
    sub->add_flag("--hide-body", still_opt.look.hide_body, "Leave the body and spheres out (the floor and shadows stay)");
    sub->add_option("--color", still_color, "Fabric colour, sRGB R,G,B each in [0, 1] (default: the scene's)")
        ->delimiter(',')->expected(3)->check(CLI::Range(0.0, 1.0));
    sub->add_option("--texture", still_opt.look.texture_file,
                    "Fabric image (PNG, JPEG, ...) on the pattern's uvs, in its own colours unless --color is given");
    sub->add_option("--texture-tile-m", still_opt.look.texture_tile_m,
                    "Metres of pattern one repeat of the image covers (default 0.1)")->check(CLI::PositiveNumber);
  };
  CLI::App* still = app.add_subcommand("still", "Render one cached frame to a PNG (catalogue stills, strain maps)");
  add_picture(still);
  still->add_option("--camera", camera, "Camera preset: front, back, left, right, side, three_quarter, detail (default: the scene's camera)");
  still->add_option("-o,--out", still_out, "PNG file to write")->required();
  drape::TurntableOptions turn;
  CLI::App* turntable = app.add_subcommand(
      "turntable", "An MP4 of the camera orbiting one cached frame (the last by default), framing the garment");
  add_picture(turntable);
  turntable->add_option("--frames", turn.frames, "Pictures in one turn (default 120)")->check(CLI::Range(2, 100000));
  turntable->add_option("--fps", turn.fps, "Clip frame rate, Hz (default 30)")->check(CLI::PositiveNumber);
  turntable->add_option("--elevation-deg", turn.elevation_deg, "Orbit height, degrees above the horizontal (default 12)")
      ->check(CLI::Range(-89.0, 89.0));
  turntable->add_option("--start-deg", turn.start_deg, "First view's azimuth, degrees: 0 front, 90 right (default 0)");
  turntable->add_option("-o,--out", turn.out_path, "MP4 file to write")->required();
  turntable->add_flag("-q,--quiet", quiet, "No progress lines on stderr");
  std::string export_format = "dxf", export_out;
  CLI::App* exp = app.add_subcommand(
      "export", "Write one cached frame for CAD and 3D tools: OBJ, DXF (3DFACE, mm, z up), GLB (m, y up) or ASCII FBX (cm, y up)");
  add_scene(exp);
  exp->add_option("--format", export_format, "obj, dxf, glb or fbx (default dxf)")
      ->check(CLI::IsMember(drape::export_formats()));
  exp->add_option("--frame", frame, "Cache frame, 1-based (default: the last)")->check(CLI::Range(1LL, 1LL << 40));
  exp->add_option("-o,--out", export_out, "File to write")->required();
  exp->add_option("--output", output_dir, "Results folder holding the cache (default: the scene's)");
  std::vector<double> tensile{350, 450, 550, 650, 750, 1150, 1550};
  CLI::App* stretch = app.add_subcommand(
      "stretch-study", "The seed's Table 1: stretch of the scene's sheet against its tensile stiffness "
                       "(<output>/stretch_study/table.md, table.csv, stretch.png)");
  add_scene(stretch);
  add_output(stretch);
  stretch->add_option("--tensile-N-per-m", tensile,
                    "Tensile stiffnesses to run, N/m, comma-separated (default: the seed's coefficients "
                    "3.5 ... 15.5 times 100 N/m: 350,450,550,650,750,1150,1550)")
      ->delimiter(',');
  drape::DrapeTestOptions drape_test;
  drape_test.fabrics = {"silk", "jersey_knit", "wool_suiting", "polyester", "denim", "cotton_shirting", "leather"};
  CLI::App* dtest = app.add_subcommand(
      "drape-test", "A Cusick drape test of fabric presets on the scene (a specimen on a support disc): drape "
                    "coefficient and nodes (<output>/drape_test/table.md, table.csv, shadows.png)");
  add_scene(dtest);
  add_output(dtest);
  dtest->add_option("--fabrics", drape_test.fabrics,
                    "Presets to test, comma-separated (default: silk,jersey_knit,wool_suiting,polyester,denim,"
                    "cotton_shirting,leather)")
      ->delimiter(',');
  dtest->add_option("--support-radius-m", drape_test.support_radius_m, "The support disc's radius, m (default 0.09)")
      ->check(CLI::PositiveNumber);
  dtest->add_option("--min-node-m", drape_test.min_prominence_m,
                    "How far out a fold must stand to count as a node, m (default 0.005)")
      ->check(CLI::PositiveNumber);
  std::vector<std::string> study_methods;
  std::vector<int> study_resolutions;
  std::vector<std::string> study_steps;
  double study_settle_speed = 0.01;
  double study_duration = 0;
  int study_levels = 3;
  CLI::App* study = app.add_subcommand(
      "study", "Every integrator's speed against its accuracy on the scene: a step sweep per method and a "
               "resolution sweep (<output>/study/study.md, study.csv, error_vs_time.png, stable_step.png, "
               "resolution_error.png)");
  add_scene(study);
  add_output(study);
  study->add_option("--methods", study_methods, "Integrators, comma-separated (default: all)")->delimiter(',');
  study->add_option("--duration-s", study_duration, "Simulated time per run, s (default: the scene's, at most 0.25 s)");
  study->add_option("--levels", study_levels, "Step sizes per method, each half the last (default 3)");
  study->add_option("--resolutions", study_resolutions,
                     "Particles along the weft for the resolution sweep, comma-separated (default: half, once "
                     "and twice the scene's)")
      ->delimiter(',');
  study->add_option("--steps-s", study_steps,
                    "The large-step sweep instead: the implicit methods at these steps, s, comma-separated; a "
                    "fraction is allowed (e.g. 1/960,1/240,1/60,1/24); writes steps.md, steps.csv, "
                    "steps_error.png, steps_time.png")
      ->delimiter(',');
  study->add_option("--settle-speed-m-s", study_settle_speed,
                    "The large-step sweep: settled once no particle moves faster than this, m/s (default 0.01)");
  drape::DressFormSpec form;
  std::string form_out;
  CLI::App* mannequin = app.add_subcommand(
      "mannequin", "Write the parametric dress form for body measurements as an OBJ file (metres)");
  // (the ranges make_dress_form() checks, here so that the message names the flag)
  mannequin->add_option("--height-m", form.height_m, "Stature, m, 0.5 to 2.5 (default 1.68)")->check(CLI::Range(0.5, 2.5));
  mannequin->add_option("--bust-m", form.bust_m, "Bust girth, m, 0.3 to 2.5 (default 0.88)")->check(CLI::Range(0.3, 2.5));
  mannequin->add_option("--waist-m", form.waist_m, "Waist girth, m, 0.3 to 2.5, under bust and hip (default 0.70)")
      ->check(CLI::Range(0.3, 2.5));
  mannequin->add_option("--hip-m", form.hip_m, "Hip girth, m, 0.3 to 2.5 (default 0.96)")->check(CLI::Range(0.3, 2.5));
  mannequin->add_option("--triangles", form.triangles, "About this many triangles, at least 1000 (default 15000)")
      ->check(CLI::Range(1000, 4000000));
  mannequin->add_option("-o,--out", form_out, "OBJ file to write")->required();
  CLI::App* check = app.add_subcommand("check", "Validate a scene file and print what it would build; writes nothing");
  add_scene(check);
  std::string compare_a, compare_b;
  drape::CompareOptions cmp;
  CLI::App* compare = app.add_subcommand(
      "compare", "Compare two PNG images, or two folders of PNG frames by name (worst frames first). "
                 "Exit status 0: alike within the thresholds, 1: they differ, 2: bad input");
  compare->add_option("actual", compare_a, "The new image (or folder of frames)")->required();
  compare->add_option("expected", compare_b, "The reference image (or folder of frames)")->required();
  compare->add_option("--tolerance", cmp.thresholds.channel_tolerance,
                      "Per-channel difference a pixel may have and still count as equal, 0..255 (default 2)")
      ->check(CLI::Range(0, 255));
  compare->add_option("--max-fraction", cmp.thresholds.max_fraction_over,
                      "Largest fraction of pixels over the tolerance, 0..1 (default 1e-4)")
      ->check(CLI::Range(0.0, 1.0));
  compare->add_option("--min-psnr-db", cmp.thresholds.min_psnr_db, "Smallest PSNR over R, G, B, dB (default 70)");
  compare->add_option("--min-ssim", cmp.thresholds.min_window_ssim,
                      "Smallest SSIM of any luma window, -1..1 (default 0.95)")
      ->check(CLI::Range(-1.0, 1.0));
  compare->add_option("--max-diff", cmp.thresholds.max_channel_diff,
                      "Largest difference of any channel of any pixel, 0..255 (default 16)")
      ->check(CLI::Range(0, 255));
  compare->add_option("--ssim-window", cmp.thresholds.ssim_window_px, "SSIM window edge, px (default 8)");
  compare->add_option("--diff", cmp.diff_path, "Files: write an amplified false-colour difference PNG here");
  compare->add_option("--strip", cmp.strip_path, "Files: write expected | actual | difference side by side here");
  compare->add_option("--diff-dir", cmp.diff_dir, "Folders: write each failing frame's difference and strip here");
  compare->add_option("--amplify", cmp.amplify, "Gain of the difference image (default 16)")->check(CLI::Range(1, 255));
  compare->add_option("--worst", cmp.show_worst, "Folders: how many frames to list, worst first (default 10)");
  std::string golden_set = "tests/golden/goldens.toml", golden_work = "output/golden", golden_diffs = "output/test-diffs";
  std::vector<std::string> golden_only;
  auto add_golden = [&](CLI::App* sub) {
    sub->add_option("set", golden_set, "Golden set file (default tests/golden/goldens.toml)");
    sub->add_option("--only", golden_only, "Only these images: PNG names, scene folder names or scene paths")
        ->delimiter(',');
    sub->add_option("--work", golden_work, "Folder for the simulations (default output/golden)");
    sub->add_flag("-q,--quiet", quiet, "No progress lines on stderr");
  };
  CLI::App* goldens = app.add_subcommand(
      "goldens", "Render the key frames of a golden set and compare each with its golden PNG; failures write "
                 "actual, expected, difference and strip PNGs. Exit status 0: all alike, 1: some differ, 2: bad input");
  add_golden(goldens);
  goldens->add_option("--diff-dir", golden_diffs, "Where failures' pictures go (default output/test-diffs)");
  CLI::App* bless = app.add_subcommand(
      "bless", "Re-render a golden set's PNGs and record the renderer in the set file (review the change before "
               "committing it); prints how each new image differs from the one it replaces");
  add_golden(bless);

  std::string catalogue_manifest;
  drape::CatalogueOptions cat;
  CLI::App* catalogue = app.add_subcommand(
      "catalogue", "Garments x fabrics x sizes from a manifest: each simulated once, every view rendered from its cache, "
                   "on a pool of processes; finished jobs are skipped, half-finished ones redone; writes index.html and "
                   "index.json. Exit status 1 when a job failed (the others still run)");
  catalogue->add_option("manifest", catalogue_manifest, "Catalogue manifest, e.g. scenes/catalogue/catalogue.toml")->required();
  catalogue->add_option("-j,--jobs", cat.jobs, "Worker processes (default: one per core)")->check(CLI::Range(0, 256));
  catalogue->add_option("-o,--output", cat.output, "Results folder (default: the manifest's, output/catalogue/<name>)");
  catalogue->add_flag("-f,--force", cat.force, "Redo finished jobs too");
  catalogue->add_flag("--list-jobs", cat.list_jobs, "Print the job ids, one per line (one cluster task each), and stop");
  catalogue->add_option("--job", cat.only_job, "Run only this job, in this process (a cluster task); no index");
  catalogue->add_flag("--index-only", cat.index_only, "Only write index.html and index.json from the finished jobs");
  catalogue->add_flag("-q,--quiet", cat.quiet, "No progress lines on stderr");

  // a first word that is no subcommand: say which word and what would be
  if (argc > 1 && argv[1][0] != '-') {
    std::vector<std::string> names;
    for (const CLI::App* sub : app.get_subcommands({})) names.push_back(sub->get_name());
    if (std::find(names.begin(), names.end(), argv[1]) == names.end()) {
      std::string list;
      for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
      std::fprintf(stderr, "error: unknown subcommand '%s'; expected one of: %s\n", argv[1], list.c_str());
      return drape::kExitInput;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? drape::kExitOk : drape::kExitInput;
  }

  if (bless->parsed()) return guarded([&] { return drape::run_bless(golden_set, golden_work, golden_only, quiet); });
  if (goldens->parsed())
    return guarded([&] { return drape::run_golden_check(golden_set, golden_work, golden_diffs, golden_only, quiet); });
  if (catalogue->parsed()) return guarded([&] { return drape::run_catalogue(catalogue_manifest, cat); });
  // compare: exit 1 means "they differ", so every other failure is bad input
  if (compare->parsed()) return guarded([&] { return drape::run_compare(compare_a, compare_b, cmp); }, drape::kExitInput);

  if (mannequin->parsed()) {
    return guarded([&]() -> int {
      const drape::TriangleMesh m = drape::make_dress_form(form);
      drape::MeshFrame obj;
      obj.positions_m = m.vertices_m;
      obj.triangles = m.faces;
      drape::write_obj_frame(form_out, obj,
                             "drape mannequin: height " + std::to_string(form.height_m) + " m, bust " +
                                 std::to_string(form.bust_m) + " m, waist " + std::to_string(form.waist_m) +
                                 " m, hip " + std::to_string(form.hip_m) + " m; units: metres");
      std::fprintf(stderr, "mannequin: %d triangles -> %s\n", int(m.num_faces()), form_out.c_str());
      return drape::kExitOk;
    });
  }

  return guarded([&]() -> int {
    drape::SceneDesc scene = drape::parse_scene_file(scene_path);
    if (!dt.empty()) {
      char* end = nullptr;
      const double h = std::strtod(dt.c_str(), &end);
      if (dt == "auto") {
        scene.step_auto = true;
        scene.step_s = 1 / scene.frame_rate_hz;
      } else if (end != dt.c_str() && *end == 0 && h >= drape::kMinStep_s && h <= 1 / scene.frame_rate_hz * (1 + 1e-5)) {
        scene.step_auto = false;
        scene.step_s = std::min(h, 1 / scene.frame_rate_hz);
      } else {
        std::fprintf(stderr, "error: --dt: expected 'auto' or a step in s from %g s up to one frame (%g s), got '%s'\n",
                     drape::kMinStep_s, 1 / scene.frame_rate_hz, dt.c_str());
        return drape::kExitInput;
      }
      scene.add_override("--dt", dt);  // part of the cache key
    }
    drape::StageOptions stage{quiet, output_dir, jobs, partial};
    stage.checkpoint_s = checkpoint_s;
    if (check->parsed()) return check_scene(scene);
    if (simulate->parsed()) {
      drape::SimulateOptions o;
      o.quiet = quiet;
      o.output_dir = output_dir;
      o.resume = resume;
      o.checkpoint_s = checkpoint_s;
      return drape::run_simulate(scene, o);
    }
    if (render->parsed()) return drape::run_render(scene, stage);
    if (encode->parsed()) return drape::run_encode(scene, stage);
    if (stretch->parsed()) {
      drape::StretchStudyOptions o;
      o.tensile_N_per_m = tensile;
      o.quiet = quiet;
      o.output_dir = output_dir;
      drape::run_stretch_study(scene, o);
      return drape::kExitOk;
    }
    if (dtest->parsed()) {
      drape_test.quiet = quiet;
      drape_test.output_dir = output_dir;
      drape::run_drape_test(scene, drape_test);
      return drape::kExitOk;
    }
    if (study->parsed()) {
      drape::StudyOptions o;
      o.methods = study_methods;
      o.duration_s = study_duration;
      o.levels = study_levels;
      for (int r : study_resolutions) o.resolutions.push_back(r);
      o.quiet = quiet;
      o.output_dir = output_dir;
      o.settle_speed_m_s = study_settle_speed;
      if (!study_steps.empty()) {
        for (const std::string& t : study_steps) o.steps_s.push_back(drape::parse_step_s(t, "--steps-s"));
        drape::run_step_study(scene, o);
        return drape::kExitOk;
      }
      drape::run_study(scene, o);
      return drape::kExitOk;
    }
    if (exp->parsed()) {
      // one cache frame (the last by default) as a CAD or 3D file
      const drape::CacheInfo cache =
          drape::load_cache(std::filesystem::path(output_dir.empty() ? scene.output_dir : output_dir) / "cache");
      const std::int64_t k = frame > 0 ? frame : static_cast<std::int64_t>(cache.files.size());
      drape::export_mesh(drape::load_frame_checked(cache, k), export_format, export_out);
      if (!quiet) std::fprintf(stderr, "export %s: frame %lld to %s (%s)\n", scene.name.c_str(), static_cast<long long>(k),
                               export_out.c_str(), export_format.c_str());
      return drape::kExitOk;
    }
    if (still->parsed() || turntable->parsed()) {
      drape::StillOptions o = still_opt;
      if (still_color.size() == 3) o.look.cloth_srgb = drape::Vec3(still_color[0], still_color[1], still_color[2]);
      o.frame = frame;
      o.quiet = quiet;
      o.camera = camera;
      o.out_path = still_out;
      o.output_dir = output_dir;
      if (!o.look.texture_file.empty()) {
        try {
          drape::render::read_image_file(o.look.texture_file);  // a bad image is bad input, named by its flag
        } catch (const std::exception& e) {
          std::fprintf(stderr, "error: --texture: %s\n", e.what());
          return drape::kExitInput;
        }
      }
      if (!size.empty() && !parse_size(size, o.width, o.height)) {
        std::fprintf(stderr, "error: --size: expected WxH such as 1920x1080, each side 1 to 4096 pixels, got '%s'\n",
                     size.c_str());
        return drape::kExitInput;
      }
      if (turntable->parsed()) {
        turn.still = o;
        turn.still.fit_garment = true;  // the orbit frames the garment
        return drape::run_turntable(scene, turn);
      }
      return drape::run_still(scene, o);
    }
    return drape::run_all(scene, stage, force);
  });
}

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "pipeline/cli/subcommand.h"
#include "pipeline/jobs/render.h"
#include "pipeline/jobs/run.h"
#include "pipeline/scene/build_simulation.h"
#include "sim/collision/mesh_collider.h"
#include "sim/forces/seam_force.h"
#include "sim/pattern/panel_grid.h"

namespace drape::cli {
namespace {

// where outline point i lies among the panel's named edges
std::string corner_place(const Outline& o, Index i) {
  char where[160];
  std::snprintf(where, sizeof where, "point %d (%.3f, %.3f) m", i, o.points[static_cast<std::size_t>(i)].x(),
                o.points[static_cast<std::size_t>(i)].y());
  std::string out = where;
  const Index n = o.size();
  for (const OutlineEdge& e : o.edges)
    if (e.from == i) return out + ", where " + e.name + " starts";
  for (const OutlineEdge& e : o.edges)
    if (e.to == i) return out + ", where " + e.name + " ends";
  for (const OutlineEdge& e : o.edges)
    if ((i - e.from + n) % n < (e.to - e.from + n) % n) return out + ", inside " + e.name;
  return out + (o.edges.empty() ? "" : ", on no named edge");
}

// a 4-boundary panel's corners: given, or chosen (and where they fell)
void print_corners(const GarmentDesc& g, const PanelDesc& d) {
  // as garment_grids() meshes it
  const ChosenCorners chosen =
      d.corners ? ChosenCorners{*d.corners, false, {}}
                : choose_corners(d.outline, d.grain_deg * M_PI / 180, {g.spacing_m, 0, 0}, g.smoothing);
  const Corners& c = chosen.corners;
  std::printf("      corners %s: bottom-left %s; bottom-right %s; top-right %s; top-left %s\n",
              d.corners              ? "given"
              : chosen.at_edge_ends ? "chosen (the edge ends nearest the corners of its box along the grain: the "
                                      "outline points nearest them fold the grid)"
                                    : "chosen (the outline points nearest the corners of its box along the grain)",
              corner_place(d.outline, c[0]).c_str(), corner_place(d.outline, c[1]).c_str(),
              corner_place(d.outline, c[2]).c_str(), corner_place(d.outline, c[3]).c_str());
  const PanelGrid grid = d.corners ? coons_grid(d.outline, *d.corners, {g.spacing_m, 0, 0}, g.smoothing) : chosen.grid;
  if (grid.edge_ends_dropped)
    std::printf("      the ends of edges inside its sides are not nodes (keeping them folds the grid): seams there end "
                "between two nodes\n");
}

// prints what a scene builds without simulating it
int check_scene(const SceneDesc& scene) {
  const auto sim = build_simulation(scene);
  const ClothModel& m = sim->model();
  std::printf("%s: scene '%s' is valid\n", scene.path.c_str(), scene.name.c_str());
  std::printf("  particles %d, triangles %lld, total mass %.4g kg\n", m.num_particles,
              static_cast<long long>(m.triangles.cols()), m.mass_kg.sum());
  for (const LinkSet& s : m.links) std::printf("  %s links %d\n", s.family.c_str(), s.size());
  std::printf("  bend hinges %d\n", m.hinges.size());
  if (m.membranes.size() > 0) std::printf("  membrane triangles %d\n", m.membranes.size());
  if (scene.garment) {
    // a garment: each panel's grid, each seam's pairs
    std::printf("  garment %s, %s grid at %.3g m\n", scene.garment->pattern_file.c_str(), mesh_name(scene.garment->mesh),
                scene.garment->spacing_m);
    for (std::size_t k = 0; k < m.panels.size(); ++k) {
      const PanelRange& p = m.panels[k];
      Index nodes = 0;
      for (Index q : p.node) nodes += q >= 0 ? 1 : 0;
      std::printf("    panel %s: %d particles on a %d x %d lattice", p.name.c_str(), nodes, p.count_u, p.count_v);
      if (p.cells_off_grain > 0)
        std::printf(", %d cells fitted nearer the grain (up to %.1f degrees)", p.cells_off_grain,
                    p.worst_grain_error_rad * 180 / M_PI);
      if (p.cells_membrane > 0) std::printf(", %d cells as membrane elements", p.cells_membrane);
      std::printf("\n");
      if (scene.garment->mesh == GarmentDesc::Mesh::coons) print_corners(*scene.garment, scene.garment->panels[k]);
    }
    if (const auto* seams = sim->forces().find<SeamForce>()) {
      std::vector<int> pairs(static_cast<std::size_t>(seams->pairs().num_seams()), 0);
      for (Index s : seams->pairs().seam) ++pairs[static_cast<std::size_t>(s)];
      for (std::size_t s = 0; s < pairs.size(); ++s)
        std::printf("    seam %s: %d pairs\n", seams->pairs().seam_names[s].c_str(), pairs[s]);
    }
  }
  std::printf("  forces:");
  for (const std::string& f : sim->forces().names()) std::printf(" %s", f.c_str());
  std::printf("\n  colliders:");
  for (const auto& c : sim->colliders()) {
    std::printf(" %s", c->name().c_str());
    if (const auto* m = dynamic_cast<const MeshCollider*>(c.get()))
      std::printf(" (%d triangles, grid %dx%dx%d)", int(m->mesh().num_faces()), int(m->grid().cells()[0]),
                  int(m->grid().cells()[1]), int(m->grid().cells()[2]));
  }
  std::printf("%s\n", sim->colliders().empty() ? " none" : "");
  std::printf("  integrator %s, step %.4g s (stable bound %.4g s), %lld steps per frame, %lld frames\n",
              sim->integrator().name().c_str(), sim->step_s(), sim->stable_step_s(),
              std::llround(1 / (scene.frame_rate_hz * sim->step_s())),
              static_cast<long long>(scene.frame_count()));
  // each method's largest stable step on these links, next to the chosen step
  const Real rate = stiffness_rate_bound(m);
  std::printf("  largest stable steps (Gershgorin bound):");
  for (const std::string& name : integrator_names()) {
    const Real limit = make_integrator(name)->stability_limit();
    if (!std::isfinite(limit)) std::printf(" %s any;", name.c_str());
    else if (limit > 0 && rate > 0) std::printf(" %s %.3g s;", name.c_str(), limit / rate);
    else std::printf(" %s none;", name.c_str());
  }
  std::printf(" chosen %.3g s\n", sim->step_s());
  const RenderDesc& rd = scene.render;
  std::printf("  render %dx%d, %dx MSAA, camera %s framing the %s\n", rd.width_px, rd.height_px, rd.msaa,
              rd.camera_position_m ? "explicit" : rd.camera.c_str(), rd.frame_last ? "last frame" : "clip");
  std::printf("  look: %s shading, tone map %s, environment %s, ambient occlusion %s, edges %s, subdivision %d, "
              "thickness %s, backdrop %s\n",
              rd.cloth_shading ? "cloth" : "Blinn-Phong", rd.filmic ? "filmic" : "none",
              rd.studio_environment ? "studio" : rd.environment_file.empty() ? "none" : rd.environment_file.c_str(),
              rd.ambient_occlusion ? "on" : "off", scene.garment && rd.cloth_edges_outline ? "on the outline" : "as simulated",
              rd.display_subdivision,
              rd.cloth_thickness_m ? (std::to_string(*rd.cloth_thickness_m) + " m").c_str() : "the fabric's",
              rd.studio_backdrop ? "studio" : "horizon");
  std::printf("  output %s\n", scene.output_dir.c_str());
  return kExitOk;
}

// the options of the stage subcommands
struct StageArgs {
  SceneArgs scene;
  int jobs = 0;
  bool partial = false, force = false, resume = false;
  double checkpoint_s = 1.0;
  StageOptions stage() const {
    StageOptions o{scene.quiet, scene.output_dir, jobs, partial};
    o.checkpoint_s = checkpoint_s;
    return o;
  }
};

void add_jobs(CLI::App& sub, StageArgs& a) {
  sub.add_option("-j,--jobs", a.jobs, "Render processes (default: one per core)")->check(CLI::Range(0, 256));
}
void add_checkpoint(CLI::App& sub, StageArgs& a) {
  sub.add_option("--checkpoint-s", a.checkpoint_s, "Wall time between checkpoints, s (default 1; 0: after every frame; -1: none)")
      ->check(CLI::Range(-1.0, 1e6));
}
void add_partial(CLI::App& sub, StageArgs& a) {
  sub.add_flag("--partial", a.partial,
               "Also a cache whose simulation did not complete (diverged, stopped or killed): its frames so far");
}

}  // namespace

std::vector<Subcommand> stage_commands() {
  std::vector<Subcommand> c;
  c.push_back({"simulate", "Simulate a scene: <output>/cache/frame_NNNN.obj and manifest.json", [](CLI::App& sub) {
                 auto a = std::make_shared<StageArgs>();
                 add_scene(sub, a->scene);
                 add_output(sub, a->scene);
                 add_dt(sub, a->scene);
                 sub.add_flag("--resume", a->resume,
                              "Continue an interrupted run of the same inputs from its checkpoint, with the same results "
                              "as a run that was not interrupted (from the start where there is none)");
                 add_checkpoint(sub, *a);
                 return Runner([a] {
                   SimulateOptions o;
                   o.quiet = a->scene.quiet;
                   o.output_dir = a->scene.output_dir;
                   o.resume = a->resume;
                   o.checkpoint_s = a->checkpoint_s;
                   return run_simulate(load_scene(a->scene), o);
                 });
               }});
  c.push_back({"render", "Render the cache to <output>/frames/NNNN.png at the scene's [render] size", [](CLI::App& sub) {
                 auto a = std::make_shared<StageArgs>();
                 add_scene(sub, a->scene);
                 add_output(sub, a->scene);
                 add_jobs(sub, *a);
                 add_partial(sub, *a);
                 add_frame_over(sub, a->scene);
                 return Runner([a] { return run_render(load_scene(a->scene), a->stage()); });
               }});
  c.push_back({"encode", "Encode <output>/frames/*.png into <output>/<scene>.mp4 (H.264, yuv420p, BT.709)",
               [](CLI::App& sub) {
                 auto a = std::make_shared<StageArgs>();
                 add_scene(sub, a->scene);
                 add_output(sub, a->scene);
                 add_partial(sub, *a);
                 return Runner([a] { return run_encode(load_scene(a->scene), a->stage()); });
               }});
  c.push_back({"run", "Simulate, render and encode; a stage whose outputs are current is skipped", [](CLI::App& sub) {
                 auto a = std::make_shared<StageArgs>();
                 add_scene(sub, a->scene);
                 add_output(sub, a->scene);
                 add_jobs(sub, *a);
                 add_dt(sub, a->scene);
                 sub.add_flag("-f,--force", a->force,
                              "Redo every stage even when its outputs are current (from the start: an interrupted "
                              "simulation is not resumed); the earlier results stay until the new ones are complete");
                 add_checkpoint(sub, *a);
                 add_frame_over(sub, a->scene);
                 return Runner([a] { return run_all(load_scene(a->scene), a->stage(), a->force); });
               }});
  c.push_back({"check", "Validate a scene file and print what it would build; writes nothing", [](CLI::App& sub) {
                 auto a = std::make_shared<SceneArgs>();
                 add_scene(sub, *a);
                 return Runner([a] { return check_scene(load_scene(*a)); });
               }});
  return c;
}

}  // namespace drape::cli

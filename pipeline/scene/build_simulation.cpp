#include "pipeline/scene/build_simulation.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <stdexcept>

#include "sim/collision/mesh_collider.h"
#include "sim/collision/surface_contact.h"
#include "sim/collision/moving_body.h"
#include "sim/collision/self_contact.h"
#include "sim/forces/hold_force.h"
#include "sim/forces/air_drag.h"
#include "sim/forces/gravity.h"
#include "sim/forces/repulsion.h"
#include "sim/forces/seam_force.h"
#include "sim/forces/spring_force.h"

namespace drape {

namespace {

// the energy a healthy run can never gain: every particle falling across the scene's box
Real energy_budget_J(const SceneDesc& scene, const ClothModel& model) {
  Eigen::AlignedBox<Real, 3> box;
  for (Index p = 0; p < model.num_particles; ++p) box.extend(model.rest_position_m.col(p));
  for (const ColliderDesc& c : scene.colliders) {
    if (c.type == ColliderType::sphere) {
      box.extend(c.center_m + Vec3::Constant(c.radius_m));
      box.extend(c.center_m - Vec3::Constant(c.radius_m));
    } else {
      box.extend(c.point_m);
    }
  }
  const Real g = scene.gravity_m_s2 ? scene.gravity_m_s2->norm() : 0;
  return model.mass_kg.sum() * g * box.diagonal().norm() + 1.0;
}

}  // namespace

// h_s: the step the run takes; the model: for the bending's bound
IntegratorOptions integrator_options(const SceneDesc& scene, const ClothModel& model, Real h_s) {
  IntegratorOptions o = scene.solver;
  o.implicit_bending = scene.bending == SceneDesc::Bending::implicit ||
                       (scene.bending == SceneDesc::Bending::automatic && !explicit_bending_stable(model, h_s));
  return o;
}

PanelPlacement placement_around(const SceneDesc& scene, const PanelDesc& panel) {
  const PanelDesc::Around& a = *panel.around;
  const ColliderDesc* form = nullptr;
  for (const ColliderDesc& c : scene.colliders)
    if (c.type == ColliderType::dress_form && form == nullptr) form = &c;
  if (form == nullptr)
    throw SceneError(scene.garment->pattern_file, a.line, a.key,
                     "panel '" + panel.outline.panel + "': placement \"around\" a body part needs a dress_form collider in " +
                         scene.path);
  const DressFormLevels lv = dress_form_levels(form->dress_form);
  const std::map<std::string, Real> level{{"legs", lv.legs},   {"hip", lv.hip},           {"waist", lv.waist},
                                          {"bust", lv.bust},   {"shoulder", lv.shoulder}, {"neck", lv.neck_base}};
  const Vec3 base = form->dress_form.base_m;
  const Real height = base.y() + level.at(a.part);
  // the cylinder: the body's widest reach at that height, plus the clearance
  const Real radius = section_radius(make_dress_form(form->dress_form), height, base) + a.clearance_m;
  Real x_lo = std::numeric_limits<Real>::infinity(), x_hi = -x_lo;
  for (const Vec2& q : panel.outline.points) x_lo = std::min(x_lo, q.x()), x_hi = std::max(x_hi, q.x());
  PanelPlacement p;
  p.kind = PanelPlacement::Kind::cylinder;
  p.origin_m = Vec3(base.x(), height - a.pattern_y_m, base.z());
  p.radius_m = radius;
  p.angle_deg = a.centre_deg - (x_lo + x_hi) / 2 / radius * 180 / M_PI;
  return p;
}

AssemblySettings assembly_settings(const SceneDesc& scene) {
  const GarmentDesc& g = *scene.garment;
  AssemblySettings a;
  a.gap_tolerance_m = g.gap_tolerance_m;
  a.weld = welds_seams(scene);
  a.weld_gap_m = g.weld_gap_m;
  a.gravity_m_s2 = scene.gravity_m_s2.value_or(Vec3::Zero());
  a.air_drag_N_s_per_m3 = scene.air_drag_N_s_per_m3.value_or(0);
  a.stage1_gravity_scale = g.assembly_gravity_scale;
  a.stage1_air_drag_N_s_per_m3 = g.assembly_air_drag_N_s_per_m3;
  a.stage1_friction_scale = g.assembly_friction_scale;
  a.pull_doubling_s = g.pull_doubling_s;
  a.max_pull_scale = g.max_pull_N_per_m > 0 ? g.max_pull_N_per_m / g.pull_N_per_m : 64;
  return a;
}

std::vector<PanelGrid> garment_grids(const SceneDesc& scene) {
  const GarmentDesc& g = *scene.garment;
  std::vector<PanelGrid> grids;
  for (const PanelDesc& p : g.panels) {
    const Real grain = p.grain_deg * M_PI / 180;
    try {
      if (g.mesh == GarmentDesc::Mesh::uniform)
        grids.push_back(uniform_grid(p.outline, g.spacing_m, grain));
      else
        grids.push_back(p.corners ? coons_grid(p.outline, *p.corners, {g.spacing_m, 0, 0}, g.smoothing)
                                  : choose_corners(p.outline, grain, {g.spacing_m, 0, 0}, g.smoothing).grid);
    } catch (const PatternError& e) {
      throw std::invalid_argument(g.pattern_file + ": " + e.what());
    }
  }
  return grids;
}

namespace {

// How far a panel moves up so that its edges labelled as [garment.hold] asks start at the
// hold's height ([garment.hold] place = true): the hold's height less the edges' mean
// height (each outline segment weighted by its length) where the panel is placed, m; 0
// when it has no such edge or the hold does not place
Real hold_lift_m(const SceneDesc& scene, const PanelDesc& d, const PanelPlacement& place) {
  const GarmentDesc& g = *scene.garment;
  if (!g.hold || !g.hold->place) return 0;
  Real length = 0, moment = 0;
  for (const OutlineEdge& e : d.outline.edges) {
    if (e.label != g.hold->label) continue;
    const std::vector<Vec2> pts = d.outline.edge_points(e);
    for (std::size_t q = 0; q + 1 < pts.size(); ++q) {
      const Vec3 a = place.place(pts[q]), b = place.place(pts[q + 1]);
      const Real l = (b - a).norm();
      length += l;
      moment += l * (a.y() + b.y()) / 2;
    }
  }
  return length > 0 ? g.hold->height_m - moment / length : 0;
}

// where a garment panel goes: its placement (around a body part, or flat as given), moved
// up or down by lift_m (its PanelRange::lifted_m, from hold_lift_m)
PanelPlacement garment_placement(const SceneDesc& scene, const PanelDesc& d, Real lift_m) {
  PanelPlacement place = d.around ? placement_around(scene, d) : d.placement;
  place.origin_m.y() += lift_m;
  return place;
}

// the cloth: a garment's panels meshed, placed and joined into one model, or the scene's sheet
ClothModel build_cloth(const SceneDesc& scene, std::vector<PanelGrid>& grids) {
  ClothBuilder builder;
  std::vector<Real> lifts;  // each garment panel's hold_lift_m
  if (scene.garment) {
    grids = garment_grids(scene);
    lifts.assign(grids.size(), 0);
    for (std::size_t k = 0; k < grids.size(); ++k) {
      const PanelDesc& d = scene.garment->panels[k];
      PanelSpec p;
      p.name = d.outline.panel;
      p.grid = grids[k];
      p.placement = garment_placement(scene, d, 0);
      lifts[k] = hold_lift_m(scene, d, p.placement);
      p.placement.origin_m.y() += lifts[k];
      p.fabric = scene.sheet.fabric;
      p.grain_angle_deg = d.grain_deg;
      p.off_grain_cells = scene.garment->off_grain_cells;
      p.in_plane = scene.garment->in_plane;
      for (const std::string& e : d.pin_edges)
        for (Index node : grids[k].edge(p.name, e).nodes) p.pins.push_back(node);
      builder.add_panel(std::move(p));
    }
  } else {
    builder.add_sheet(scene.sheet);
  }
  ClothModel model = [&] {
    try {
      return builder.finalize();
    } catch (const std::invalid_argument& e) {
      if (!scene.garment) throw;
      throw std::invalid_argument(scene.garment->pattern_file + ": " + e.what());
    }
  }();
  for (const PanelRange& p : model.panels)
    if (p.cells_off_grain > 0)
      std::fprintf(stderr,
                   "warning: %s: panel '%s': %lld cells turn too far from the grain for their links to carry the "
                   "fabric's stiffness at their angle; they take the nearest angle that fits (up to %.1f degrees off)%s\n",
                   scene.garment ? scene.garment->pattern_file.c_str() : scene.path.c_str(), p.name.c_str(),
                   static_cast<long long>(p.cells_off_grain), p.worst_grain_error_rad * 180 / M_PI,
                   p.cells_squashed > 0 ? (", " + std::to_string(p.cells_squashed) +
                                           " of them so squashed onto the outline that they are fitted as the square of "
                                           "their area").c_str()
                                        : "");
  const bool all_membrane = scene.garment ? scene.garment->in_plane == InPlane::membrane
                                          : scene.sheet.in_plane == InPlane::membrane;
  for (const PanelRange& p : model.panels) {
    if (p.cells_membrane == 0 || all_membrane) continue;
    // a quarter of a panel is more than its boundary: a grid that skews its cells so
    const bool many = 4 * p.cells_membrane > p.cells;
    std::fprintf(stderr,
                 "%s: %s: panel '%s': %lld of its %lld cells are too squashed or too far from the grain for their "
                 "links to carry the fabric's stiffness; membrane elements carry it%s\n",
                 many ? "warning" : "note", scene.garment ? scene.garment->pattern_file.c_str() : scene.path.c_str(),
                 p.name.c_str(), static_cast<long long>(p.cells_membrane), static_cast<long long>(p.cells),
                 many ? " (a 4-boundary grid on the wrong corners skews its cells so: `drape check` prints the corners)"
                      : "");
  }
  if (scene.garment)
    for (std::size_t k = 0; k < model.panels.size(); ++k) {
      const PanelDesc& d = scene.garment->panels[k];
      const Real lift = lifts[k];
      if (lift == 0) continue;
      model.panels[k].lifted_m = lift;
      std::fprintf(stderr, "note: %s: panel '%s' starts %.1f mm %s, its '%s' edges at the hold's height %.3f m\n",
                   scene.garment->pattern_file.c_str(), d.outline.panel.c_str(), 1000 * std::abs(lift),
                   lift > 0 ? "higher" : "lower", scene.garment->hold->label.c_str(), scene.garment->hold->height_m);
    }
  return model;
}

// a garment's seams: each side's nodes, paired (sides of different lengths by fraction, the
// longer eased in, with a warning); their lines go into the model for the caches
SeamPairs pair_seams(const SceneDesc& scene, ClothModel& model, const std::vector<PanelGrid>& grids) {
  const GarmentDesc& g = *scene.garment;
  const Real stiffness = g.stitch_stiffness_N_per_m ? *g.stitch_stiffness_N_per_m
                                                    : map_to_grid(scene.sheet.fabric, g.spacing_m, g.spacing_m).stretch_u_N_per_m;
  SeamPairs pairs;
  // the seam bends like a hinge of the cloth at this spacing (the mean of weft and warp)
  const GridConstants bend = map_to_grid(scene.sheet.fabric, g.spacing_m, g.spacing_m);
  auto panel_index = [&](const std::string& name) {
    for (std::size_t k = 0; k < g.panels.size(); ++k)
      if (g.panels[k].outline.panel == name) return k;
    throw std::invalid_argument(g.pattern_file + ": no panel named '" + name + "'");
  };
  for (std::size_t s = 0; s < g.seams.size(); ++s) {
    const SeamSpec& seam = g.seams[s];
    pairs.seam_names.push_back(seam.name);
    try {
      const std::size_t ia = panel_index(seam.a.panel), ib = panel_index(seam.b.panel);
      const SeamSideNodes a = seam_side(seam.name, model.panels[ia], grids[ia], seam.a);
      const SeamSideNodes b = seam_side(seam.name, model.panels[ib], grids[ib], seam.b);
      model.seam_lines.push_back({seam.name, a.particles, b.particles});
      const Real diff = std::abs(a.length_m - b.length_m);
      if (!seam.gathered && diff > std::max(g.gap_tolerance_m, 0.005 * std::max(a.length_m, b.length_m)))
        std::fprintf(stderr,
                     "warning: %s: seam '%s': sides of %.1f mm (panel '%s', edge '%s', %zu nodes) and %.1f mm (panel "
                     "'%s', edge '%s', %zu nodes) differ by %.1f mm; paired by arc-length fraction, the longer eased in\n",
                     g.pattern_file.c_str(), seam.name.c_str(), 1000 * a.length_m, seam.a.panel.c_str(), seam.a.edge.c_str(),
                     a.particles.size(), 1000 * b.length_m, seam.b.panel.c_str(), seam.b.edge.c_str(), b.particles.size(),
                     1000 * diff);
      pair_seam(static_cast<Index>(s), a, b, g.pull_N_per_m, stiffness, scene.sheet.fabric.damping_N_s_per_m,
                (bend.bend_u_N_m + bend.bend_v_N_m) / 2, g.spacing_m, pairs);
    } catch (const PatternError& e) {
      throw std::invalid_argument(g.pattern_file + ": " + e.what());
    }
  }
  // The seam pairs in the implicit methods' matrix pattern (exact blocks, tested against
  // finite differences), unless the scene asks for their diagonal blocks only: measured
  // (docs/garments.md), the diagonal-only seams diverge on the 3 cm uniform
  // skirt under implicit Euler at 2 ms and stretch the 2 cm skirt to 7.4 %, against
  // 1.6 % coupled; at 1 cm they hold and cost 2.5x fewer CG iterations
  if (g.seam_jacobian_full) seam_couplings(pairs, model.coupled);
  return pairs;
}

// [garment.hold]: the particles of every panel edge labelled as asked, once each, held at
// the height by a spring of one stretch link's stiffness at the garment's spacing
std::unique_ptr<HoldForce> hold_force(const SceneDesc& scene, const ClothModel& model,
                                      const std::vector<PanelGrid>& grids) {
  const GarmentDesc& g = *scene.garment;
  std::vector<Index> held;
  for (std::size_t k = 0; k < g.panels.size(); ++k)
    for (const OutlineEdge& e : g.panels[k].outline.edges)
      if (e.label == g.hold->label)
        for (Index node : grids[k].edge(g.panels[k].outline.panel, e.name).nodes)
          held.push_back(model.panels[k].node[static_cast<std::size_t>(node)]);
  std::sort(held.begin(), held.end());
  held.erase(std::unique(held.begin(), held.end()), held.end());
  if (held.empty())
    throw SceneError(scene.path, g.hold->line, "garment.hold.label",
                     "no edge of " + g.pattern_file + " is labelled '" + g.hold->label + "'");
  const Real k = map_to_grid(scene.sheet.fabric, g.spacing_m, g.spacing_m).stretch_u_N_per_m;
  return std::make_unique<HoldForce>(std::move(held), g.hold->height_m, k, scene.sheet.fabric.damping_N_s_per_m);
}

// the forces: one spring force per link family present, then the external fields, then a
// garment's seams
ForceSet build_forces(const SceneDesc& scene, ClothModel& model, const std::vector<PanelGrid>& grids) {
  ForceSet forces;
  add_spring_forces(model, forces);
  // a garment with seams has a first stage (the seams closing: sim/assembly, which sets
  // its gravity, drag and friction) and needs a drag force for it; one without seams (a
  // single panel laid out, as in a drape test) has no first stage
  const bool assembling = scene.garment && !scene.garment->seams.empty();
  if (scene.gravity_m_s2) forces.add(std::make_unique<GravityForce>(*scene.gravity_m_s2));
  if (scene.repulsion)
    forces.add(std::make_unique<RepulsionForce>(model, scene.repulsion->first, scene.repulsion->second));
  if (assembling || scene.air_drag_N_s_per_m3)
    forces.add(std::make_unique<AirDragForce>(scene.air_drag_N_s_per_m3.value_or(0)));
  if (scene.garment) {
    SeamPairs pairs = pair_seams(scene, model, grids);
    if (pairs.size() > 0) forces.add(std::make_unique<SeamForce>(std::move(pairs)));
    if (scene.garment->hold) forces.add(hold_force(scene, model, grids));
  }
  return forces;
}

// one body of the scene's: a triangle mesh, still, moving by keyframes or deforming by a
// sequence of frames
std::unique_ptr<Collider> body_collider(const SceneDesc& scene, const ColliderDesc& c) {
  MeshRepair rep;
  // an unreadable body is bad input: the scene file, the line and the key that name it
  auto bad_body = [&](const std::exception& e) {
    return SceneError(scene.path, c.file_line,
                      "colliders[" + std::to_string(c.index) + "]." + (c.sequence.empty() ? "file" : "sequence"), e.what());
  };
  TriangleMesh mesh;
  try {
    mesh = collider_mesh(c, &rep);
  } catch (const std::runtime_error& e) {
    throw bad_body(e);
  }
  if (rep.merged_vertices + rep.dropped_degenerate + rep.open_edges + rep.nonmanifold_edges + rep.flipped_faces > 0 ||
      rep.turned_outward)
    std::fprintf(stderr, "warning: %s: %s\n", c.file.c_str(), rep.summary().c_str());
  const std::array<Index, 3> cells = c.cells[0] > 0 ? c.cells : MeshCollider::automatic_cells(mesh, c.offset_m);
  if (!c.sequence.empty()) {
    std::vector<BodyFrame> frames;
    try {
      frames = collider_mesh_sequence(c, mesh);
    } catch (const std::runtime_error& e) {
      throw bad_body(e);
    }
    auto body = std::make_unique<DeformingMeshCollider>(std::move(mesh.faces), std::move(frames), cells, c.offset_m,
                                                        c.friction);
    body->set_surface_contact(c.surface_contact);
    return body;
  }
  if (c.keyframes.empty()) {
    auto body = std::make_unique<MeshCollider>(std::move(mesh), cells, c.offset_m, c.friction);
    body->set_surface_contact(c.surface_contact);
    return body;
  }
  auto body = std::make_unique<MovingMeshCollider>(std::move(mesh), cells, c.offset_m, c.friction, c.keyframes);
  body->set_surface_contact(c.surface_contact);
  return body;
}

// the colliders, in the order the scene lists them; cloth self-contact last, when asked for
// (a garment's seam pairs, `joined`, exempt from it across their seams)
std::vector<std::unique_ptr<Collider>> build_colliders(const SceneDesc& scene, const ClothModel& model,
                                                       const std::vector<std::pair<Index, Index>>& joined) {
  std::vector<std::unique_ptr<Collider>> colliders;
  for (const ColliderDesc& c : scene.colliders) {
    if (c.type == ColliderType::sphere)
      colliders.push_back(std::make_unique<SphereCollider>(c.center_m, c.radius_m, c.offset_m, c.friction));
    else if (c.type == ColliderType::plane)
      colliders.push_back(std::make_unique<PlaneCollider>(c.point_m, c.normal, c.offset_m, c.friction));
    else
      colliders.push_back(body_collider(scene, c));
  }
  if (scene.self_contact)
    colliders.push_back(std::make_unique<SelfContact>(model, scene.self_contact->first, scene.self_contact->second, joined));
  return colliders;
}

// the step the run takes: the scene's, or for step_s = "auto" 0.9 of the integrator's
// stable step on these links, at most a frame
Real run_step_s(const SceneDesc& scene, const ClothModel& model) {
  SceneDesc timing = scene;
  if (scene.step_auto) {
    const Real rate = stiffness_rate_bound(model);
    const Real limit = make_integrator(scene.integrator)->stability_limit();
    if (rate > 0 && limit <= 0)
      throw std::invalid_argument(scene.path + ": simulation.step_s: \"auto\" needs a stable step, and " +
                                  scene.integrator + " has none on undamped links (use leapfrog or rk4)");
    if (!std::isfinite(limit))
      throw std::invalid_argument(scene.path + ": simulation.step_s: \"auto\" picks the largest stable step, and " +
                                  scene.integrator + " is stable at any step: give a number (s), chosen for accuracy");
    if (rate > 0) timing.step_s = std::min(timing.step_s, 0.9 * limit / rate);
  }
  return timing.effective_step_s();
}

// A garment panel laid out a little into a body (GarmentCode puts the flared skirt's back
// panel 2.25 cm into the mean body at the buttocks) would start with particles inside it,
// which the first frames' contact then pushes out one by one, straining the panel. Such a
// panel is moved out rigidly along its outer side (a cylinder placement: to a larger
// radius) by the least distance, to 1 mm, that leaves none of its particles deeper in any
// body than the body's contact offset, plus that offset (recorded in the panel's
// PanelRange::moved_clear_m); a panel with pinned particles stays where it was placed,
// with a warning.
constexpr Real kClearStep_m = 0.001, kClearMost_m = 0.25;

Matrix3X panel_positions(const ClothModel& m, const PanelRange& p, Index end, const PanelPlacement& place, Real out_m) {
  Matrix3X x(3, end - p.first);
  PanelPlacement moved = place;
  if (place.kind == PanelPlacement::Kind::cylinder) moved.radius_m += out_m;
  else moved.origin_m += out_m * place.rotation.col(2);
  for (Index i = p.first; i < end; ++i) x.col(i - p.first) = moved.place(m.rest_uv_m.col(i));
  return x;
}

Index inside_any(const std::vector<std::unique_ptr<Collider>>& colliders, const Matrix3X& x) {
  Index n = 0;
  for (const auto& c : colliders) n += std::max<Index>(0, c->count_inside(x));
  return n;
}

void clear_panels_of_bodies(const SceneDesc& scene, ClothModel& m, const std::vector<std::unique_ptr<Collider>>& colliders) {
  const GarmentDesc& g = *scene.garment;
  Real offset = 0;
  for (const ColliderDesc& c : scene.colliders) offset = std::max(offset, c.offset_m);
  for (std::size_t k = 0; k < m.panels.size(); ++k) {
    PanelRange& p = m.panels[k];
    const Index end = k + 1 < m.panels.size() ? m.panels[k + 1].first : m.num_particles;
    const Index inside = inside_any(colliders, m.rest_position_m.middleCols(p.first, end - p.first));
    if (inside == 0) continue;
    bool pinned = false;
    for (Index i = p.first; i < end; ++i) pinned |= m.pinned[static_cast<std::size_t>(i)] != 0;
    const PanelPlacement place = garment_placement(scene, g.panels[k], p.lifted_m);
    if (!pinned && g.clear_bodies) {
      // the least whole number of millimetres that clears it: doubled until clear, then halved
      Index lo = 0, hi = 1;
      const auto clear = [&](Index mm) { return inside_any(colliders, panel_positions(m, p, end, place, mm * kClearStep_m)) == 0; };
      while (hi * kClearStep_m <= kClearMost_m && !clear(hi)) lo = hi, hi *= 2;
      if (hi * kClearStep_m <= kClearMost_m) {
        while (hi - lo > 1) {
          const Index mid = (lo + hi) / 2;
          (clear(mid) ? hi : lo) = mid;
        }
        const Real out = hi * kClearStep_m + offset;
        m.rest_position_m.middleCols(p.first, end - p.first) = panel_positions(m, p, end, place, out);
        p.moved_clear_m = out;
        std::fprintf(stderr,
                     "note: %s: panel '%s': %lld of its %lld particles were laid out inside a body; the panel starts "
                     "%.1f mm further out along its outer side, clear of it\n",
                     g.pattern_file.c_str(), p.name.c_str(), static_cast<long long>(inside),
                     static_cast<long long>(end - p.first), 1000 * out);
        continue;
      }
    }
    std::fprintf(stderr,
                 "warning: %s: panel '%s': %lld of its %lld particles start inside a body%s; the first frames' contact "
                 "pushes them out (place the panel clear of the body for a clean start)\n",
                 g.pattern_file.c_str(), p.name.c_str(), static_cast<long long>(inside),
                 static_cast<long long>(end - p.first),
                 pinned ? " (the panel has pinned particles, so it stays where it was placed)"
                 : !g.clear_bodies ? " ([garment] clear_bodies = false)"
                                   : " and 25 cm along its outer side does not clear it");
  }
}

}  // namespace

std::unique_ptr<Simulator> build_simulation(const SceneDesc& scene) {
  std::vector<PanelGrid> grids;
  ClothModel model = build_cloth(scene, grids);
  ForceSet forces = build_forces(scene, model, grids);
  // the particles a garment's seams join: each pair's node and the other side's nodes
  const SeamForce* seams = forces.find<SeamForce>();
  std::vector<std::unique_ptr<Collider>> colliders =
      build_colliders(scene, model, seams ? seam_joins(seams->pairs()) : std::vector<std::pair<Index, Index>>{});
  // each body with surface contact: the force that holds the cloth's triangles off its vertices
  for (std::size_t i = 0; i < colliders.size(); ++i)
    if (std::shared_ptr<const SurfacePairs> pairs = colliders[i]->surface_pairs(); pairs && i < scene.colliders.size())
      forces.add(std::make_unique<SurfaceContactForce>(std::move(pairs), scene.colliders[i].surface_stiffness_N_per_m3));
  if (scene.garment) clear_panels_of_bodies(scene, model, colliders);
  const Real step_s = run_step_s(scene, model);
  DivergenceLimits limits;
  limits.max_strain = scene.max_strain;
  limits.max_energy_growth_J = energy_budget_J(scene, model);
  const IntegratorOptions options = integrator_options(scene, model, step_s);
  auto sim = std::make_unique<Simulator>(std::move(model), std::move(forces), std::move(colliders),
                                         make_integrator(scene.integrator, options), step_s, limits);
  if (scene.strain_limit > 0) sim->set_strain_limit(scene.strain_limit, scene.strain_limit_iterations);
  if (scene.retry_strain() > 0) sim->set_step_retry(scene.retry_strain(), scene.step_retry_halvings);
  return sim;
}

}  // namespace drape

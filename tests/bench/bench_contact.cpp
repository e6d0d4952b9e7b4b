// The seed's Table 2: contact search and response per step for a cloth draping on the
// 15,000-triangle dress form, brute force against the uniform grid at 1, 5, 10, 15 and 20
// cells per axis and the automatic choice; and 40,000 particles on 100,000 triangles.
#include <benchmark/benchmark.h>

#include <memory>
#include <random>

#include "pipeline/scene/build_simulation.h"
#include "pipeline/scene/scene.h"
#include "sim/collision/mesh_collider.h"

namespace drape {
namespace {

// the bundled dress-form drape at 0.4 s: the cloth on the shoulders and bust
struct Drape {
  std::unique_ptr<Simulator> sim;
  TriangleMesh form;
  Matrix3X x_prev, x_next, v;
  Drape() {
    SceneDesc s = parse_scene_file(std::string(DRAPE_SOURCE_DIR) + "/scenes/dress_form/scene.toml");
    s.colliders[0].dress_form.triangles = 15100;
    sim = build_simulation(s);
    sim->advance_to(0.4);
    form = make_dress_form(s.colliders[0].dress_form);
    x_prev = sim->state().x_m;
    v = sim->state().v_m_per_s;
    // the next unconstrained positions: one step of motion plus gravity's pull
    x_next = x_prev + sim->step_s() * v;
    x_next.row(1).array() -= 9.81 * sim->step_s() * sim->step_s();
  }
};

Drape& drape() {
  static Drape d;
  return d;
}

// cells: -1 brute force, 0 automatic, else per axis
void contact_step(benchmark::State& state, const TriangleMesh& mesh, const ClothModel& model, const Matrix3X& x_prev,
                  const Matrix3X& x_next, const Matrix3X& v0) {
  const Index n = static_cast<Index>(state.range(0));
  const std::array<Index, 3> cells = n > 0 ? std::array<Index, 3>{n, n, n} : MeshCollider::automatic_cells(mesh, 0.003);
  MeshCollider c(mesh, cells, 0.003, 0.4);
  c.set_brute_force(n < 0);
  Matrix3X x = x_next, v = v0;
  Contacts in_contact;
  in_contact.resize(static_cast<Index>(x.cols()));
  Index contacts = 0;
  for (auto _ : state) {
    x = x_next;
    v = v0;
    contacts = c.resolve(model, x_prev, x, v, in_contact);
    benchmark::DoNotOptimize(x.data());
  }
  state.counters["contacts"] = double(contacts);
  state.counters["cells_per_axis"] = double(cells[0]);
  state.counters["cells_y"] = double(cells[1]);
  state.counters["cells_z"] = double(cells[2]);
  state.counters["triangles"] = double(mesh.num_faces());
  state.counters["particles"] = double(x.cols());
}

void BM_Table2Contact(benchmark::State& state) {
  Drape& d = drape();
  contact_step(state, d.form, d.sim->model(), d.x_prev, d.x_next, d.v);
}
BENCHMARK(BM_Table2Contact)->Arg(-1)->Arg(1)->Arg(5)->Arg(10)->Arg(15)->Arg(20)->Arg(0)->Unit(benchmark::kMicrosecond);

// the whole leapfrog step of the drape (forces, integration and contact)
void BM_Table2Step(benchmark::State& state) {
  Drape& d = drape();
  for (auto _ : state) d.sim->advance(10);
  state.SetItemsProcessed(state.iterations() * 10);
}
BENCHMARK(BM_Table2Step)->Unit(benchmark::kMillisecond);

// 40,000 particles within 1 cm of a 100,000-triangle form, each moving 1 mm
void BM_LargeContact(benchmark::State& state) {
  static const TriangleMesh form = [] {
    DressFormSpec s;
    s.triangles = 100000;
    return make_dress_form(s);
  }();
  static Matrix3X x_prev, x_next;
  static ClothModel model;
  if (x_prev.cols() == 0) {
    std::mt19937 rng(5);
    std::uniform_int_distribution<Index> face(0, form.num_faces() - 1);
    std::uniform_real_distribution<Real> u(0, 1), off(-0.002, 0.01), step(-0.001, 0.001);
    const Index n = 40000;
    x_prev.resize(3, n);
    x_next.resize(3, n);
    for (Index p = 0; p < n; ++p) {
      const Index f = face(rng);
      Real a = u(rng), b = u(rng);
      if (a + b > 1) a = 1 - a, b = 1 - b;
      const Vec3 q = form.vertices_m.col(form.faces(0, f)) + a * (form.vertices_m.col(form.faces(1, f)) - form.vertices_m.col(form.faces(0, f))) +
                     b * (form.vertices_m.col(form.faces(2, f)) - form.vertices_m.col(form.faces(0, f)));
      x_prev.col(p) = q + off(rng) * face_normal(form, f);
      x_next.col(p) = x_prev.col(p) + Vec3(step(rng), step(rng), step(rng));
    }
    model.num_particles = n;
    model.pinned.assign(static_cast<std::size_t>(n), 0);
  }
  contact_step(state, form, model, x_prev, x_next, Matrix3X::Zero(3, x_prev.cols()));
}
BENCHMARK(BM_LargeContact)->Arg(10)->Arg(20)->Arg(30)->Arg(40)->Arg(60)->Arg(0)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace drape

BENCHMARK_MAIN();

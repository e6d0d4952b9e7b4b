// Contact with triangle meshes: the segment-triangle and closest-point kernels on hand
// cases, the grid search against brute force, mesh repair, and sheets on bodies.
#include <gtest/gtest.h>

#include <random>

#include "sim/builder/cloth_builder.h"
#include "sim/collision/mesh_collider.h"
#include "sim/collision/surface_contact.h"
#include "sim/forces/gravity.h"
#include "sim/forces/spring_force.h"
#include "sim/simulator.h"
#include "tests/support/sim_models.h"

namespace drape {
namespace {

// an axis-aligned box [lo, hi] as 12 outward triangles on 8 shared vertices
TriangleMesh box_mesh(const Vec3& lo, const Vec3& hi) {
  TriangleMesh m;
  m.vertices_m.resize(3, 8);
  for (int i = 0; i < 8; ++i)
    m.vertices_m.col(i) = Vec3(i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(), i & 4 ? hi.z() : lo.z());
  const int f[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                        {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  m.faces.resize(3, 12);
  for (int k = 0; k < 12; ++k) m.faces.col(k) << f[k][0], f[k][1], f[k][2];
  return m;
}

// a UV sphere of radius r: `rings` x `segments` quads as triangles, poles shared
TriangleMesh sphere_mesh(const Vec3& c, Real r, int rings, int segments) {
  TriangleMesh m;
  m.vertices_m.resize(3, 2 + (rings - 1) * segments);
  m.vertices_m.col(0) = c + Vec3(0, r, 0);
  m.vertices_m.col(1) = c - Vec3(0, r, 0);
  for (int i = 1; i < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      const Real th = M_PI * i / rings, ph = 2 * M_PI * j / segments;
      m.vertices_m.col(2 + (i - 1) * segments + j) = c + r * Vec3(std::sin(th) * std::cos(ph), std::cos(th), std::sin(th) * std::sin(ph));
    }
  std::vector<Eigen::Matrix<Index, 3, 1>> f;
  auto v = [&](int i, int j) { return Index(2 + (i - 1) * segments + (j % segments)); };
  for (int j = 0; j < segments; ++j) {
    f.push_back({0, v(1, j + 1), v(1, j)});
    f.push_back({1, v(rings - 1, j), v(rings - 1, j + 1)});
    for (int i = 1; i < rings - 1; ++i) {
      f.push_back({v(i, j), v(i, j + 1), v(i + 1, j)});
      f.push_back({v(i, j + 1), v(i + 1, j + 1), v(i + 1, j)});
    }
  }
  m.faces.resize(3, Index(f.size()));
  for (size_t k = 0; k < f.size(); ++k) m.faces.col(Index(k)) = f[k];
  return m;
}

TEST(SegmentTriangle, HandCases) {
  const Vec3 a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  SegmentHit h;
  EXPECT_TRUE(segment_triangle(Vec3(0.2, 0.2, 1), Vec3(0.2, 0.2, -1), a, b, c, h));
  EXPECT_NEAR(h.t, 0.5, 1e-15);
  EXPECT_NEAR(h.u, 0.2, 1e-15);
  // through the edge b-c shared with (b, d, c): both triangles report it
  const Vec3 d(1, 1, 0);
  EXPECT_TRUE(segment_triangle(Vec3(0.5, 0.5, 1), Vec3(0.5, 0.5, -1), a, b, c, h));
  EXPECT_TRUE(segment_triangle(Vec3(0.5, 0.5, 1), Vec3(0.5, 0.5, -1), b, d, c, h));
  // through a vertex
  EXPECT_TRUE(segment_triangle(Vec3(1, 0, 1), Vec3(1, 0, -1), a, b, c, h));
  // parallel, in the plane and beside it
  EXPECT_FALSE(segment_triangle(Vec3(-1, 0.2, 0), Vec3(2, 0.2, 0), a, b, c, h));
  EXPECT_FALSE(segment_triangle(Vec3(-1, 0.2, 0.1), Vec3(2, 0.2, 0.1), a, b, c, h));
  // touching at an end point
  EXPECT_TRUE(segment_triangle(Vec3(0.2, 0.2, 1), Vec3(0.2, 0.2, 0), a, b, c, h));
  EXPECT_NEAR(h.t, 1, 1e-15);
  EXPECT_TRUE(segment_triangle(Vec3(0.2, 0.2, 0), Vec3(0.2, 0.2, 1), a, b, c, h));
  EXPECT_NEAR(h.t, 0, 1e-15);
  // short of the plane, and outside the triangle
  EXPECT_FALSE(segment_triangle(Vec3(0.2, 0.2, 1), Vec3(0.2, 0.2, 0.01), a, b, c, h));
  EXPECT_FALSE(segment_triangle(Vec3(0.8, 0.8, 1), Vec3(0.8, 0.8, -1), a, b, c, h));
}

// The six segment tests alone: what triangles_cross must answer
static bool six_segment_tests(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& p, const Vec3& q, const Vec3& r) {
  SegmentHit h;
  return segment_triangle(a, b, p, q, r, h) || segment_triangle(b, c, p, q, r, h) || segment_triangle(c, a, p, q, r, h) ||
         segment_triangle(p, q, a, b, c, h) || segment_triangle(q, r, a, b, c, h) || segment_triangle(r, p, a, b, c, h);
}

TEST(TrianglesCross, AnswersAsTheSixSegmentTestsAlsoWhereTheyTouch) {
  // by hand: one through the other, side by side, touching at a vertex, an edge on the
  // other's face, coplanar apart
  const Vec3 a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  EXPECT_TRUE(triangles_cross(a, b, c, Vec3(0.2, 0.2, -1), Vec3(0.3, 0.2, 1), Vec3(0.2, 0.3, 1)));
  EXPECT_FALSE(triangles_cross(a, b, c, Vec3(0.2, 0.2, 0.1), Vec3(0.3, 0.2, 1), Vec3(0.2, 0.3, 1)));
  EXPECT_TRUE(triangles_cross(a, b, c, Vec3(0.2, 0.2, 0), Vec3(0.3, 0.2, 1), Vec3(0.2, 0.3, 1)));
  EXPECT_TRUE(triangles_cross(a, b, c, Vec3(0.2, 0.2, 0), Vec3(0.4, 0.2, 0), Vec3(0.3, 0.3, 1)));
  EXPECT_FALSE(triangles_cross(a, b, c, Vec3(2, 2, 0), Vec3(3, 2, 0), Vec3(2, 3, 0)));
  // random pairs at every scale of separation down to rounding, with vertices placed on
  // the other's plane or edges, shared with it, or a hair (1e-15 to 1e-3) off them: the
  // early plane test never changes the answer
  std::mt19937 rng(11);
  std::uniform_real_distribution<Real> u(-1, 1), w(0, 1);
  int hits = 0, misses = 0;
  for (int s = 0; s < 200000; ++s) {
    const Vec3 p(u(rng), u(rng), u(rng)), q(u(rng), u(rng), u(rng)), r(u(rng), u(rng), u(rng));
    const Vec3 n = (q - p).cross(r - p).normalized();
    const Real hair = std::pow(Real(10), -3 - 12 * w(rng)) * (s % 2 == 0 ? 1 : -1);
    // a point of the other triangle's plane: inside it, on an edge or at a vertex
    auto on_plane = [&](int kind) {
      const Real x = w(rng), y = w(rng) * (1 - x);
      switch (kind) {
        case 0: return Vec3(p + x * (q - p) + y * (r - p));
        case 1: return Vec3(p + x * (q - p));
        case 2: return q;
        default: return Vec3(p + 2 * x * (q - p) - y * (r - p));  // beside it
      }
    };
    Vec3 a0(u(rng), u(rng), u(rng)), b0(u(rng), u(rng), u(rng)), c0(u(rng), u(rng), u(rng));
    switch (s % 5) {
      case 0: break;  // anywhere
      case 1: a0 = on_plane(s / 5 % 4); break;
      case 2: a0 = on_plane(s / 5 % 4) + hair * n; break;
      case 3:  // all three a hair over the plane: thin slivers above it
        a0 = on_plane(0) + hair * n, b0 = on_plane(3) + hair * n, c0 = on_plane(s / 5 % 4) + 2 * hair * n;
        break;
      default: a0 = on_plane(s / 5 % 4) + hair * n, b0 = on_plane(s / 5 % 4) - 0.5 * hair * n; break;
    }
    const bool expected = six_segment_tests(a0, b0, c0, p, q, r);
    ASSERT_EQ(triangles_cross(a0, b0, c0, p, q, r), expected) << "pair " << s;
    ASSERT_EQ(triangles_cross(p, q, r, a0, b0, c0), expected) << "pair " << s << " swapped";
    (expected ? hits : misses) += 1;
  }
  // both answers well represented (measured with libstdc++'s distributions: 98,960
  // pairs meet, 101,040 do not); a quarter of the pairs each is asked for
  EXPECT_GT(hits, 50000);
  EXPECT_GT(misses, 50000);
}

// The vertex grid visits every vertex inside a box (and perhaps a few outside it, in the
// same cells), and with a keep list never one it leaves out (surface contact keeps out
// the duplicates a repaired mesh no longer uses); rebuilt with another list in place
TEST(VertexGrid, VisitsTheVerticesInABoxAndOnlyThoseItKeeps) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<Real> u(-1, 1);
  Matrix3X x(3, 2000);
  for (Index v = 0; v < x.cols(); ++v) x.col(v) = Vec3(u(rng), 0.5 * u(rng), 0.2 * u(rng));
  std::vector<char> every_third(2000, 0), none(2000, 0);
  for (std::size_t v = 0; v < every_third.size(); v += 3) every_third[v] = 1;
  VertexGrid grid;
  const std::vector<char>* lists[] = {nullptr, &every_third, &none};
  for (const std::vector<char>* keep : lists) {
    grid.build(x, 0.1, keep);
    for (int q = 0; q < 200; ++q) {
      const Vec3 c(u(rng), 0.5 * u(rng), 0.2 * u(rng)), half = 0.15 * Vec3(1 + u(rng), 1 + u(rng), 1 + u(rng));
      std::vector<char> seen(2000, 0);
      grid.for_each_in(c - half, c + half, [&](Index v) {
        EXPECT_FALSE(seen[static_cast<std::size_t>(v)]) << "visited twice";
        seen[static_cast<std::size_t>(v)] = 1;
      });
      for (Index v = 0; v < x.cols(); ++v) {
        const bool kept = !keep || (*keep)[static_cast<std::size_t>(v)];
        const bool inside = ((x.col(v) - c).array().abs() <= half.array()).all();
        if (!kept) {
          ASSERT_FALSE(seen[static_cast<std::size_t>(v)]) << "a vertex left out was visited";
        } else if (inside) {
          ASSERT_TRUE(seen[static_cast<std::size_t>(v)]) << "a vertex in the box was missed";
        }
      }
    }
  }
}

TEST(ClosestPoint, FaceEdgeAndVertexRegions) {
  const Vec3 a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  EXPECT_LT((closest_point_on_triangle(Vec3(0.2, 0.3, 0.7), a, b, c) - Vec3(0.2, 0.3, 0)).norm(), 1e-15);
  EXPECT_LT((closest_point_on_triangle(Vec3(0.5, -1, 0.2), a, b, c) - Vec3(0.5, 0, 0)).norm(), 1e-15);
  EXPECT_LT((closest_point_on_triangle(Vec3(1, 1, 0), a, b, c) - Vec3(0.5, 0.5, 0)).norm(), 1e-15);
  EXPECT_LT((closest_point_on_triangle(Vec3(-1, -1, 3), a, b, c) - a).norm(), 1e-15);
  EXPECT_LT((closest_point_on_triangle(Vec3(3, -0.5, 0), a, b, c) - b).norm(), 1e-15);
}

TEST(MeshGrid, SameFirstHitsAsBruteForce) {
  const TriangleMesh sphere = sphere_mesh(Vec3(0.1, 0.2, -0.05), 0.3, 24, 32);
  const TriangleMesh box = box_mesh(Vec3(-0.5, -0.2, -0.3), Vec3(0.4, 0.6, 0.2));  // 12 faces over many cells
  std::mt19937 rng(3);
  std::uniform_real_distribution<Real> u(-0.7, 0.7), len(0, 1);
  for (const TriangleMesh* mesh : {&sphere, &box})
    for (Index n : {1, 5, 10, 23}) {
      const MeshGrid grid(*mesh, {n, n, n}, 0.001);
      int hits = 0;
      for (int s = 0; s < 4000; ++s) {
        const Vec3 p(u(rng), u(rng), u(rng));
        Vec3 q;
        if (s % 4 == 0) {
          q = p + 0.02 * Vec3(u(rng), u(rng), u(rng));  // a step's motion
        } else if (s % 4 == 1) {
          q = Vec3(u(rng), u(rng), u(rng));  // longer than many cells
        } else {
          // along a cell boundary: x and z on grid planes, moving in y
          const Vec3 lo = grid.bounds().min(), size = grid.bounds().sizes() / Real(n);
          const Real x = lo.x() + size.x() * std::floor(len(rng) * n), z = lo.z() + size.z() * std::floor(len(rng) * n);
          q = Vec3(x, u(rng), z);
          const_cast<Vec3&>(p) = Vec3(x, u(rng), z);
        }
        const MeshHit g = grid.first_hit(p, q), b = first_hit_brute_force(*mesh, p, q);
        ASSERT_EQ(g.face, b.face) << "cells " << n << ", segment " << s;
        if (g.face >= 0) {
          EXPECT_EQ(g.at.t, b.at.t);
          ++hits;
        }
      }
      EXPECT_GT(hits, 200) << n;  // the comparison saw real crossings
    }
}

// resolves x_prev -> x (in place) with `body` and with a fresh collider on the same
// mesh (no clearance kept yet), expecting the same contacts to the bit
void expect_same_as_a_fresh_collider(const MeshCollider& body, const ClothModel& m, const Matrix3X& x_prev,
                                     Matrix3X& x, Matrix3X& v, const std::string& when) {
  const MeshCollider fresh(body.mesh(), body.grid().cells(), 0.003, 0.4);
  Matrix3X xf = x, vf = v;
  Contacts c, cf;
  c.resize(m.num_particles);
  cf.resize(m.num_particles);
  const Index n = body.resolve(m, x_prev, x, v, c);
  EXPECT_EQ(n, fresh.resolve(m, x_prev, xf, vf, cf)) << when;
  EXPECT_GT(n + (c.normal.array() != 0).count(), 0) << when;
  EXPECT_EQ(c.in_contact, cf.in_contact) << when;
  EXPECT_EQ(c.normal, cf.normal) << when;
  EXPECT_EQ(x, xf) << when;
  EXPECT_EQ(v, vf) << when;
}

TEST(MeshContact, SkippingParticlesByTheirClearanceChangesNoContact) {
  // 600 particles wandering around a sphere of 0.3 m (steps of ~1 mm, and every 20th
  // step a tenth of them jumping up to 3 cm), 200 steps: the collider that keeps
  // clearances gives the same contacts as a fresh one every step
  const Index n = 600;
  ClothModel m;
  m.num_particles = n;
  m.pinned.assign(static_cast<std::size_t>(n), 0);
  const TriangleMesh ball = sphere_mesh(Vec3::Zero(), 0.3, 16, 32);
  MeshCollider body(ball, {8, 8, 8}, 0.003, 0.4);
  std::mt19937 rng(11);
  std::normal_distribution<Real> gauss(0, 1);
  std::uniform_real_distribution<Real> radius(0.27, 0.34), jump(-0.03, 0.03), pick(0, 1);
  Matrix3X x(3, n), v = Matrix3X::Zero(3, n);
  for (Index p = 0; p < n; ++p) x.col(p) = radius(rng) * Vec3(gauss(rng), gauss(rng), gauss(rng)).normalized();
  Index skipped = 0;
  for (int step = 0; step < 200; ++step) {
    const Matrix3X x_prev = x;
    for (Index p = 0; p < n; ++p) {
      for (int c = 0; c < 3; ++c) x(c, p) += 0.001 * gauss(rng);
      if (step % 20 == 19 && pick(rng) < 0.1)
        for (int c = 0; c < 3; ++c) x(c, p) += jump(rng);
    }
    expect_same_as_a_fresh_collider(body, m, x_prev, x, v, "step " + std::to_string(step));
    skipped += body.clearance_skips();
  }
  // not vacuous: 88,818 of the 120,000 particle steps were skipped (measured); a tenth
  // is enough to show the comparison covered skipped particles
  EXPECT_GT(skipped, 200 * n / 10);
  // the body grows under particles whose clearance was measured before: every bound is
  // forgotten, and the contacts are a fresh collider's again
  TriangleMesh bigger = ball;
  bigger.vertices_m *= 1.04;
  body.rebuild_grid({bigger.vertices_m});
  body.move_vertices(bigger.vertices_m);
  const Matrix3X x_prev = x;
  expect_same_as_a_fresh_collider(body, m, x_prev, x, v, "after the body grew");
  EXPECT_EQ(body.clearance_skips(), 0);
}

TEST(MeshRepair, MergesDropsFlipsAndTurnsOutward) {
  // a box as 12 separate triangles (36 vertices, as STL stores it), one face flipped,
  // one degenerate face added, all inside out
  const TriangleMesh box = box_mesh(Vec3(0, 0, 0), Vec3(1, 2, 3));
  TriangleMesh soup;
  soup.vertices_m.resize(3, 39);
  soup.faces.resize(3, 13);
  for (Index f = 0; f < 12; ++f)
    for (int k = 0; k < 3; ++k) {
      soup.vertices_m.col(3 * f + k) = box.vertices_m.col(box.faces(2 - k, f));  // reversed: inside out
      soup.faces(k, f) = 3 * f + k;
    }
  std::swap(soup.faces(1, 4), soup.faces(2, 4));  // one face disagrees with its neighbours
  soup.vertices_m.col(36) = Vec3(0, 0, 0);
  soup.vertices_m.col(37) = Vec3(0.5, 0, 0);
  soup.vertices_m.col(38) = Vec3(1, 0, 0);  // zero area
  soup.faces.col(12) << 36, 37, 38;
  const MeshRepair r = repair_mesh(soup, 1e-9);
  // 8 corners survive, plus the degenerate face's midpoint; the others sit at exactly a
  // corner's point: shared, not merged
  EXPECT_EQ(r.shared_vertices, 36 + 3 - 8 - 1);
  EXPECT_EQ(r.merged_vertices, 0);
  EXPECT_EQ(r.dropped_degenerate, 1);
  EXPECT_TRUE(r.closed);
  EXPECT_EQ(r.open_edges, 0);
  EXPECT_EQ(r.flipped_faces, 1);
  EXPECT_TRUE(r.turned_outward);
  Real volume = 0;
  for (Index f = 0; f < soup.num_faces(); ++f)
    volume += soup.vertices_m.col(soup.faces(0, f)).dot(soup.vertices_m.col(soup.faces(1, f)).cross(soup.vertices_m.col(soup.faces(2, f)))) / 6;
  EXPECT_NEAR(volume, 6.0, 1e-12);
  // a corner written twice 0.5 um apart: merged (a near-duplicate), and said so
  TriangleMesh near = box;
  near.vertices_m.conservativeResize(3, near.vertices_m.cols() + 1);
  near.vertices_m.col(near.vertices_m.cols() - 1) = near.vertices_m.col(near.faces(0, 0)) + Vec3(5e-7, 0, 0);
  near.faces(0, 0) = static_cast<Index>(near.vertices_m.cols() - 1);
  const MeshRepair n = repair_mesh(near, 1e-6);
  EXPECT_EQ(n.merged_vertices, 1);
  EXPECT_EQ(n.shared_vertices, 0);
  EXPECT_TRUE(n.closed);
  EXPECT_NE(n.summary().find("1 near-duplicate vertices merged"), std::string::npos) << n.summary();
  // an open mesh: counted, not closed
  TriangleMesh open = box;
  open.faces.conservativeResize(3, 11);
  EXPECT_EQ(repair_mesh(open, 1e-9).open_edges, 3);
}

// A tetrahedron's six edges are each between two faces: all listed, once each, ordered
// by their first face and where it runs them, the ends as that face runs them; one
// triangle has none (open edges); three triangles on one edge (non-manifold) leave it out
TEST(MeshEdges, SharedEdgesAreThoseOfExactlyTwoFacesOnceEach) {
  Faces tet(3, 4);
  tet << 0, 0, 0, 1,  //
      2, 1, 3, 2,     //
      1, 3, 2, 3;     // faces (0 2 1), (0 1 3), (0 3 2), (1 2 3)
  const std::vector<SharedEdge> e = shared_edges(tet);
  ASSERT_EQ(e.size(), 6u);
  // face 0 runs 0->2, 2->1, 1->0; face 1 owns 1->3 and 3->0 that face 0 does not share
  const std::vector<std::array<Index, 4>> expect = {{0, 2, 0, 2}, {2, 1, 0, 3}, {1, 0, 0, 1},
                                                    {1, 3, 1, 3}, {3, 0, 1, 2}, {3, 2, 2, 3}};
  for (std::size_t k = 0; k < e.size(); ++k)
    EXPECT_EQ((std::array<Index, 4>{e[k].a, e[k].b, e[k].face0, e[k].face1}), expect[k]) << k;
  Faces one(3, 1);
  one << 0, 1, 2;
  EXPECT_TRUE(shared_edges(one).empty());
  Faces fan(3, 3);
  fan << 0, 1, 0,  //
      1, 0, 1,     //
      2, 3, 4;     // three faces on the edge 0-1
  EXPECT_TRUE(shared_edges(fan).empty());
}

// a level sheet (s: its size, particles and height; a light dashpot on its links) on
// `body` under `integrator`, with the body's surface-contact force when it has one
Simulator sheet_on(SheetSpec s, std::unique_ptr<Collider> body, const char* integrator, Real step) {
  s.rotation = rotation_from_degrees(Vec3(-90, 0, 0));
  s.fabric.damping_N_s_per_m = 0.005;
  ClothBuilder b;
  b.add_sheet(s);
  ClothModel m = b.finalize();
  ForceSet forces;
  add_spring_forces(m, forces);
  forces.add(std::make_unique<GravityForce>(Vec3(0, -9.81, 0)));
  if (auto pairs = body->surface_pairs()) forces.add(std::make_unique<SurfaceContactForce>(pairs, 1e6));
  std::vector<std::unique_ptr<Collider>> colliders;
  colliders.push_back(std::move(body));
  return Simulator(std::move(m), std::move(forces), std::move(colliders), make_integrator(integrator), step,
                   DivergenceLimits{});
}

// a sheet of n x n particles, flat and level at height y, falling onto `body` at v0
// under leapfrog
Simulator sheet_onto(std::unique_ptr<Collider> body, Index n, Real size, Real y, Real v0, Real step) {
  SheetSpec s;
  s.count_u = s.count_v = n;
  s.width_m = s.height_m = size;
  s.center_m = Vec3(0, y, 0);
  Simulator sim = sheet_on(s, std::move(body), "leapfrog", step);
  sim.mutable_state().v_m_per_s.row(1).setConstant(-v0);
  return sim;
}

TEST(MeshContact, AFastSheetDoesNotTunnelThroughAThinBox) {
  // a 1 cm slab; the sheet falls at 100 m/s, 1.5 cm per step (a stable step): any step
  // could jump it
  auto body = std::make_unique<MeshCollider>(box_mesh(Vec3(-0.3, 0, -0.3), Vec3(0.3, 0.01, 0.3)),
                                             std::array<Index, 3>{8, 1, 8}, 0.002, 0.3);
  const MeshCollider* slab = body.get();
  Simulator sim = sheet_onto(std::move(body), 10, 0.4, 0.05, 100.0, 1.5e-4);
  ASSERT_LT(sim.step_s(), sim.stable_step_s());
  for (int k = 0; k < 50; ++k) {
    sim.advance(1);
    EXPECT_GT(sim.state().x_m.row(1).minCoeff(), 0.01) << "step " << k;  // above the slab's top
    EXPECT_EQ(slab->count_inside(sim.state().x_m), 0);
  }
  EXPECT_GT(sim.contacts_last_step(), 0);
}

TEST(MeshContact, ASheetComesToRestOnTheBodyAtTheThicknessWithoutSinking) {
  const Real thickness = 0.003;
  auto body = std::make_unique<MeshCollider>(box_mesh(Vec3(-0.3, -0.2, -0.3), Vec3(0.3, 0, 0.3)),
                                             std::array<Index, 3>{4, 4, 4}, thickness, 0.5);
  Simulator sim = sheet_onto(std::move(body), 12, 0.4, 0.02, 0, 1e-4);
  sim.advance(10000);  // 1 s: dropped 2 cm, settled
  const Real lowest = sim.state().x_m.row(1).minCoeff(), highest = sim.state().x_m.row(1).maxCoeff();
  EXPECT_NEAR(lowest, thickness, 1e-4);
  EXPECT_LT(highest - lowest, 1e-3);
  EXPECT_LT(sim.state().v_m_per_s.norm(), 0.01);  // no jitter
}

// The mesh's contact response shortens the step's travel with the speed as the plane's
// does (test_contact.cpp): a particle resting on a box's top face tilted 20 degrees stays
// put with mu = 0.5 (it crept 0.084 mm in 0.5 s before, checked) and slides at
// g (sin 20 - mu cos 20) with mu = 0.2, under leapfrog at 0.1 ms
TEST(MeshContact, FrictionOnATiltedFaceHoldsWithoutCreepAndSlidesAsCoulombSays) {
  const Real theta = 20 * M_PI / 180, thickness = 0.003, h = 1e-4, t = 0.5;
  const Mat3 tilt = Eigen::AngleAxis<Real>(theta, Vec3::UnitZ()).toRotationMatrix();
  const Vec3 n = tilt * Vec3::UnitY(), down_slope = tilt * Vec3(-1, 0, 0);
  for (const Real mu : {0.2, 0.5}) {
    TriangleMesh slab = box_mesh(Vec3(-1, -0.2, -0.5), Vec3(1, 0, 0.5));
    slab.vertices_m = tilt * slab.vertices_m;
    std::vector<std::unique_ptr<Collider>> c;
    c.push_back(std::make_unique<MeshCollider>(std::move(slab), std::array<Index, 3>{8, 4, 4}, thickness, mu));
    ClothModel m = test::free_particles(1, 0.001);
    m.rest_position_m.col(0) = thickness * n;
    ForceSet forces;
    forces.add(std::make_unique<GravityForce>(Vec3(0, -9.81, 0)));
    Simulator sim(std::move(m), std::move(forces), std::move(c), make_integrator("leapfrog"), h, DivergenceLimits{});
    sim.advance(std::llround(t / h));
    const Vec3 x = sim.state().x_m.col(0), v = sim.state().v_m_per_s.col(0);
    EXPECT_NEAR(x.dot(n), thickness, 1e-12) << "mu " << mu;
    if (mu > std::tan(theta)) {
      EXPECT_LT((x - thickness * n).norm(), 1e-15);
      EXPECT_EQ(v.norm(), 0.0);
    } else {
      const Real a = 9.81 * (std::sin(theta) - mu * std::cos(theta));
      EXPECT_NEAR(v.dot(down_slope), a * t, 1e-9 * a * t);
      EXPECT_NEAR((x - thickness * n).dot(down_slope), 0.5 * a * t * t, a * h * t);
    }
  }
}

// The contact grid's automatic cells: a mean edge each, but none narrower than half a
// clearance query's box, 3 x 1.1 x the thickness (for a fine mesh and a thick offset the
// second decides). A 0.3 m ball of 200 x 300 quads: mean edge about 6.5 mm.
TEST(MeshContact, AutomaticCellsAreAMeanEdgeButNotNarrowerThanAQueryNeeds) {
  const TriangleMesh ball = sphere_mesh(Vec3(0, 0.3, 0), 0.3, 200, 300);
  const std::array<Index, 3> by_edge = MeshGrid::automatic_cells(ball);
  EXPECT_EQ(MeshCollider::automatic_cells(ball, 0.0005), by_edge);  // 1.65 mm: the edge decides
  const std::array<Index, 3> wide = MeshCollider::automatic_cells(ball, 0.005);  // 16.5 mm cells
  for (int a = 0; a < 3; ++a) {
    EXPECT_GT(by_edge[static_cast<std::size_t>(a)], 70) << a;  // 0.6 m / 6.5 mm = 92
    // 0.6 m (plus the rounding of the poles) over 16.5 mm: 36
    EXPECT_EQ(wide[static_cast<std::size_t>(a)], static_cast<Index>(0.6 / (3 * 1.1 * 0.005))) << a;
  }
}

TEST(MeshContact, ASheetDrapedOnASphereMeshNeverEndsInsideIt) {
  TriangleMesh ball = sphere_mesh(Vec3(0, 0.3, 0), 0.3, 40, 60);
  const std::array<Index, 3> cells = MeshGrid::automatic_cells(ball);
  EXPECT_GT(cells[0], 4);
  auto body = std::make_unique<MeshCollider>(std::move(ball), cells, 0.003, 0.4);
  const MeshCollider* sphere = body.get();
  Simulator sim = sheet_onto(std::move(body), 20, 0.8, 0.65, 0, 1e-4);
  for (int k = 0; k < 40; ++k) {
    sim.advance(125);  // 0.5 s in all
    EXPECT_EQ(sphere->count_inside(sim.state().x_m), 0) << "after " << (k + 1) * 125 << " steps";
  }
  EXPECT_GT(sim.contacts_last_step(), 10);
  // resting on the shell: no particle closer to the centre than the radius (the facets'
  // chords sit up to r (1 - cos(pi / 60)) = 0.4 mm inside the sphere)
  Real closest = 1;
  for (Index p = 0; p < sim.model().num_particles; ++p)
    closest = std::min(closest, (sim.state().x_m.col(p) - Vec3(0, 0.3, 0)).norm());
  EXPECT_GT(closest, 0.3 - 0.0005);
}

}  // namespace
}  // namespace drape

#include "sim/mesh/dress_form.h"

namespace drape {
namespace {

TEST(DressForm, GirthsMatchTheMeasurementsAndTheMeshIsClosedAndOutward) {
  for (const DressFormSpec& spec : {DressFormSpec{}, DressFormSpec{1.60, 0.80, 0.62, 0.88, 15000, Vec3::Zero()},
                                    DressFormSpec{1.75, 1.00, 0.84, 1.06, 8000, Vec3(0.3, 0, -0.2)}}) {
    TriangleMesh form = make_dress_form(spec);
    EXPECT_NEAR(Real(form.num_faces()), Real(spec.triangles), 0.1 * Real(spec.triangles));
    const DressFormLevels lv = dress_form_levels(spec);
    const Real y0 = spec.base_m.y() + 1e-7;  // just above the ring: a clean section
    EXPECT_NEAR(section_perimeter(form, y0 + lv.bust), spec.bust_m, 0.01 * spec.bust_m);
    EXPECT_NEAR(section_perimeter(form, y0 + lv.waist), spec.waist_m, 0.01 * spec.waist_m);
    EXPECT_NEAR(section_perimeter(form, y0 + lv.hip), spec.hip_m, 0.01 * spec.hip_m);
    const MeshRepair r = repair_mesh(form, 1e-9);
    EXPECT_TRUE(r.closed) << r.summary();
    EXPECT_EQ(r.flipped_faces, 0) << r.summary();
    EXPECT_FALSE(r.turned_outward) << "built outward";
    const MeshCollider c(form, MeshGrid::automatic_cells(form), 0.003, 0);
    EXPECT_TRUE(c.inside(spec.base_m + Vec3(0, lv.waist, 0)));
    EXPECT_FALSE(c.inside(spec.base_m + Vec3(0.3, lv.waist, 0)));
  }
  EXPECT_THROW(make_dress_form(DressFormSpec{1.68, 0.70, 0.90, 0.96, 15000, Vec3::Zero()}), std::invalid_argument);
  EXPECT_THROW(make_dress_form(DressFormSpec{1.68, 0.88, 0.70, 0.96, 10, Vec3::Zero()}), std::invalid_argument);
}

TEST(DressForm, ASheetDroppedOnItHasNoParticleInsideAtAnyFrame) {
  DressFormSpec spec;
  spec.triangles = 6000;
  TriangleMesh form = make_dress_form(spec);
  const Real top = dress_form_levels(spec).neck_top;
  auto body = std::make_unique<MeshCollider>(std::move(form), std::array<Index, 3>{10, 20, 10}, 0.003, 0.4);
  const MeshCollider* f = body.get();
  Simulator sim = sheet_onto(std::move(body), 20, 0.9, top + 0.03, 0, 1e-4);
  for (int k = 0; k < 20; ++k) {
    sim.advance(250);  // 0.5 s in all, frames of 1/40 s
    EXPECT_EQ(f->count_inside(sim.state().x_m), 0) << "frame " << k + 1;
  }
  EXPECT_GT(sim.contacts_last_step(), 0);
  // the grid resolves the drape exactly as brute force does: from the state reached,
  // move every particle 20 steps along its velocity and resolve both ways
  const Matrix3X x_prev = sim.state().x_m;
  Matrix3X xg = x_prev + 20 * 1e-4 * sim.state().v_m_per_s + Matrix3X::Constant(3, x_prev.cols(), -0.004);
  Matrix3X vg = sim.state().v_m_per_s, xb = xg, vb = vg;
  Contacts cg, cb;
  cg.resize(static_cast<Index>(x_prev.cols()));
  cb.resize(static_cast<Index>(x_prev.cols()));
  const Index ng = f->resolve(sim.model(), x_prev, xg, vg, cg);
  const_cast<MeshCollider*>(f)->set_brute_force(true);
  const Index nb = f->resolve(sim.model(), x_prev, xb, vb, cb);
  const_cast<MeshCollider*>(f)->set_brute_force(false);
  EXPECT_EQ(ng, nb);
  EXPECT_GT(ng, 10);
  EXPECT_EQ(cg.in_contact, cb.in_contact);
  EXPECT_EQ(cg.normal, cb.normal);
  EXPECT_LT((xg - xb).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((vg - vb).cwiseAbs().maxCoeff(), 1e-12);
}

}  // namespace
}  // namespace drape

#include "sim/collision/self_contact.h"

namespace drape {
namespace {

// the cloth under gravity on a floor, with self-contact at 4 mm or without
Simulator on_the_floor(ClothModel m, bool self_contact) {
  ForceSet forces;
  add_spring_forces(m, forces);
  forces.add(std::make_unique<GravityForce>(Vec3(0, -9.81, 0)));
  std::vector<std::unique_ptr<Collider>> colliders;
  colliders.push_back(std::make_unique<PlaneCollider>(Vec3::Zero(), Vec3::UnitY(), 0.002, 0.5));
  if (self_contact) colliders.push_back(std::make_unique<SelfContact>(m, 0.004, 2));
  return Simulator(std::move(m), std::move(forces), std::move(colliders), make_integrator("leapfrog"), 1e-4,
                   DivergenceLimits{});
}

// two 12 x 12 sheets, the upper 2 cm above the lower, which lies on the floor
Simulator two_layers(bool self_contact) {
  ClothBuilder b;
  for (Real y : {0.002, 0.022}) {
    SheetSpec s;
    s.count_u = s.count_v = 12;
    s.width_m = s.height_m = 0.3;
    s.center_m = Vec3(0, y, 0);
    s.rotation = rotation_from_degrees(Vec3(-90, 0, 0));
    s.fabric.damping_N_s_per_m = 0.005;
    b.add_sheet(s);
  }
  return on_the_floor(b.finalize(), self_contact);
}

TEST(SelfContact, TwoLayersStayAtLeastTheThicknessApart) {
  Simulator with = two_layers(true), without = two_layers(false);
  const SelfContact checker(with.model(), 0.004, 1);
  for (int k = 0; k < 10; ++k) {
    with.advance(500);  // 0.5 s in all
    without.advance(500);
    EXPECT_EQ(checker.count_violations(with.model(), with.state().x_m), 0) << "after " << (k + 1) * 500 << " steps";
  }
  // the upper layer (particles 144..287) rests on the lower one at the thickness
  const Real lower_top = with.state().x_m.row(1).head(144).maxCoeff();
  EXPECT_GT(with.state().x_m.row(1).tail(144).minCoeff(), lower_top + 0.004 * 0.9);
  // without it, the upper layer falls through onto the floor: the test can fail
  EXPECT_GT(checker.count_violations(without.model(), without.state().x_m), 50);
  EXPECT_LT(without.state().x_m.row(1).tail(144).minCoeff(), 0.003);
}

}  // namespace
}  // namespace drape

namespace drape {
namespace {

TEST(SelfContact, ASheetFoldedOntoItselfKeepsItsLayersApart) {
  // one 24 x 12 sheet on the floor, its right half folded back over its left half 2 cm up
  SheetSpec s;
  s.count_u = 24;
  s.count_v = 12;
  s.width_m = 0.6;
  s.height_m = 0.3;
  s.center_m = Vec3(0, 0.002, 0);
  s.rotation = rotation_from_degrees(Vec3(-90, 0, 0));
  s.fabric.damping_N_s_per_m = 0.005;
  // no bending: a sharp fold in a stiff fabric would spring open (cloth stays folded by
  // friction and set, which the model does not have)
  s.fabric.bending_weft_N_m = s.fabric.bending_warp_N_m = 0;
  ClothBuilder b;
  b.add_sheet(s);
  Simulator sim = on_the_floor(b.finalize(), true);
  const SelfContact checker(sim.model(), 0.004, 1);
  Matrix3X& x = sim.mutable_state().x_m;
  const Real fold_x = 0.5 * (x(0, 11) + x(0, 12));
  for (Index p = 0; p < x.cols(); ++p)
    if (p % 24 >= 12) x.col(p) = Vec3(2 * fold_x - x(0, p), 0.022, x(2, p));
  for (int k = 0; k < 10; ++k) {
    sim.advance(500);
    EXPECT_EQ(checker.count_violations(sim.model(), sim.state().x_m), 0) << "after " << (k + 1) * 500 << " steps";
  }
  // the folded half lies on the other at about the thickness, not on the floor
  Real upper = 1;
  for (Index p = 0; p < x.cols(); ++p)
    if (p % 24 >= 14) upper = std::min(upper, sim.state().x_m(1, p));
  EXPECT_GT(upper, 0.002 + 0.004 * 0.9);
}

}  // namespace
}  // namespace drape

#include "sim/collision/moving_body.h"

namespace drape {
namespace {

TEST(MovingBody, PosesInterpolateBetweenKeyframesAndHoldOutside) {
  const MovingMeshCollider b(box_mesh(Vec3(-0.1, -0.1, -0.1), Vec3(0.1, 0.1, 0.1)), {2, 2, 2}, 0.002, 0,
                             {{0.0, Vec3(0, 0, 0), Vec3(0, 0, 0)}, {1.0, Vec3(0.2, 0.4, 0), Vec3(0, 90, 0)}});
  EXPECT_LT((b.pose(0.5).translation() - Vec3(0.1, 0.2, 0)).norm(), 1e-15);
  EXPECT_LT((b.pose(0.5).linear() - rotation_from_degrees(Vec3(0, 45, 0))).norm(), 1e-12);
  EXPECT_LT((b.pose(-1).translation()).norm(), 1e-15);
  EXPECT_LT((b.pose(2).translation() - Vec3(0.2, 0.4, 0)).norm(), 1e-15);
  EXPECT_THROW(MovingMeshCollider(box_mesh(Vec3::Zero(), Vec3::Ones()), {1, 1, 1}, 0.002, 0,
                                  {{1.0, Vec3::Zero(), Vec3::Zero()}, {0.5, Vec3::Zero(), Vec3::Zero()}}),
               std::invalid_argument);
}

// a sheet resting on a top at 1 cm that rises 5 cm between 0.2 and 0.7 s (0.1 m/s),
// with a 3 mm offset: checked every 0.1 s for 0.9 s, never inside or below the moving
// top, riding up at the top's speed, ending at 6 cm plus the offset
void expect_lifted_by_a_rising_top(Simulator& sim, const Collider& body) {
  for (int k = 0; k < 9; ++k) {
    sim.advance(1000);  // 0.1 s
    const Real t = sim.state().t_s;
    const Real top = 0.01 + 0.05 * std::clamp((t - 0.2) / 0.5, 0.0, 1.0);
    EXPECT_EQ(body.count_inside(sim.state().x_m), 0) << "t = " << t;
    EXPECT_GT(sim.state().x_m.row(1).minCoeff(), top + 0.003 - 2e-4) << "t = " << t;
    if (t > 0.35 && t < 0.65) {
      EXPECT_NEAR(sim.state().v_m_per_s.row(1).mean(), 0.1, 0.02) << "t = " << t;
    }
  }
  EXPECT_NEAR(sim.state().x_m.row(1).mean(), 0.06 + 0.003, 1e-3);
}

TEST(MovingBody, ASlabRisingUnderASheetLiftsItWithoutLettingItIn) {
  // a 1 cm slab rises 5 cm between 0.2 and 0.7 s (0.1 m/s) under a sheet resting on it
  auto body = std::make_unique<MovingMeshCollider>(
      box_mesh(Vec3(-0.3, 0, -0.3), Vec3(0.3, 0.01, 0.3)), std::array<Index, 3>{8, 1, 8}, 0.003, 0.5,
      std::vector<BodyKeyframe>{{0.2, Vec3::Zero(), Vec3::Zero()}, {0.7, Vec3(0, 0.05, 0), Vec3::Zero()}});
  const MovingMeshCollider* slab = body.get();
  Simulator sim = sheet_onto(std::move(body), 10, 0.4, 0.014, 0, 1e-4);
  expect_lifted_by_a_rising_top(sim, *slab);
}

// a sphere mesh inflating from 10 to 60 cm radius in 50 ms (10 m/s: each 0.1 ms step
// moves the surface 1 mm, more than three times the 0.3 mm thickness) under a sheet lying on it:
// the surface sweeps past the particles within a step, and the carried starts must keep
// every one outside
TEST(DeformingBody, AnInflatingSphereLiftsASheetWithoutLettingAParticleIn) {
  const Real thickness = 0.0003;
  const TriangleMesh unit = sphere_mesh(Vec3::Zero(), 1.0, 16, 32);
  std::vector<BodyFrame> frames;
  for (const auto& [t, r] : {std::pair{0.0, 0.1}, {0.025, 0.35}, {0.05, 0.6}}) frames.push_back({t, r * unit.vertices_m});
  Matrix3X mid;
  body_vertices_at(frames, 0.0125, mid);  // halfway between the first two frames
  EXPECT_LT((mid - 0.225 * unit.vertices_m).norm(), 1e-12);
  body_vertices_at(frames, 1.0, mid);  // held after the last
  EXPECT_LT((mid - 0.6 * unit.vertices_m).norm(), 1e-12);
  auto body = std::make_unique<DeformingMeshCollider>(unit.faces, frames, std::array<Index, 3>{6, 6, 6}, thickness, 0.3);
  const DeformingMeshCollider* sphere = body.get();
  Simulator sim = sheet_onto(std::move(body), 12, 0.4, 0.1 + thickness, 0, 1e-4);
  for (int k = 0; k < 600; ++k) {
    sim.advance(1);
    EXPECT_EQ(sphere->count_inside(sim.state().x_m), 0) << "step " << k;
  }
  // every particle over the sphere's top left at or above the final surface
  Index over = 0;
  for (Index p = 0; p < sim.model().num_particles; ++p) {
    const Vec3 x = sim.state().x_m.col(p);
    EXPECT_GT(x.norm(), 0.6 + thickness - 2e-3) << "particle " << p;
    over += std::hypot(x.x(), x.z()) < 0.05 ? 1 : 0;
  }
  EXPECT_GT(over, 0);
  EXPECT_EQ(sphere->grid_builds(), 3);  // at set-up, then once per frame interval
}

TEST(DeformingBody, ABoxGrowingTallerUnderASheetRaisesItAtTheSurfaceSpeed) {
  // only the top face moves: 5 cm up between 0.2 and 0.7 s (0.1 m/s), a deformation
  const TriangleMesh low = box_mesh(Vec3(-0.3, 0, -0.3), Vec3(0.3, 0.01, 0.3));
  const TriangleMesh high = box_mesh(Vec3(-0.3, 0, -0.3), Vec3(0.3, 0.06, 0.3));
  auto body = std::make_unique<DeformingMeshCollider>(
      low.faces, std::vector<BodyFrame>{{0.2, low.vertices_m}, {0.7, high.vertices_m}}, std::array<Index, 3>{8, 2, 8},
      0.003, 0.5);
  const DeformingMeshCollider* box = body.get();
  Simulator sim = sheet_onto(std::move(body), 10, 0.4, 0.014, 0, 1e-4);
  expect_lifted_by_a_rising_top(sim, *box);
  // frames of another topology are refused
  EXPECT_THROW(DeformingMeshCollider(low.faces, {{0.0, low.vertices_m}, {1.0, Matrix3X::Zero(3, 5)}}, {1, 1, 1}, 0.003, 0),
               std::invalid_argument);
  EXPECT_THROW(DeformingMeshCollider(low.faces, {{1.0, low.vertices_m}, {1.0, high.vertices_m}}, {1, 1, 1}, 0.003, 0),
               std::invalid_argument);
}

}  // namespace
}  // namespace drape

namespace drape {
namespace {

// one pair: a vertex at the origin with normal +z under a triangle in the plane z = z0
ClothModel pair_triangle(Real z0) {
  ClothModel m = test::free_particles(3, 1e-3);
  m.rest_position_m.col(0) = Vec3(-0.01, -0.01, z0);
  m.rest_position_m.col(1) = Vec3(0.02, -0.01, z0);
  m.rest_position_m.col(2) = Vec3(-0.01, 0.02, z0);
  return m;
}

// The penalty on a known pair: a vertex at the origin under the triangle's centroid
// (weights 1/3), offset 0.5 mm, k = 1e6 N/m^3 over 1e-4 m^2: with the triangle 0.2 mm up,
// 0.3 mm inside the offset, the force is k A d = 100 N/m x 0.3 mm = 0.03 N along +z,
// 0.01 N on each particle, the energy k A d^2 / 2 = 4.5e-6 J; and the force is minus the
// energy's gradient, the Jacobian minus the force's (central differences)
TEST(SurfaceContact, ThePenaltyPressesTheTrianglesPointOutAsItsDepthSays) {
  auto pairs = std::make_shared<SurfacePairs>();
  pairs->offset_m = 0.0005;
  SurfacePair p;
  p.particle = {0, 1, 2};
  p.weight = Vec3::Constant(1.0 / 3);
  p.normal = Vec3(0, 0, 1);
  p.area_m2 = 1e-4;
  pairs->pairs.push_back(p);
  const ClothModel m = pair_triangle(0.0002);
  const SurfaceContactForce force(pairs, 1e6);
  Matrix3X f = Matrix3X::Zero(3, 3);
  const Matrix3X x = m.rest_position_m, v = Matrix3X::Zero(3, 3);
  force.add_force(m, x, v, f);
  for (int q = 0; q < 3; ++q) {
    EXPECT_NEAR(f(2, q), 0.01, 1e-12);
    EXPECT_NEAR(f.col(q).head<2>().norm(), 0, 1e-15);
  }
  EXPECT_NEAR(force.potential_energy(m, x), 4.5e-6, 1e-15);
  const Real h = 1e-7;
  SystemMatrix a = SystemMatrix::for_model(m);
  a.matrix.set_zero();
  force.add_jacobian(m, x, v, 1.0, 0.0, a);
  for (int q = 0; q < 3; ++q)
    for (int axis = 0; axis < 3; ++axis) {
      Matrix3X xp = x, xm = x;
      xp(axis, q) += h;
      xm(axis, q) -= h;
      EXPECT_NEAR(-(force.potential_energy(m, xp) - force.potential_energy(m, xm)) / (2 * h), f(axis, q), 1e-9);
      Matrix3X fp = Matrix3X::Zero(3, 3), fm = Matrix3X::Zero(3, 3);
      force.add_force(m, xp, v, fp);
      force.add_force(m, xm, v, fm);
      const Matrix3X df = (fp - fm) / (2 * h);
      // the diagonal blocks: the grid triangle's pairs have no link here, so the
      // off-diagonal coupling is left out (and only the diagonal is checked)
      EXPECT_NEAR(a.matrix.block(a.matrix.diag(q))(axis, axis), -df(axis, q), 1e-6);
    }
  // lifted past the offset: nothing
  const ClothModel above = pair_triangle(0.0006);
  Matrix3X g = Matrix3X::Zero(3, 3);
  force.add_force(above, above.rest_position_m, v, g);
  EXPECT_EQ(g.norm(), 0);
}

// On a grid triangle (two links and a shear diagonal between its particles) the penalty's
// Jacobian has its off-diagonal blocks too: every 3 x 3 block of the triangle's particles
// is minus the force's derivative (central differences), k A w_i w_j n n^T with a tilted
// normal, 0.2 mm inside the offset
TEST(SurfaceContact, ThePenaltysJacobianCouplesTheTrianglesParticles) {
  SheetSpec s;
  s.count_u = s.count_v = 2;
  s.width_m = s.height_m = 0.02;
  ClothBuilder b;
  b.add_sheet(s);
  const ClothModel m = b.finalize();  // flat at z = 0, particles (0,0), (1,0), (0,1), (1,1)
  ASSERT_EQ(m.triangles.col(0), (Eigen::Matrix<Index, 3, 1>(0, 1, 3)));
  auto pairs = std::make_shared<SurfacePairs>();
  pairs->offset_m = 0.0005;
  SurfacePair p;
  p.particle = {0, 1, 3};
  p.weight = Vec3(0.5, 0.3, 0.2);
  p.normal = Vec3(0.3, 0.1, 1).normalized();
  const Vec3 at = 0.5 * m.rest_position_m.col(0) + 0.3 * m.rest_position_m.col(1) + 0.2 * m.rest_position_m.col(3);
  p.vertex_m = at - 0.0003 * p.normal;  // the point 0.3 mm over the vertex: 0.2 mm inside
  p.area_m2 = 2e-5;
  pairs->pairs.push_back(p);
  const SurfaceContactForce force(pairs, 1e6);
  SystemMatrix a = SystemMatrix::for_model(m);
  a.matrix.set_zero();
  const Matrix3X x = m.rest_position_m, v = Matrix3X::Zero(3, 4);
  force.add_jacobian(m, x, v, 1.0, 0.0, a);
  const Real h = 1e-8;
  for (int r = 0; r < 3; ++r)
    for (int axis = 0; axis < 3; ++axis) {
      Matrix3X xp = x, xm = x;
      xp(axis, p.particle[r]) += h;
      xm(axis, p.particle[r]) -= h;
      Matrix3X fp = Matrix3X::Zero(3, 4), fm = Matrix3X::Zero(3, 4);
      force.add_force(m, xp, v, fp);
      force.add_force(m, xm, v, fm);
      const Matrix3X df = (fp - fm) / (2 * h);
      for (int q = 0; q < 3; ++q) {
        const Index slot = a.matrix.find(p.particle[q], p.particle[r]);
        ASSERT_GE(slot, 0);
        for (int row = 0; row < 3; ++row)
          EXPECT_NEAR(a.matrix.block(slot)(row, axis), -df(row, p.particle[q]), 1e-6) << q << " " << r;
      }
    }
  // the coupling's size: k A w_0 w_1 n_z n_z on block (0, 1)
  EXPECT_NEAR(a.matrix.block(a.matrix.find(0, 1))(2, 2), 1e6 * 2e-5 * 0.5 * 0.3 * p.normal.z() * p.normal.z(), 1e-9);
}

// a ridge along x at height 0.1 m with 45-degree sides down to y = 0 (a 90-degree edge,
// far sharper than a 4 cm cloth spacing), as a profile in (y, z) extruded along x from
// -0.3 to 0.3 m: by default stations every 1 cm, each side cut in 10 strips (a body
// scan's few-mm tessellation, so that each ridge vertex stands for less of the body than
// a cloth triangle covers); with 2 stations and 1 strip a prism whose ridge is one edge
// 60 cm long; closed by the base and two end caps
// (rise_m: the ridge's height over the base, 0.1 for 45-degree sides)
TriangleMesh ridge_mesh(int stations = 61, int side = 10, Real rise_m = 0.1) {
  const int profile = 2 * side + 1;  // foot +z, ..., ridge, ..., foot -z
  TriangleMesh m;
  m.vertices_m.resize(3, stations * profile + 2);  // and the end caps' centres
  for (int i = 0; i < stations; ++i)
    for (int k = 0; k < profile; ++k) {
      const Real s = Real(k) / side;  // 0 at the +z foot, 1 at the ridge, 2 at the -z foot
      const Real y = rise_m * (s <= 1 ? s : 2 - s), z = 0.1 * (1 - s);
      m.vertices_m.col(i * profile + k) = Vec3(-0.3 + 0.6 * i / (stations - 1), y, z);
    }
  std::vector<Eigen::Matrix<Index, 3, 1>> f;
  auto id = [&](int i, int k) { return Index(i * profile + (k % profile)); };
  for (int i = 0; i + 1 < stations; ++i)
    for (int k = 0; k < profile; ++k) {  // the sides and, from the last point back to the first, the base
      f.push_back({id(i, k), id(i + 1, k), id(i + 1, k + 1)});
      f.push_back({id(i, k), id(i + 1, k + 1), id(i, k + 1)});
    }
  for (const int c : {0, 1}) {  // end caps: fans from a point inside the profile
    const int i = c == 0 ? 0 : stations - 1;
    const Index centre = stations * profile + c;
    m.vertices_m.col(centre) = Vec3(-0.3 + 0.6 * i / (stations - 1), 0.3 * rise_m, 0);
    for (int k = 0; k < profile; ++k) f.push_back({centre, id(i, k), id(i, k + 1)});
  }
  m.faces.resize(3, Index(f.size()));
  for (size_t k = 0; k < f.size(); ++k) m.faces.col(Index(k)) = f[k];
  const MeshRepair r = repair_mesh(m, 1e-6);  // one winding, outward
  EXPECT_TRUE(r.closed);
  return m;
}

// A 40 x 12 cm sheet at 4 cm spacing dropped across a ridge along x at 10 cm (`body`),
// its four rows at 2 and 6 cm either side of the ridge line (so that the ridge falls
// between two rows of particles and the sheet does not reach the feet), under implicit
// Euler at 1 ms for 0.5 s, checked every 25 steps: no particle inside at any check; with
// surface contact no cloth triangle crossed by the body at any and the cloth resting on
// the ridge (its top above 10 cm); without, the ridge through more than 10 triangles at
// the end and the cloth's top under 9 cm
void expect_only_surface_contact_holds_the_ridge(const TriangleMesh& body_mesh) {
  for (const bool surface : {false, true}) {
    auto body = std::make_unique<MeshCollider>(body_mesh, std::array<Index, 3>{16, 4, 8}, 0.003, 0.5);
    body->set_surface_contact(surface);
    const MeshCollider* ridge = body.get();
    SheetSpec s;
    s.count_u = 11;
    s.count_v = 4;
    s.width_m = 0.4;
    s.height_m = 0.12;
    s.center_m = Vec3(0, 0.11, 0);
    Simulator sim = sheet_on(s, std::move(body), "implicit_euler", 1e-3);
    Index crossed_at_end = 0;
    for (int k = 0; k < 20; ++k) {
      sim.advance(25);
      const Index crossed = ridge->count_crossed_triangles(sim.model(), sim.state().x_m);
      EXPECT_EQ(ridge->count_inside(sim.state().x_m), 0) << surface << " at step " << (k + 1) * 25;
      if (surface) {
        EXPECT_EQ(crossed, 0) << "at step " << (k + 1) * 25;
      }
      crossed_at_end = crossed;
    }
    if (surface) {
      EXPECT_GT(sim.state().x_m.row(1).maxCoeff(), 0.1);
    } else {
      EXPECT_GT(crossed_at_end, 10);
      EXPECT_LT(sim.state().x_m.row(1).maxCoeff(), 0.09);
    }
  }
}

// The ridge of ridge_mesh() (a 90-degree edge, far sharper than the 4 cm spacing, its
// vertices 1 cm apart): the particles alone rest on the two sides and the ridge comes up
// through the cloth between them (measured: 20 cloth triangles crossed from 0.1 s on, the
// cloth's top at 8.42 cm, 1.6 cm under the ridge); with the body's vertices against the
// cloth's triangles and creases the cloth rests on the ridge (its top measured 2.8 mm above it)
TEST(SurfaceContact, ARidgeSharperThanTheSpacingDoesNotComeThroughTheCloth) {
  expect_only_surface_contact_holds_the_ridge(ridge_mesh());
}

// The pairs of one cloth triangle over a crease, by hand: the prism's ridge (one edge
// 60 cm long along x at y = rise, its vertices at x = +-0.3 m, far outside the triangle;
// each side cut in 10 strips along it) under a level triangle (-5, h, -2.5),
// (5, h, -2.5), (0, h, 2.5) cm 2 mm above it. The ridge's part under the triangle runs
// from x = -2.5 to 2.5 cm (where z = 0 meets its sides), so one pair at each end: weights
// (1/2, 0, 1/2) and (0, 1/2, 1/2), the gap 2 mm, the normal +y (the bisector of the two
// sides'), and each half of 5 cm times the crease's area per metre, a third of its two
// faces' over its length (each a triangle of the 0.6 m long strip next to the ridge). A
// ridge gentler than 10 degrees (8) is not a crease: no pair; at 12 degrees it is; 9 mm
// up (past the 6 mm band) none; and with each side one strip, the ridge's faces 14 cm
// across (wider than the triangle's 7 cm legs) leave it to the particles.
TEST(SurfaceContact, ACreaseUnderATriangleHoldsItAtEachEndOfItsPartUnderIt) {
  const Real deg = 3.14159265358979323846 / 180;
  struct Case {
    Real dihedral_deg, lift_m;
    int strips;
    bool pairs;
  };
  for (const Case c : {Case{90, 0.002, 10, true}, Case{12, 0.002, 10, true}, Case{8, 0.002, 10, false},
                       Case{90, 0.009, 10, false}, Case{90, 0.002, 1, false}}) {
    // sides sloping by half the dihedral angle from a base 0.2 m wide
    const Real rise = 0.1 * std::tan(c.dihedral_deg / 2 * deg);
    MeshCollider body(ridge_mesh(2, c.strips, rise), {4, 2, 2}, 0.003, 0.5);
    body.set_surface_contact(true);
    ClothModel m = test::free_particles(3, 1e-3);
    m.triangles.resize(3, 1);
    m.triangles.col(0) << 0, 1, 2;
    const Real h = rise + c.lift_m;
    Matrix3X x(3, 3);
    x << -0.05, 0.05, 0, h, h, h, -0.025, -0.025, 0.025;
    Matrix3X x_prev = x, v = Matrix3X::Zero(3, 3);
    Contacts contacts;
    contacts.resize(3);
    body.resolve(m, x_prev, x, v, contacts);
    const std::vector<SurfacePair>& pairs = body.surface_pairs()->pairs;
    const std::string what = std::to_string(c.dihedral_deg) + " degrees, " + std::to_string(c.lift_m) + " m up, " +
                             std::to_string(c.strips) + " strips";
    if (!c.pairs) {
      EXPECT_TRUE(pairs.empty()) << what;
      continue;
    }
    ASSERT_EQ(pairs.size(), 2u) << what;
    const Real side = 0.6 * std::hypot(0.1, rise) / 10 / 2;  // each side's first strip's triangles' area
    const Real strip = 2 * side / (3 * 0.6);
    std::array<bool, 2> ends{false, false};
    for (const SurfacePair& p : pairs) {
      EXPECT_EQ(p.particle, (std::array<Index, 3>{0, 1, 2})) << what;
      EXPECT_NEAR(p.gap_m, c.lift_m, 1e-12) << what;
      EXPECT_NEAR((p.normal - Vec3(0, 1, 0)).norm(), 0, 1e-12) << what;
      EXPECT_NEAR(p.area_m2, 0.05 * strip / 2, 1e-12) << what;
      EXPECT_NEAR(p.vertex_m.y(), rise, 1e-12) << what;
      EXPECT_NEAR(p.vertex_m.z(), 0, 1e-12) << what;
      const int end = p.vertex_m.x() < 0 ? 0 : 1;
      ends[static_cast<std::size_t>(end)] = true;
      EXPECT_NEAR(std::abs(p.vertex_m.x()), 0.025, 1e-12) << what;
      const Vec3 w = end == 0 ? Vec3(0.5, 0, 0.5) : Vec3(0, 0.5, 0.5);
      EXPECT_NEAR((p.weight - w).norm(), 0, 1e-12) << what;
    }
    EXPECT_TRUE(ends[0] && ends[1]) << what;
  }
}

// The ridge test's sheet on the prism whose ridge is a single 60 cm edge (each side ten
// strips along it): its vertices stand for far more of the body than a cloth triangle
// covers (left to the particles), so only the crease can hold the cloth between the
// particles. Without surface contact the ridge comes up through the cloth (measured: 20
// triangles crossed at the end, the cloth's top at 8.42 cm, 1.6 cm under the ridge); with
// it no triangle is crossed at any of the 20 checks and the cloth rests on the ridge
// (its top measured at 10.30 cm)
TEST(SurfaceContact, ALongCreaseBetweenTwoFarVerticesDoesNotComeThroughTheCloth) {
  expect_only_surface_contact_holds_the_ridge(ridge_mesh(2, 10));
}

}  // namespace
}  // namespace drape

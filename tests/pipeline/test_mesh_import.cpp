// Body meshes from files: the same cube written as OBJ, STL, PLY, DXF, COLLADA and glTF
// gives the same placed, repaired mesh; bad files give errors naming them; scenes with
// mesh bodies, the mannequin command, keyframed bodies.
#include <gtest/gtest.h>

#include <assimp/Exporter.hpp>
#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <fstream>
#include <iterator>

#include "pipeline/cache/manifest.h"
#include "pipeline/draw/draw_scene.h"
#include "pipeline/io/mesh_import.h"
#include "pipeline/jobs/simulate.h"
#include "pipeline/scene/build_simulation.h"
#include "sim/collision/mesh_collider.h"
#include "sim/mesh/dress_form.h"
#include "tests/support/test_support.h"

namespace drape {
namespace {

namespace fs = std::filesystem;

// the unit cube [0, 10]^3 in the file's unit (centimetres below)
const double kV[8][3] = {{0, 0, 0}, {10, 0, 0}, {0, 10, 0}, {10, 10, 0}, {0, 0, 10}, {10, 0, 10}, {0, 10, 10}, {10, 10, 10}};
const int kF[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                       {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};

void write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

// the cube as OBJ, its top (y = 10) at `top` instead
std::string obj(double top = 10) {
  std::string s;
  for (auto& v : kV) s += "v " + std::to_string(v[0]) + " " + std::to_string(v[1] == 10 ? top : v[1]) + " " + std::to_string(v[2]) + "\n";
  for (auto& f : kF) s += "f " + std::to_string(f[0] + 1) + " " + std::to_string(f[1] + 1) + " " + std::to_string(f[2] + 1) + "\n";
  return s;
}
std::string stl() {  // ASCII STL: every face with its own three vertices
  std::string s = "solid cube\n";
  for (auto& f : kF) {
    s += " facet normal 0 0 0\n  outer loop\n";
    for (int k = 0; k < 3; ++k)
      s += "   vertex " + std::to_string(kV[f[k]][0]) + " " + std::to_string(kV[f[k]][1]) + " " + std::to_string(kV[f[k]][2]) + "\n";
    s += "  endloop\n endfacet\n";
  }
  return s + "endsolid cube\n";
}
std::string ply() {
  std::string s = "ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\nproperty float y\nproperty float z\n"
                  "element face 12\nproperty list uchar int vertex_indices\nend_header\n";
  for (auto& v : kV) s += std::to_string(v[0]) + " " + std::to_string(v[1]) + " " + std::to_string(v[2]) + "\n";
  for (auto& f : kF) s += "3 " + std::to_string(f[0]) + " " + std::to_string(f[1]) + " " + std::to_string(f[2]) + "\n";
  return s;
}
std::string dxf() {  // 3DFACE entities, the seed's AutoCAD route
  std::string s = "0\nSECTION\n2\nENTITIES\n";
  for (auto& f : kF) {
    s += "0\n3DFACE\n8\n0\n";
    for (int k = 0; k < 4; ++k) {
      const double* v = kV[f[std::min(k, 2)]];
      for (int a = 0; a < 3; ++a) s += std::to_string(10 + 10 * a + k) + "\n" + std::to_string(v[a]) + "\n";
    }
  }
  return s + "0\nENDSEC\n0\nEOF\n";
}

std::string collada() {
  std::string pos, idx;
  for (auto& v : kV) pos += std::to_string(v[0]) + " " + std::to_string(v[1]) + " " + std::to_string(v[2]) + " ";
  for (auto& f : kF) idx += std::to_string(f[0]) + " " + std::to_string(f[1]) + " " + std::to_string(f[2]) + " ";
  return R"(<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
 <asset><unit name="meter" meter="1"/><up_axis>Y_UP</up_axis></asset>
 <library_geometries><geometry id="cube"><mesh>
  <source id="pos"><float_array id="pos-array" count="24">)" + pos + R"(</float_array>
   <technique_common><accessor source="#pos-array" count="8" stride="3"><param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/></accessor></technique_common></source>
  <vertices id="verts"><input semantic="POSITION" source="#pos"/></vertices>
  <triangles count="12"><input semantic="VERTEX" source="#verts" offset="0"/><p>)" + idx + R"(</p></triangles>
 </mesh></geometry></library_geometries>
 <library_visual_scenes><visual_scene id="scene"><node id="n"><instance_geometry url="#cube"/></node></visual_scene></library_visual_scenes>
 <scene><instance_visual_scene url="#scene"/></scene>
</COLLADA>
)";
}
std::string base64(const std::string& bytes) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const unsigned b0 = static_cast<unsigned char>(bytes[i]);
    const unsigned b1 = i + 1 < bytes.size() ? static_cast<unsigned char>(bytes[i + 1]) : 0u;
    const unsigned b2 = i + 2 < bytes.size() ? static_cast<unsigned char>(bytes[i + 2]) : 0u;
    const unsigned w = (b0 << 16) | (b1 << 8) | b2;
    out += t[(w >> 18) & 63];
    out += t[(w >> 12) & 63];
    out += i + 1 < bytes.size() ? t[(w >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? t[w & 63] : '=';
  }
  return out;
}
std::string gltf() {  // glTF 2.0 with the buffer inline: 8 float positions, 36 uint16 indices
  std::string buffer;
  for (auto& v : kV)
    for (int a = 0; a < 3; ++a) {
      const float f = float(v[a]);
      buffer.append(reinterpret_cast<const char*>(&f), 4);
    }
  for (auto& f : kF)
    for (int k = 0; k < 3; ++k) {
      const std::uint16_t i = std::uint16_t(f[k]);
      buffer.append(reinterpret_cast<const char*>(&i), 2);
    }
  return R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}],
"meshes":[{"primitives":[{"attributes":{"POSITION":0},"indices":1}]}],
"buffers":[{"byteLength":168,"uri":"data:application/octet-stream;base64,)" + base64(buffer) + R"("}],
"bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":96},{"buffer":0,"byteOffset":96,"byteLength":72}],
"accessors":[{"bufferView":0,"componentType":5126,"count":8,"type":"VEC3","min":[0,0,0],"max":[10,10,10]},
{"bufferView":1,"componentType":5123,"count":36,"type":"SCALAR"}]})";
}

TEST(MeshImport, TheSameCubeFromEachFormat) {
  test::TempDir dir;
  BodyPlacement place;
  place.unit_m = unit_in_metres("cm");
  place.translation_m = Vec3(1, 2, 3);
  for (const auto& [name, text] : {std::pair{"cube.obj", obj()}, {"cube.stl", stl()}, {"cube.ply", ply()}, {"cube.dxf", dxf()},
                                   {"cube.dae", collada()}, {"cube.gltf", gltf()}}) {
    write(dir.path() / name, text);
    const ImportedBody b = import_body((dir.path() / name).string(), place);
    EXPECT_EQ(b.mesh.num_faces(), 12) << name;
    EXPECT_TRUE(b.repair.closed) << name << ": " << b.repair.summary();
    Eigen::AlignedBox<Real, 3> box;
    for (Index f = 0; f < b.mesh.num_faces(); ++f)
      for (int k = 0; k < 3; ++k) box.extend(b.mesh.vertices_m.col(b.mesh.faces(k, f)));
    EXPECT_LT((box.min() - Vec3(1, 2, 3)).norm(), 1e-6) << name;
    EXPECT_LT((box.max() - Vec3(1.1, 2.1, 3.1)).norm(), 1e-6) << name;
    // outward: a point inside is inside
    const MeshCollider c(b.mesh, {2, 2, 2}, 0.001, 0);
    EXPECT_TRUE(c.inside(Vec3(1.05, 2.05, 3.05))) << name;
    EXPECT_FALSE(c.inside(Vec3(1.2, 2.05, 3.05))) << name;
  }
}

// FBX is not simple enough to write by hand: assimp's own exporter writes the OBJ cube as
// ASCII FBX and the importer must read back the same box. (Its binary FBX writer in
// Debian's assimp 5.2.5 writes files that its own reader rejects, "block offset is out
// of range": the padding bug of assimp issue #4686; binary FBX from other tools reads.)
TEST(MeshImport, TheSameCubeFromFbx) {
  test::TempDir dir;
  write(dir.path() / "cube.obj", obj());
  Assimp::Importer importer;
  const aiScene* source = importer.ReadFile((dir.path() / "cube.obj").string(), aiProcess_Triangulate);
  ASSERT_NE(source, nullptr) << importer.GetErrorString();
  BodyPlacement place;
  place.unit_m = unit_in_metres("cm");
  place.translation_m = Vec3(1, 2, 3);
  for (const char* format : {"fbxa"}) {
    const fs::path file = dir.path() / (std::string("cube_") + format + ".fbx");
    Assimp::Exporter exporter;
    ASSERT_EQ(exporter.Export(source, format, file.string()), AI_SUCCESS) << exporter.GetErrorString();
    const ImportedBody b = import_body(file.string(), place);
    EXPECT_EQ(b.mesh.num_faces(), 12) << format;
    EXPECT_TRUE(b.repair.closed) << format << ": " << b.repair.summary();
    Eigen::AlignedBox<Real, 3> box;
    for (Index f = 0; f < b.mesh.num_faces(); ++f)
      for (int k = 0; k < 3; ++k) box.extend(b.mesh.vertices_m.col(b.mesh.faces(k, f)));
    EXPECT_LT((box.min() - Vec3(1, 2, 3)).norm(), 1e-6) << format;
    EXPECT_LT((box.max() - Vec3(1.1, 2.1, 3.1)).norm(), 1e-6) << format;
  }
  // a truncated FBX names itself
  const std::string bytes = [&] {
    std::ifstream in(dir.path() / "cube_fbxa.fbx", std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }();
  write(dir.path() / "cut.fbx", bytes.substr(0, bytes.size() / 3));
  try {
    import_body((dir.path() / "cut.fbx").string(), place);
    FAIL() << "a truncated FBX was read";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cut.fbx"), std::string::npos) << e.what();
  }
}

TEST(MeshImport, BadFilesNameThemselves) {
  test::TempDir dir;
  write(dir.path() / "truncated.stl", "solid x\n facet normal 0 0 1\n  outer loop\n   vertex 0 0\n");
  write(dir.path() / "empty.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nend_header\n1\n");
  write(dir.path() / "points.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n");
  write(dir.path() / "text.obj", "hello world\nthis is not obj\n");
  // assimp 5.2.5's PLY reader never returns on these two headers: checked before it reads
  write(dir.path() / "no_end.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n");
  write(dir.path() / "odd_line.ply", "ply\nformat ascii 1.0\nwhat is this\nend_header\n");
  write(dir.path() / "nan.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n");
  write(dir.path() / "inf.obj", "v 0 0 0\nv 1 0 0\nv 0 inf 0\nf 1 2 3\n");
  for (const char* f : {"truncated.stl", "empty.ply", "points.obj", "text.obj", "missing.stl", "no_end.ply",
                        "odd_line.ply", "nan.obj", "inf.obj"}) {
    try {
      import_body((dir.path() / f).string(), {});
      FAIL() << f;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(f), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(unit_in_metres("inch"), std::invalid_argument);
}

// Through a scene: every unreadable body is bad input (exit 2), the message names the
// scene file, the line and the key that named the body, then the body file and what is
// wrong with it; nothing is written.
TEST(MeshImport, AnUnreadableBodyIsABadInputNamingTheSceneLineAndKey) {
  test::TempDir dir;
  const std::vector<std::pair<std::string, std::string>> bodies = {
      {"empty.obj", ""},
      {"bad_index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n"},
      {"nan.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n"},
      {"flat.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n"},
      {"no_end.ply", "ply\nformat ascii 1.0\nelement vertex 3\n"},
      {"truncated.stl", "solid x\n facet normal 0 0 1\n  outer loop\n   vertex 0 0\n"},
      {"missing.obj", ""}};
  for (const auto& [file, text] : bodies) {
    if (file != "missing.obj") write(dir.path() / file, text);
    const std::string scene = test::small_scene_text() + "\n[[colliders]]\ntype = \"sphere\"\ncenter_m = [0.0, 0.0, 0.0]\nradius_m = 0.1\n" +
                              "\n[[colliders]]\ntype = \"mesh\"\nfile = \"../" + file + "\"\nunits = \"m\"\n";
    test::write_scene(dir.path(), "body", scene);
    const int line = 1 + static_cast<int>(std::count(scene.begin(), scene.begin() + scene.find("file = \"../"), '\n'));
    const test::CommandResult r = test::run_drape("simulate body/scene.toml -q", dir.path());
    EXPECT_EQ(r.exit_code, 2) << file << ": " << r.output;
    EXPECT_NE(r.output.find("body/scene.toml:" + std::to_string(line) + ": colliders[1].file: "), std::string::npos)
        << file << ": " << r.output;
    EXPECT_NE(r.output.find(file), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir.path() / "output/body/cache/manifest.json")) << file;
  }
  // a mesh sequence whose second frame has another topology: the sequence key
  write(dir.path() / "a.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n");
  write(dir.path() / "b.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 3 2\n");
  test::write_scene(dir.path(), "seq",
                    test::small_scene_text() + "\n[[colliders]]\ntype = \"mesh\"\nunits = \"m\"\nsequence = "
                                               "[{t_s = 0.0, file = \"../a.obj\"}, {t_s = 0.1, file = \"../b.obj\"}]\n");
  const test::CommandResult r = test::run_drape("simulate seq/scene.toml -q", dir.path());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("colliders[0].sequence: "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("one topology"), std::string::npos) << r.output;
}

TEST(MeshImport, ASceneWithAMeshBodyDrapesOnIt) {
  test::TempDir dir;
  const fs::path scene_dir = dir.path() / "box";
  fs::create_directories(scene_dir);
  // a 40 cm box under the small scene's sheet (which hangs at y = 1 m, 0.5 x 0.4 m)
  std::string body;
  for (auto& v : kV)
    body += "v " + std::to_string(4 * v[0] - 20) + " " + std::to_string(4 * v[1] + 50) + " " + std::to_string(4 * v[2] - 20) + "\n";
  for (auto& f : kF) body += "f " + std::to_string(f[0] + 1) + " " + std::to_string(f[1] + 1) + " " + std::to_string(f[2] + 1) + "\n";
  write(scene_dir / "box.obj", body);
  std::string text = test::replace_once(test::small_scene_text(), "[pins]\ncorners = [\"top_left\", \"top_right\"]\n", "");
  text = test::replace_once(text, "center_m = [0.0, 1.0, 0.0]", "center_m = [0.0, 0.95, 0.0]\nrotation_deg = [-90.0, 0.0, 0.0]");
  text += "\n[[colliders]]\ntype = \"mesh\"\nfile = \"box.obj\"\nunits = \"cm\"\ncells = 4\noffset_m = 0.003\nfriction = 0.5\n";
  write(scene_dir / "scene.toml", text);
  const SceneDesc scene = parse_scene_file((scene_dir / "scene.toml").string());
  auto sim = build_simulation(scene);
  sim->advance_to(0.25);
  const auto* box = dynamic_cast<const MeshCollider*>(sim->colliders().at(0).get());
  ASSERT_NE(box, nullptr);
  EXPECT_EQ(box->count_inside(sim->state().x_m), 0);
  EXPECT_GT(sim->contacts_last_step(), 0);
  // over the box's top (y = 0.9 m) the sheet rests at the offset; its edges hang over
  int over = 0;
  for (Index p = 0; p < sim->model().num_particles; ++p) {
    const Vec3 x = sim->state().x_m.col(p);
    if (std::abs(x.x()) > 0.19 || std::abs(x.z()) > 0.19) continue;
    EXPECT_GT(x.y(), 0.9 + 0.003 - 1e-4);
    ++over;
  }
  EXPECT_GT(over, 4);
  // the manifest counts particles inside the body every frame (and only for mesh bodies)
  ASSERT_EQ(run_simulate(scene, {true, (dir.path() / "out").string()}), kExitOk);
  const nlohmann::json j = read_manifest(dir.path() / "out" / "cache" / "manifest.json");
  ASSERT_EQ(j["frames"].size(), 6u);
  for (const auto& f : j["frames"]) EXPECT_EQ(f.at("inside_body"), 0);
  EXPECT_EQ(j["components"]["colliders"][0], "mesh");
  // timings beside the manifest: one row per frame, contact time within the frame's
  {
    std::ifstream in(dir.path() / "out" / "timings.csv");
    std::string line;
    std::getline(in, line);
    EXPECT_EQ(line, "frame,t_s,wall_s,contact_wall_s");
    int rows = 0;
    double contact = 0;
    while (std::getline(in, line)) {
      ++rows;
      double t = 0, wall = 0, c = 0;
      int frame = 0;
      ASSERT_EQ(std::sscanf(line.c_str(), "%d,%lf,%lf,%lf", &frame, &t, &wall, &c), 4) << line;
      EXPECT_EQ(frame, rows);
      EXPECT_LE(c, wall + 1e-6);
      contact += c;
    }
    EXPECT_EQ(rows, 6);
    EXPECT_GT(contact, 0);
  }
  const SceneDesc plain = parse_scene_file(test::write_scene(dir.path(), "plain", test::small_scene_text()).string());
  ASSERT_EQ(run_simulate(plain, {true, (dir.path() / "plain_out").string()}), kExitOk);
  const nlohmann::json plain_frame = read_manifest(dir.path() / "plain_out" / "cache" / "manifest.json")["frames"][0];
  EXPECT_FALSE(plain_frame.contains("inside_body"));
  EXPECT_FALSE(plain_frame.contains("self_contact_violations"));
  // with self-contact, the frames count its violations (none in a sheet that hangs)
  const SceneDesc selfc = parse_scene_file(
      test::write_scene(dir.path(), "selfc", test::small_scene_text() + "\n[self_contact]\nthickness_m = 0.004\n").string());
  ASSERT_EQ(run_simulate(selfc, {true, (dir.path() / "selfc_out").string()}), kExitOk);
  for (const auto& f : read_manifest(dir.path() / "selfc_out" / "cache" / "manifest.json")["frames"])
    EXPECT_EQ(f.at("self_contact_violations"), 0);
  // a missing unit is an error naming the key
  write(scene_dir / "scene.toml", test::replace_once(text, "units = \"cm\"\n", ""));
  try {
    parse_scene_file((scene_dir / "scene.toml").string());
    FAIL();
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("units"), std::string::npos) << e.what();
  }
}

TEST(MeshImport, TheMannequinCommandWritesTheDressFormItMeasures) {
  test::TempDir dir;
  const test::CommandResult r = test::run_drape("mannequin --bust-m 0.92 --waist-m 0.74 --hip-m 1.0 -o form.obj", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const ImportedBody b = import_body((dir.path() / "form.obj").string(), {});
  EXPECT_TRUE(b.repair.closed) << b.repair.summary();
  EXPECT_FALSE(b.repair.turned_outward);
  DressFormSpec spec;
  const DressFormLevels lv = dress_form_levels(spec);
  EXPECT_NEAR(section_perimeter(b.mesh, lv.bust + 1e-7), 0.92, 0.0092);
  EXPECT_NEAR(section_perimeter(b.mesh, lv.waist + 1e-7), 0.74, 0.0074);
  EXPECT_NEAR(section_perimeter(b.mesh, lv.hip + 1e-7), 1.00, 0.0100);
  const test::CommandResult bad = test::run_drape("mannequin --waist-m 1.2 -o bad.obj", dir.path());
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output.find("waist_m"), std::string::npos) << bad.output;
  EXPECT_FALSE(fs::exists(dir.path() / "bad.obj"));
}

// the box of the last mesh in the draw list at time t_s (the body drawn after the cloth)
Eigen::AlignedBox<Real, 3> last_body_box(const SceneLook& look, Real t_s) {
  MeshFrame frame;
  frame.positions_m = Matrix3X::Zero(3, 3);
  frame.triangles = Eigen::Matrix<Index, 3, Eigen::Dynamic>(3, 1);
  frame.triangles << 0, 1, 2;
  const render::DrawList d = make_draw_list(look, frame, t_s);
  const render::Mesh& body = d.meshes.back();
  Eigen::AlignedBox<Real, 3> box;
  for (std::size_t v = 0; v + 2 < body.positions.size(); v += 3)
    box.extend(Vec3(body.positions[v], body.positions[v + 1], body.positions[v + 2]));
  return box;
}

TEST(MeshImport, KeyframedBodiesMoveInTheSimulationAndInTheDrawList) {
  test::TempDir dir;
  const fs::path scene_dir = dir.path() / "lift";
  fs::create_directories(scene_dir);
  write(scene_dir / "box.obj", obj());  // the 10 cm cube, in cm: [0, 0.1]^3 m
  std::string text = test::replace_once(test::small_scene_text(), "[pins]\ncorners = [\"top_left\", \"top_right\"]\n", "");
  text += "\n[[colliders]]\ntype = \"mesh\"\nfile = \"box.obj\"\nunits = \"cm\"\n"
          "keyframes = [{ t_s = 0.0, translation_m = [0.0, 0.0, 0.0] },\n"
          "             { t_s = 0.25, translation_m = [0.0, 0.5, 0.0], rotation_deg = [0.0, 90.0, 0.0] }]\n";
  write(scene_dir / "scene.toml", text);
  const SceneDesc scene = parse_scene_file((scene_dir / "scene.toml").string());
  ASSERT_EQ(scene.colliders[0].keyframes.size(), 2u);
  EXPECT_EQ(build_simulation(scene)->colliders()[0]->name(), "moving_mesh");
  // the draw list puts the body at the frame's pose: halfway, half the lift and 45 degrees
  const SceneLook look = make_scene_look(scene, render::Box(), "", 16.0f / 9.0f);
  ASSERT_EQ(look.moving.size(), 1u);
  const Eigen::AlignedBox<Real, 3> box = last_body_box(look, 0.125);
  EXPECT_NEAR(box.min().y(), 0.25, 1e-6);
  EXPECT_NEAR(box.max().y(), 0.35, 1e-6);
  EXPECT_NEAR(box.sizes().x(), 0.1 * std::sqrt(2.0), 1e-6);  // the cube turned 45 degrees about y
  // bad keyframes name the key
  for (const std::string& bad : {std::string("keyframes = [{ t_s = 0.5 }, { t_s = 0.25 }]"),
                                 std::string("keyframes = [{ t_s = 0.0, spin = 1.0 }]"),
                                 std::string("keyframes = [{ translation_m = [0.0, 0.0, 0.0] }]")}) {
    std::string t = test::replace_once(text, text.substr(text.find("keyframes")), bad + "\n");
    write(scene_dir / "scene.toml", t);
    try {
      parse_scene_file((scene_dir / "scene.toml").string());
      ADD_FAILURE() << bad;
    } catch (const SceneError& e) {
      EXPECT_NE(std::string(e.what()).find("keyframes"), std::string::npos) << e.what();
    }
  }
}

TEST(MeshImport, MeshSequenceBodiesDeformInTheSimulationAndInTheDrawList) {
  test::TempDir dir;
  const fs::path scene_dir = dir.path() / "grow";
  fs::create_directories(scene_dir);
  write(scene_dir / "low.obj", obj());        // top at 10 cm
  write(scene_dir / "high.obj", obj(30));     // the same vertices, top at 30 cm
  write(scene_dir / "other.obj", test::replace_once(obj(), "f 1 3 2\n", ""));  // a face short
  std::string text = test::replace_once(test::small_scene_text(), "[pins]\ncorners = [\"top_left\", \"top_right\"]\n", "");
  const std::string body = "\n[[colliders]]\ntype = \"mesh\"\nunits = \"cm\"\n"
                           "sequence = [{ t_s = 0.0, file = \"low.obj\" }, { t_s = 0.25, file = \"high.obj\" }]\n";
  write(scene_dir / "scene.toml", text + body);
  const SceneDesc scene = parse_scene_file((scene_dir / "scene.toml").string());
  ASSERT_EQ(scene.colliders[0].sequence.size(), 2u);
  EXPECT_EQ(build_simulation(scene)->colliders()[0]->name(), "mesh_sequence");
  // the draw list blends the frames: halfway, the top at 20 cm
  const SceneLook look = make_scene_look(scene, render::Box(), "", 16.0f / 9.0f);
  ASSERT_EQ(look.deforming.size(), 1u);
  const Eigen::AlignedBox<Real, 3> box = last_body_box(look, 0.125);
  EXPECT_NEAR(box.min().y(), 0.0, 1e-6);
  EXPECT_NEAR(box.max().y(), 0.2, 1e-6);
  // a frame of another topology names its file; bad sequences name the key
  write(scene_dir / "scene.toml", text + test::replace_once(body, "high.obj", "other.obj"));
  try {
    build_simulation(parse_scene_file((scene_dir / "scene.toml").string()));
    ADD_FAILURE() << "a sequence of two topologies was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("other.obj"), std::string::npos) << e.what();
  }
  for (const std::string& bad : {std::string("sequence = [{ t_s = 0.5, file = \"low.obj\" }, { t_s = 0.25, file = \"high.obj\" }]"),
                                 std::string("sequence = [{ t_s = 0.0, file = \"missing.obj\" }]"),
                                 std::string("sequence = [{ t_s = 0.0 }]"),
                                 std::string("sequence = [{ t_s = 0.0, file = \"low.obj\", scale = 2.0 }]"),
                                 std::string("sequence = []")}) {
    write(scene_dir / "scene.toml", text + test::replace_once(body, body.substr(body.find("sequence")), bad + "\n"));
    try {
      parse_scene_file((scene_dir / "scene.toml").string());
      ADD_FAILURE() << bad;
    } catch (const SceneError& e) {
      EXPECT_NE(std::string(e.what()).find("sequence"), std::string::npos) << e.what();
    }
  }
  // not both a file and a sequence, and no keyframes on a sequence
  for (const std::string& extra : {std::string("file = \"low.obj\"\n"), std::string("keyframes = [{ t_s = 0.0 }]\n")}) {
    write(scene_dir / "scene.toml", text + body + extra);
    EXPECT_THROW(parse_scene_file((scene_dir / "scene.toml").string()), SceneError) << extra;
  }
}

// the draw list's meshes of one material
std::vector<const render::Mesh*> meshes_of(const SceneLook& look, int material) {
  std::vector<const render::Mesh*> out;
  for (const render::Mesh& m : look.base.meshes)
    if (m.material == material) out.push_back(&m);
  return out;
}

// A body whose faces run every edge once each way around a positive volume is drawn with
// its back faces culled; an open one is not. The floor of the studio backdrop is a
// backdrop (drawn at one sample outside the other meshes); a floor meeting a horizon is not
TEST(MeshImport, ClosedBodiesAreCulledAndTheStudioFloorIsABackdrop) {
  test::TempDir dir;
  const fs::path scene_dir = dir.path() / "cull";
  fs::create_directories(scene_dir);
  write(scene_dir / "box.obj", obj());
  std::string open_box = obj();
  open_box = open_box.substr(0, open_box.rfind("f "));  // the last face left out
  write(scene_dir / "open.obj", open_box);
  const std::string text = test::small_scene_text() + "\n[[colliders]]\ntype = \"mesh\"\nfile = \"BODY\"\nunits = \"cm\"\n";
  for (const auto& [file, closed] : {std::pair{"box.obj", true}, {"open.obj", false}}) {
    write(scene_dir / "scene.toml", test::replace_once(text, "BODY", file));
    const SceneLook look = make_scene_look(parse_scene_file((scene_dir / "scene.toml").string()), render::Box(), "",
                                           16.0f / 9.0f);
    const auto bodies = meshes_of(look, kBodyMaterial);
    ASSERT_EQ(bodies.size(), 1u) << file;
    EXPECT_EQ(bodies[0]->closed, closed) << file;
    EXPECT_FLOAT_EQ(bodies[0]->depth_offset_m, 0.005f);  // the default body_depth_offset_m
    const auto floors = meshes_of(look, kGroundMaterial);
    ASSERT_EQ(floors.size(), 1u);
    EXPECT_TRUE(floors[0]->backdrop);
  }
  // the parametric dress form is closed (fans at the bottom and the neck); with a horizon
  // the floor has an edge to be seen; body_depth_offset_m reaches the body, not the floor
  write(scene_dir / "scene.toml", test::small_scene_text() +
                                      "\n[[colliders]]\ntype = \"dress_form\"\nheight_m = 1.68\nbust_m = 0.88\n"
                                      "waist_m = 0.70\nhip_m = 0.96\n\n[render]\nbackdrop = \"horizon\"\n"
                                      "body_depth_offset_m = 0.002\n");
  const SceneLook look = make_scene_look(parse_scene_file((scene_dir / "scene.toml").string()), render::Box(), "",
                                         16.0f / 9.0f);
  ASSERT_EQ(meshes_of(look, kBodyMaterial).size(), 1u);
  EXPECT_TRUE(meshes_of(look, kBodyMaterial)[0]->closed);
  EXPECT_FLOAT_EQ(meshes_of(look, kBodyMaterial)[0]->depth_offset_m, 0.002f);
  EXPECT_EQ(meshes_of(look, kGroundMaterial)[0]->depth_offset_m, 0.0f);
  ASSERT_EQ(meshes_of(look, kGroundMaterial).size(), 1u);
  EXPECT_FALSE(meshes_of(look, kGroundMaterial)[0]->backdrop);
}

}  // namespace
}  // namespace drape

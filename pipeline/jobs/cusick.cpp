#include "pipeline/jobs/cusick.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <utility>

#include "pipeline/io/atomic_file.h"
#include "pipeline/jobs/progress.h"
#include "pipeline/jobs/simulate.h"
#include "pipeline/scene/build_simulation.h"
#include "sim/core/det_math.h"
#include "sim/fabric/fabric.h"
#include "pipeline/draw/draw_scene.h"
#include "render/image/plot.h"

namespace drape {

namespace fs = std::filesystem;

Real Shadow::area_m2() const {
  std::size_t n = 0;
  for (std::uint8_t c : covered) n += c;
  return Real(n) * cell_m * cell_m;
}

Real Shadow::outer_radius_m(Real phi) const {
  // march outward in steps of a quarter cell; the last covered sample is the edge
  const Real half = 0.5 * size * cell_m, step = cell_m / 4;
  Real outer = 0;
  for (Real r = 0; r < half; r += step) {
    const int i = int(std::floor((r * std::cos(phi) + half) / cell_m));
    const int j = int(std::floor((r * std::sin(phi) + half) / cell_m));
    if (i < 0 || j < 0 || i >= size || j >= size) break;
    if (covered[size_t(j) * size_t(size) + size_t(i)]) outer = r;
  }
  return outer;
}

Shadow shadow_of(const Matrix3X& x, const Eigen::Matrix<Index, 3, Eigen::Dynamic>& tris, Real cx, Real cz,
                 Real half_width_m, Real cell_m) {
  if (!(cell_m > 0) || !(half_width_m > cell_m))
    throw std::invalid_argument("shadow: expected a positive cell size smaller than the half width");
  Shadow s;
  s.cell_m = cell_m;
  s.size = int(std::ceil(2 * half_width_m / cell_m));
  s.covered.assign(size_t(s.size) * size_t(s.size), 0);
  const Real half = 0.5 * s.size * cell_m;
  for (Index t = 0; t < tris.cols(); ++t) {
    Real px[3], pz[3];
    for (int k = 0; k < 3; ++k) {
      px[k] = x(0, tris(k, t)) - cx + half;
      pz[k] = x(2, tris(k, t)) - cz + half;
    }
    const Real area2 = (px[1] - px[0]) * (pz[2] - pz[0]) - (px[2] - px[0]) * (pz[1] - pz[0]);
    if (area2 == 0) continue;  // seen edge-on: covers nothing
    const int i0 = std::max(0, int(std::floor(std::min({px[0], px[1], px[2]}) / cell_m)));
    const int i1 = std::min(s.size - 1, int(std::floor(std::max({px[0], px[1], px[2]}) / cell_m)));
    const int j0 = std::max(0, int(std::floor(std::min({pz[0], pz[1], pz[2]}) / cell_m)));
    const int j1 = std::min(s.size - 1, int(std::floor(std::max({pz[0], pz[1], pz[2]}) / cell_m)));
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) {
        const Real qx = (i + 0.5) * cell_m, qz = (j + 0.5) * cell_m;
        // barycentric signs, either winding (a fold seen from above is flipped)
        const Real w0 = (px[1] - qx) * (pz[2] - qz) - (px[2] - qx) * (pz[1] - qz);
        const Real w1 = (px[2] - qx) * (pz[0] - qz) - (px[0] - qx) * (pz[2] - qz);
        const Real w2 = (px[0] - qx) * (pz[1] - qz) - (px[1] - qx) * (pz[0] - qz);
        if ((w0 >= 0 && w1 >= 0 && w2 >= 0) || (w0 <= 0 && w1 <= 0 && w2 <= 0))
          s.covered[size_t(j) * size_t(s.size) + size_t(i)] = 1;
      }
  }
  return s;
}

int count_nodes(const Shadow& shadow, Real min_prominence_m) {
  const int n = 720, half_window = 5;  // 0.5 degree samples, smoothed over +-2.5 degrees
  std::vector<Real> raw(n), r(n);
  for (int k = 0; k < n; ++k) raw[size_t(k)] = shadow.outer_radius_m(2 * M_PI * k / n);
  for (int k = 0; k < n; ++k) {
    Real sum = 0;
    for (int d = -half_window; d <= half_window; ++d) sum += raw[size_t((k + d + n) % n)];
    r[size_t(k)] = sum / (2 * half_window + 1);
  }
  // a node: a sample no lower than its neighbours whose prominence (its height above the
  // higher of the lowest points reached on each side before meeting a higher sample) is
  // at least min_prominence_m; plateaus count once (the first sample of one)
  const Real top = *std::max_element(r.begin(), r.end());
  int nodes = 0;
  for (int k = 0; k < n; ++k) {
    const Real here = r[size_t(k)];
    if (here < r[size_t((k + n - 1) % n)] || here < r[size_t((k + 1) % n)]) continue;
    if (here == r[size_t((k + n - 1) % n)]) continue;  // inside a plateau: counted at its start
    Real low_left = here, low_right = here;
    bool higher_left = false, higher_right = false;
    for (int d = 1; d < n && !higher_left; ++d) {
      const Real v = r[size_t((k - d + n * 2) % n)];
      if (v > here) higher_left = true;
      else low_left = std::min(low_left, v);
    }
    for (int d = 1; d < n && !higher_right; ++d) {
      const Real v = r[size_t((k + d) % n)];
      if (v > here) higher_right = true;
      else low_right = std::min(low_right, v);
    }
    // the highest peak has no higher sample: its prominence is over the lowest radius
    const Real base = (here == top) ? std::min(low_left, low_right) : std::max(low_left, low_right);
    if (here - base >= min_prominence_m) ++nodes;
  }
  return nodes;
}

Real drape_coefficient(Real shadow, Real disc, Real specimen) {
  if (!(disc > 0) || !(specimen > disc))
    throw std::invalid_argument("drape coefficient: expected specimen area > support area > 0");
  return (shadow - disc) / (specimen - disc);
}

namespace {

// the smallest and the largest of a preset's repeats' drape coefficients
std::pair<Real, Real> dc_range(const CusickRow& r) {
  const auto [lo, hi] = std::minmax_element(r.repeat_dc.begin(), r.repeat_dc.end());
  return {*lo, *hi};
}

const int kTile = 320;  // pixels per specimen in shadows.png

std::string table_markdown(const SceneDesc& scene, const CusickOptions& o, const std::vector<CusickRow>& rows,
                           Real specimen_area) {
  std::string out = "# Drape test: " + scene.name + "\n\n";
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "%s: specimen %.4g m^2 (%.1f cm across as a circle) on a support of %.1f cm diameter, state at "
                "t = %.3g s. DC = (shadow - support) / (specimen - support); nodes: folds standing at least "
                "%.0f mm out; drop: the lowest point below the support.\n\n",
                scene.path.c_str(), specimen_area, 200 * std::sqrt(specimen_area / M_PI), 200 * o.support_radius_m,
                scene.duration_s, 1000 * o.min_prominence_m);
  out += buf;
  if (o.repeats > 1) {
    std::snprintf(buf, sizeof buf,
                  "%d runs per fabric, the specimen laid off the support's centre by %.1f mm or more (in new "
                  "directions) after the first: the mean DC and its range over the runs, each run's nodes; drop "
                  "from the first, speed and stretch the largest.\n\n",
                  o.repeats, 1000 * o.repeat_shift_m);
    out += buf;
    out += "| fabric | bending length weft / warp, cm | drape coefficient (mean) | DC min / max | nodes | drop, cm | "
           "max speed at end, cm/s | max stretch, % |\n";
    out += "|---|---|---|---|---|---|---|---|\n";
  } else {
    out += "| fabric | bending length weft / warp, cm | drape coefficient | nodes | drop, cm | max speed at end, cm/s | "
           "max stretch, % |\n";
    out += "|---|---|---|---|---|---|---|\n";
  }
  for (const CusickRow& r : rows) {
    std::string nodes = std::to_string(r.nodes), range;
    if (o.repeats > 1) {
      nodes.clear();
      for (std::size_t k = 0; k < r.repeat_nodes.size(); ++k)
        nodes += (k ? ", " : "") + std::to_string(r.repeat_nodes[k]);
      const auto [lo, hi] = dc_range(r);
      std::snprintf(buf, sizeof buf, " %.3f / %.3f |", lo, hi);
      range = buf;
    }
    std::snprintf(buf, sizeof buf, "| %s | %.2f / %.2f | %.3f |%s %s | %.1f | %.2f | %.2f |\n", r.fabric.c_str(),
                  r.bending_length_weft_cm, r.bending_length_warp_cm, r.drape_coefficient, range.c_str(),
                  nodes.c_str(), 100 * r.lowest_drop_m, 100 * r.max_speed_m_s, r.max_stretch_pct);
    out += buf;
  }
  return out;
}

std::string table_csv(const std::vector<CusickRow>& rows) {
  std::string out =
      "fabric,bending_length_weft_cm,bending_length_warp_cm,drape_coefficient,nodes,drop_m,max_speed_m_s,"
      "max_stretch_pct,runs,dc_min,dc_max\n";
  char buf[320];
  for (const CusickRow& r : rows) {
    const auto [lo, hi] = dc_range(r);
    std::snprintf(buf, sizeof buf, "%s,%.6g,%.6g,%.6g,%d,%.6g,%.6g,%.6g,%zu,%.6g,%.6g\n", r.fabric.c_str(),
                  r.bending_length_weft_cm, r.bending_length_warp_cm, r.drape_coefficient, r.nodes, r.lowest_drop_m,
                  r.max_speed_m_s, r.max_stretch_pct, r.repeat_dc.size(), lo, hi);
    out += buf;
  }
  return out;
}

// one tile: the shadow in grey on white, the support's outline in red, labelled below
void draw_tile(render::Image& img, int x0, const Shadow& s, Real support_radius, const CusickRow& row) {
  const int side = kTile - 20;
  for (int py = 0; py < side; ++py)
    for (int px = 0; px < side; ++px) {
      const int i = px * s.size / side, j = py * s.size / side;
      if (!s.covered[size_t(j) * size_t(s.size) + size_t(i)]) continue;
      std::uint8_t* p = &img.rgba[(size_t(py + 10) * size_t(img.width) + size_t(x0 + 10 + px)) * 4];
      p[0] = p[1] = p[2] = 70;
    }
  const Real px_per_m = side / (s.size * s.cell_m);
  for (int k = 0; k < 1440; ++k) {
    const Real a = 2 * M_PI * k / 1440;
    const int px = int(side / 2 + support_radius * px_per_m * std::cos(a));
    const int py = int(side / 2 + support_radius * px_per_m * std::sin(a));
    if (px < 0 || py < 0 || px >= side || py >= side) continue;
    std::uint8_t* p = &img.rgba[(size_t(py + 10) * size_t(img.width) + size_t(x0 + 10 + px)) * 4];
    p[0] = 220;
    p[1] = p[2] = 40;
  }
  char label[96];
  std::snprintf(label, sizeof label, "DC %.2f, %d nodes", row.drape_coefficient, row.nodes);
  render::draw_text(img, x0 + 10, kTile, row.fabric, 2, {0, 0, 0});
  render::draw_text(img, x0 + 10, kTile + 22, label, 2, {0, 0, 0});
}

}  // namespace

render::Image render_cusick_view(render::Renderer& renderer, const SceneDesc& scene, const ClothModel& model,
                                 const Matrix3X& x, CusickView view, Real cx, Real cz, Real half_width_m) {
  MeshFrame frame;
  frame.positions_m = x;
  frame.normals = Matrix3X(3, 0);  // the renderer's smooth normals
  frame.uv_m = model.rest_uv_m;
  frame.triangles = model.triangles;
  render::Box box;
  for (Index p = 0; p < x.cols(); ++p) box.extend(x.col(p).cast<float>());
  SceneLook look = make_scene_look(scene, box, "", 1.0f, true);
  render::Camera& c = look.base.camera;
  if (view == CusickView::top) {
    c = render::Camera{};
    c.orthographic = true;
    c.ortho_half_height_m = float(half_width_m);
    c.target = render::Vec3f(float(cx), box.max.y(), float(cz));
    c.position = c.target + render::Vec3f(0, 1, 0);
    c.up = render::Vec3f(0, 0, -1);  // the screen's right is +x and its down +z, as in shadows.png
    // the support's shadow on the floor far below would cover half the square
    for (render::Light& l : look.base.lights) l.casts_shadow = false;
  } else {
    c = render::camera_orbit(box, 30, 35, 1.0f, float(scene.render.fov_deg));
  }
  return renderer.render(make_draw_list(look, frame, scene.duration_s));
}

Vec2 cusick_repeat_shift_m(int k, Real shift_m) {
  if (k <= 1) return Vec2::Zero();
  const Real r = shift_m * Real(1 + (k - 2) / 3), a = Real((k - 2) % 3) * 2 * M_PI / 3;
  return Vec2(r * det::cos(a), r * det::sin(a));
}

std::vector<CusickRow> run_cusick(const SceneDesc& scene, const CusickOptions& o) {
  if (o.fabrics.empty()) throw std::invalid_argument("--fabrics: expected at least one preset name");
  if (o.repeats < 1 || o.repeats > 20) throw std::invalid_argument("--repeats: expected 1 to 20 runs per preset");
  if (!(o.repeat_shift_m >= 0 && cusick_repeat_shift_m(o.repeats, o.repeat_shift_m).norm() <= 0.01 + 1e-12))
    throw std::invalid_argument("--repeat-shift-m: expected a shift from 0 to 0.01 m for the last run (the shift "
                                "grows by itself every third run)");
  if (!(o.support_radius_m > 0)) throw std::invalid_argument("--support-radius-m: expected a positive radius (m)");
  if (!(o.min_prominence_m > 0)) throw std::invalid_argument("--min-node-m: expected a positive height (m)");
  // every preset found before the first run
  const auto preset_file = [&](const std::string& name) {
    std::string looked_for;
    const std::string file = fabric_preset_file(scene.path, name, &looked_for);
    if (file.empty())
      throw SceneError(scene.path, 0, "fabric.preset",
                       "--fabrics: no fabric preset '" + name + "' (looked for " + looked_for + ")");
    return file;
  };
  for (const std::string& name : o.fabrics) preset_file(name);
  std::vector<CusickRow> rows;
  std::vector<Shadow> shadows;
  std::vector<render::Image> views;  // per run: top, three-quarter
  Real specimen_area = 0;
  std::unique_ptr<render::Renderer> renderer;
  Progress progress("drape-test " + scene.name, static_cast<std::int64_t>(o.fabrics.size()) * o.repeats, o.quiet,
                    1.0, false, "run");
  std::int64_t runs = 0;
  for (const std::string& name : o.fabrics) {
    SceneDesc s = scene;
    s.render.cloth_look = FabricLook{};  // the preset's own [look], not the scene's preset's
    s.sheet.fabric = load_fabric_file(preset_file(name), &scene.sheet.fabric, &s.render.cloth_look);
    CusickRow row;
    for (int repeat = 1; repeat <= o.repeats; ++repeat) {
      auto sim = build_simulation(s);
      const ClothModel& m = sim->model();
      specimen_area = m.area_m2.sum();
      if (!(specimen_area > M_PI * o.support_radius_m * o.support_radius_m))
        throw std::invalid_argument("drape-test: the specimen (" + std::to_string(specimen_area) +
                                    " m^2) is not larger than the support disc");
      // the support's centre: under the specimen's centre as laid out; its top: the lowest
      // point at the start (the specimen lies flat on it)
      const Real cx = sim->state().x_m.row(0).mean(), cz = sim->state().x_m.row(2).mean();
      const Real start_y = sim->state().x_m.row(1).minCoeff();
      const Real reach = std::sqrt((sim->state().x_m.row(0).array() - cx).square().maxCoeff() +
                                   (sim->state().x_m.row(2).array() - cz).square().maxCoeff());
      // a repeat after the first: the specimen laid off the support's centre, rigidly
      const Vec2 shift = cusick_repeat_shift_m(repeat, o.repeat_shift_m);
      sim->mutable_state().x_m.row(0).array() += shift.x();
      sim->mutable_state().x_m.row(2).array() += shift.y();
      sim->advance_to(s.duration_s);
      const FrameMetrics fm = sim->measure_and_check();
      Shadow sh = shadow_of(sim->state().x_m, m.triangles, cx, cz, 1.05 * reach + shift.norm(), 5e-4);
      const Real dc = drape_coefficient(sh.area_m2(), M_PI * o.support_radius_m * o.support_radius_m, specimen_area);
      const int nodes = count_nodes(sh, o.min_prominence_m);
      row.repeat_dc.push_back(dc);
      row.repeat_nodes.push_back(nodes);
      row.max_speed_m_s = std::max(row.max_speed_m_s, fm.max_speed_m_s);
      row.max_stretch_pct = std::max(row.max_stretch_pct, fm.stretch.max_pct);
      progress.update(++runs, 0, 0);
      if (repeat > 1) continue;
      // the first repeat's shadow, pictures, nodes and drop stand for the preset
      row.nodes = nodes;
      row.lowest_drop_m = start_y - sim->state().x_m.row(1).minCoeff();
      if (o.pictures) {
        if (!renderer) {
          render::RenderSettings rs;
          rs.width = rs.height = kCusickView;
          rs.msaa = scene.render.msaa;
          renderer = std::make_unique<render::Renderer>(rs);
        }
        const Real half = 0.5 * sh.size * sh.cell_m;  // the shadow raster's square
        for (CusickView v : {CusickView::top, CusickView::three_quarter})
          views.push_back(render_cusick_view(*renderer, s, m, sim->state().x_m, v, cx, cz, half));
      }
      shadows.push_back(std::move(sh));
    }
    row.fabric = name;
    const Fabric& f = s.sheet.fabric;
    row.bending_length_weft_cm = units::bending_length_from_bending(f.bending_weft_N_m, f.density_kg_m2);
    row.bending_length_warp_cm = units::bending_length_from_bending(f.bending_warp_N_m, f.density_kg_m2);
    for (Real dc : row.repeat_dc) row.drape_coefficient += dc;
    row.drape_coefficient /= Real(row.repeat_dc.size());
    rows.push_back(row);
  }
  progress.end_line();
  const fs::path dir = fs::path(output_dir_for(scene, {o.quiet, o.output_dir})) / "drape_test";
  fs::create_directories(dir);
  write_file_atomic(dir / "table.md", table_markdown(scene, o, rows, specimen_area));
  write_file_atomic(dir / "table.csv", table_csv(rows));
  render::Image img;
  img.width = kTile * int(rows.size());
  img.height = kTile + 50;
  img.rgba.assign(size_t(img.width) * size_t(img.height) * 4, 255);
  for (std::size_t k = 0; k < rows.size(); ++k)
    draw_tile(img, kTile * int(k), shadows[k], o.support_radius_m, rows[k]);
  const std::vector<std::uint8_t> png = render::encode_png(img);
  write_file_atomic(dir / "shadows.png", std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
  if (o.pictures) {
    // a column per preset: from above, then at three quarters, then the label
    render::Image all;
    all.width = kCusickView * int(rows.size());
    all.height = 2 * kCusickView + 50;
    all.rgba.assign(size_t(all.width) * size_t(all.height) * 4, 255);
    for (std::size_t k = 0; k < rows.size(); ++k)
      for (int v = 0; v < 2; ++v) {
        const render::Image& tile = views[2 * k + size_t(v)];
        for (int y = 0; y < kCusickView; ++y)
          std::copy_n(&tile.rgba[size_t(y) * size_t(kCusickView) * 4], size_t(kCusickView) * 4,
                      &all.rgba[(size_t(y + v * kCusickView) * size_t(all.width) + k * kCusickView) * 4]);
        char label[96];
        std::snprintf(label, sizeof label, "DC %.2f, %d nodes", rows[k].drape_coefficient, rows[k].nodes);
        render::draw_text(all, int(k) * kCusickView + 10, 2 * kCusickView + 4, rows[k].fabric, 2, {0, 0, 0});
        render::draw_text(all, int(k) * kCusickView + 10, 2 * kCusickView + 26, label, 2, {0, 0, 0});
      }
    const std::vector<std::uint8_t> pictures = render::encode_png(all);
    write_file_atomic(dir / "drapes.png",
                      std::string_view(reinterpret_cast<const char*>(pictures.data()), pictures.size()));
  }
  if (!o.quiet) std::fprintf(stderr, "drape-test %s: %zu runs -> %s\n", scene.name.c_str(), rows.size(), dir.c_str());
  return rows;
}

}  // namespace drape

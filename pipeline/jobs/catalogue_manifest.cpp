// Reading a catalogue manifest (load_catalogue): its own file, so that the reader builds
// and is fuzzed without the render stage (tests/fuzz).
#include <algorithm>

#include "pipeline/draw/data_map.h"
#include "pipeline/jobs/catalogue.h"
#include "pipeline/scene/toml_reader.h"
#include "render/scene/draw_list.h"

namespace drape {

namespace fs = std::filesystem;
using namespace toml_input;

namespace {

// the entry's name, which must be able to name files and be new among `taken` (it joins them)
std::string unique_name(TableReader& r, std::vector<std::string>& taken, const char* what) {
  const std::string name = r.string("name").value_or("");
  const bool ok = !name.empty() && std::all_of(name.begin(), name.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '.' || (c == '_');
  }) && name.find("__") == std::string::npos;
  if (!ok)
    r.fail("name", r.find("name"),
           std::string("expected the ") + what + "'s name: letters, digits, '-', '.', single '_' (it names files)");
  if (std::find(taken.begin(), taken.end(), name) != taken.end())
    r.fail("name", r.find("name"), std::string("the ") + what + " '" + name + "' is listed twice");
  taken.push_back(name);
  return name;
}

// a file the manifest names, resolved against its folder, that must exist
std::string resolved_file(TableReader& r, const fs::path& folder, const std::string& key, bool required) {
  const std::optional<std::string> f = r.string(key);
  if (!f) {
    if (required) r.fail(key, nullptr, "missing required key; expected a file, relative to the manifest");
    return "";
  }
  const fs::path p = (folder / *f).lexically_normal();
  if (!fs::is_regular_file(p)) r.fail(key, r.find(key), "no such file: " + p.string());
  return p.string();
}

}  // namespace

CatalogueManifest load_catalogue(const fs::path& path, const std::string& output_override) {
  const std::string file = path.string();
  const toml::table root = parse_toml_file(file, "catalogue manifest");
  CatalogueManifest m;
  m.path = path;
  const fs::path folder = path.parent_path();
  TableReader r(root, "", file);
  const std::string out = r.string("output").value_or((fs::path("output") / "catalogue" / path.stem()).string());
  m.output = output_override.empty() ? fs::path(out) : fs::path(output_override);
  m.width_px = static_cast<int>(r.integer("width_px", 1024, 16, 4096));
  m.height_px = static_cast<int>(r.integer("height_px", 1024, 16, 4096));
  std::vector<std::string> names;
  read_table_array(r, "garments", "garments", [&](TableReader& t, size_t) {
    CatalogueGarment g;
    g.name = unique_name(t, names, "garment");
    g.scene = resolved_file(t, folder, "scene", true);
    m.garments.push_back(g);
  });
  names.clear();
  read_table_array(r, "fabrics", "fabrics", [&](TableReader& t, size_t) {
    CatalogueFabric f;
    f.name = unique_name(t, names, "fabric");
    f.file = resolved_file(t, folder, "file", false);
    if (!f.file.empty()) load_fabric_file(f.file);  // its errors now, not in a job
    if (t.find("color_srgb") != nullptr) f.color_srgb = t.color("color_srgb", Vec3::Zero());
    f.texture = resolved_file(t, folder, "texture", false);
    f.texture_tile_m = t.number("texture_tile_m", 0.1, Range::positive, "m of pattern per repeat");
    m.fabrics.push_back(f);
  });
  names.clear();
  read_table_array(r, "sizes", "sizes", [&](TableReader& t, size_t k) {
    CatalogueSize s;
    s.name = unique_name(t, names, "size");
    s.key = "sizes[" + std::to_string(k) + "]";
    s.line = t.line();
    for (const auto& [key, slot] : {std::pair{"height_m", &s.height_m}, {"bust_m", &s.bust_m}, {"waist_m", &s.waist_m},
                                    {"hip_m", &s.hip_m}})
      if (t.find(key) != nullptr) *slot = t.number(key, std::nullopt, Range::positive, "m");
    m.sizes.push_back(s);
  });
  names.clear();
  const std::vector<std::string> cameras = render::camera_preset_names();
  const std::vector<std::string> maps = map_kind_names();
  read_table_array(r, "views", "views", [&](TableReader& t, size_t) {
    CatalogueView v;
    v.name = unique_name(t, names, "view");
    v.camera = t.string("camera").value_or("front");
    if (std::find(cameras.begin(), cameras.end(), v.camera) == cameras.end())
      t.fail("camera", t.find("camera"), "expected a camera preset from: " + join(cameras) + ", got '" + v.camera + "'");
    v.width_px = static_cast<int>(t.integer("width_px", 0, 16, 4096));  // absent: the manifest's
    v.height_px = static_cast<int>(t.integer("height_px", 0, 16, 4096));
    v.studio = t.boolean("studio", true);
    v.hide_body = t.boolean("hide_body", false);
    v.fit_garment = t.boolean("fit_garment", true);
    v.map = t.string("map").value_or("");
    if (!v.map.empty() && std::find(maps.begin(), maps.end(), v.map) == maps.end())
      t.fail("map", t.find("map"), "expected a map from: " + join(maps) + ", got '" + v.map + "'");
    v.map_max = t.number("map_max", 0.0, Range::non_negative, "% or mm; 0: the map's default");
    m.views.push_back(v);
  });
  r.finish();
  if (m.garments.empty()) throw SceneError(file, 0, "garments", "the manifest lists no [[garments]]");
  if (m.fabrics.empty()) throw SceneError(file, 0, "fabrics", "the manifest lists no [[fabrics]]");
  if (m.views.empty()) throw SceneError(file, 0, "views", "the manifest lists no [[views]]");
  if (m.sizes.empty()) m.sizes.push_back({"base", {}, {}, {}, {}, "", 0});
  return m;
}

}  // namespace drape

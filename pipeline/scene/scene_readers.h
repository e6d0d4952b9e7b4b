// The section readers of scene files that live in their own units (pattern_file.cpp:
// garments; fabric_file.cpp: fabrics), for scene.cpp. Private to drape_pipeline.
#pragma once

#include <filesystem>
#include <string>

#include "pipeline/scene/scene.h"
#include "pipeline/scene/toml_reader.h"

namespace drape::scene_input {

/// [garment] of the scene at scene_path and the pattern file it names, into s.garment.
void read_garment(toml_input::TableReader& r, SceneDesc& s, const std::string& scene_path);
/// A clockwise outline mirrored (x -> -x, the points' order kept) to run counter-clockwise,
/// for outer_side = "winding"; false (nothing done) when it runs counter-clockwise.
bool mirror_if_clockwise(Outline& outline);
/// A mirrored panel's flat placement turned over about the pattern's y axis (the
/// rotation's x and z columns negated) and its grain angle mirrored, so that the mirrored
/// outline lands where the written one would, outer side -z.
void turn_over(PanelDesc& panel);
/// Whether a pattern file's text is GarmentCode's JSON (its first character that is not
/// white space is '{'), not drape's TOML.
bool is_garmentcode_json(const std::string& text);
/// A GarmentCode pattern (its panels and stitches; pipeline/scene/garmentcode_file.cpp)
/// into g.panels and g.seams, curves flattened to g.flatten_tolerance_m. Throws
/// SceneError naming g.pattern_file, the line and the panel, edge or stitch.
void read_garmentcode(const std::string& text, GarmentDesc& g);
/// The `in_plane` key of [cloth] or [garment]: "links" (the default) or "membrane".
InPlane read_in_plane(toml_input::TableReader& r);
/// [assembly]: the garment's first stage.
void read_assembly(toml_input::TableReader& r, GarmentDesc& g);
/// A [fabric] table's measured properties; with a base (a preset) every quantity falls
/// back to the base's. Leaves the table open (the caller reads its own keys, then finishes).
Fabric read_fabric(toml_input::TableReader& r, const Fabric* base);
/// A fabric file: one [fabric] table; what it leaves out comes from base (none: the
/// file must give every required quantity).
/// Its optional [look] table (how the fabric reflects light) goes into `look` when given
/// (checked either way).
Fabric read_fabric_file(const std::filesystem::path& file, const Fabric* base = nullptr, FabricLook* look = nullptr);
/// The preset `name` (scenes/fabrics/<name>.toml beside the scene's folder), its [look]
/// into `look`; a missing one is an error at the scene's `preset` key.
Fabric load_preset(toml_input::TableReader& scene_reader, const std::string& name, const std::string& scene_path,
                   FabricLook* look = nullptr);
/// A [look] table (or the scene's cloth_* keys: prefix "cloth_") over `look`.
void read_look(toml_input::TableReader& r, FabricLook& look, const std::string& prefix = "");

}  // namespace drape::scene_input

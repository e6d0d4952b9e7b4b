#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>

#include "pipeline/cli/subcommand.h"
#include "pipeline/io/aama_import.h"
#include "pipeline/io/atomic_file.h"
#include "pipeline/scene/garmentcode_file.h"

namespace drape::cli {

namespace {

// --units: metres per file unit (0: the file's own Units: text)
Real units_in_metres(const std::string& u) {
  if (u.empty()) return 0;
  if (u == "mm") return 0.001;
  if (u == "cm") return 0.01;
  if (u == "m") return 1;
  return 0.0254;  // "in" (CLI11 checks the choices)
}

// A pattern file's pieces; a bad file is bad input (exit status 2)
AamaStyle read_style(const std::string& file, const std::string& units) {
  try {
    AamaStyle s = read_aama(file, units_in_metres(units));
    for (const std::string& w : s.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
    return s;
  } catch (const std::runtime_error& e) {
    throw std::invalid_argument(e.what());
  }
}

AamaOutline outline_of(const AamaPiece& p, const std::string& line) {
  try {
    return aama_outline(p, line == "sew" || (line == "auto" && !p.sew_m.empty()));
  } catch (const std::runtime_error& e) {
    throw std::invalid_argument(e.what());
  }
}


// `drape pattern list`: what a user needs to write the seams
void print_style(const AamaStyle& s, const std::string& line, const std::string& stated_units) {
  // every outline first: a bad piece fails before anything is printed
  std::vector<AamaOutline> outlines;
  for (const AamaPiece& p : s.pieces) outlines.push_back(outline_of(p, line));
  std::printf("%s: %s%s%s, units %s (%g m a unit), %zu piece%s\n", s.file.c_str(), s.version.empty() ? "AAMA" : s.version.c_str(),
              s.style_name.empty() ? "" : (", style '" + s.style_name + "'").c_str(),
              s.sample_size.empty() ? "" : (", sample size '" + s.sample_size + "'").c_str(),
              !stated_units.empty() ? (stated_units + " as stated" + (s.units.empty() ? "" : " (the file says " + s.units + ")")).c_str()
                                    : s.units.c_str(),
              s.unit_m, s.pieces.size(), s.pieces.size() == 1 ? "" : "s");
  for (std::size_t q = 0; q < s.pieces.size(); ++q) {
    const AamaPiece& p = s.pieces[q];
    const AamaOutline& o = outlines[q];
    std::printf("\npiece '%s'%s (block '%s', line %d): quantity %d%s%s\n", p.name.c_str(),
                p.size.empty() ? "" : (" size '" + p.size + "'").c_str(), p.block.c_str(), p.line, p.quantity,
                p.fabric.empty() ? "" : (", fabric '" + p.fabric + "'").c_str(), p.unfolded ? ", a half unfolded about its mirror line" : "");
    Outline cut;
    cut.points = p.cut_m;
    std::printf("  cut line: %zu points, area %.4f m^2, perimeter %.4f m\n", p.cut_m.size(), cut.signed_area_m2(), cut.perimeter_m());
    if (!p.sew_m.empty()) {
      Outline sew;
      sew.points = p.sew_m;
      std::printf("  sew line: %zu points, area %.4f m^2, perimeter %.4f m\n", p.sew_m.size(), sew.signed_area_m2(), sew.perimeter_m());
    }
    if (p.grain_m) {
      const Vec2 g = (*p.grain_m)[1] - (*p.grain_m)[0];
      Real deg = std::atan2(g.x(), g.y()) * 180 / 3.14159265358979323846;
      if (deg > 90) deg -= 180;
      if (deg <= -90) deg += 180;
      std::printf("  grain: %.2f degrees from the y axis\n", deg);
    } else {
      std::printf("  grain: none (layer 7); the panel's grain_deg applies\n");
    }
    std::printf("  edges of the %s line (turn points %s):\n", o.sew ? "sew" : "cut",
                o.corners_by_angle ? "by angle: the file has none on layer 2" : "from layer 2");
    const std::vector<Real> len = aama_edge_lengths(o);
    for (std::size_t k = 0; k < o.corners.size(); ++k) {
      const Vec2 a = o.points[size_t(o.corners[k])], b = o.points[size_t(o.corners[(k + 1) % o.corners.size()])];
      std::printf("    edge %zu: %.4f m, from (%.1f, %.1f) to (%.1f, %.1f) mm\n", k + 1, len[k], 1000 * a.x(), 1000 * a.y(),
                  1000 * b.x(), 1000 * b.y());
    }
    for (std::size_t k = 0; k < o.notches.size(); ++k) {
      // the edge it lies on and how far along
      const Index at = o.notches[k], m = static_cast<Index>(o.points.size());
      std::size_t edge = o.corners.size() - 1;
      for (std::size_t e = 0; e < o.corners.size(); ++e)
        if (o.corners[e] <= at) edge = e;
      Real along = 0;
      for (Index i = o.corners[edge]; i != at; i = (i + 1) % m) along += (o.points[size_t((i + 1) % m)] - o.points[size_t(i)]).norm();
      std::printf("    notch %zu: on edge %zu, %.4f m from its start, at (%.1f, %.1f) mm\n", k + 1, edge + 1, along,
                  1000 * o.points[size_t(at)].x(), 1000 * o.points[size_t(at)].y());
    }
  }
}

}  // namespace

std::vector<Subcommand> pattern_commands() {
  std::vector<Subcommand> c;
  c.push_back({"pattern",
               "Pattern files: `pattern convert SPEC.json -o pattern.toml` writes a GarmentCode specification as "
               "drape's own pattern file (the same panels, curves, placements and seams, to edit); `pattern list "
               "FILE.dxf` prints a DXF-AAMA / ASTM file's pieces and numbered edges; `pattern svg FILE.dxf --piece P "
               "-o P.svg` draws one",
               [](CLI::App& sub) {
                 struct Args {
                   std::string input, output;
                 };
                 auto a = std::make_shared<Args>();
                 sub.require_subcommand(1);
                 CLI::App* convert = sub.add_subcommand("convert", "GarmentCode *_specification.json -> drape pattern TOML");
                 convert->add_option("spec", a->input, "GarmentCode pattern, e.g. dress_specification.json")->required();
                 convert->add_option("-o,--output", a->output, "The pattern file to write (TOML)")->required();
                 struct AamaArgs {
                   std::string input, output, piece, size, line = "auto", units;
                 };
                 auto b = std::make_shared<AamaArgs>();
                 CLI::App* list = sub.add_subcommand(
                     "list", "DXF-AAMA / ASTM file: its pieces, sizes, units, numbered edges with their lengths, notches "
                             "and grain (what seams name)");
                 list->add_option("file", b->input, "DXF-AAMA or ASTM D6673 pattern file (.dxf)")->required();
                 CLI::App* svg = sub.add_subcommand("svg", "DXF-AAMA / ASTM file: one piece drawn with its edge numbers and notches");
                 svg->add_option("file", b->input, "DXF-AAMA or ASTM D6673 pattern file (.dxf)")->required();
                 svg->add_option("--piece", b->piece, "The piece's name (its 'Piece Name:' text)")->required();
                 svg->add_option("--size", b->size, "The size, for a graded piece");
                 svg->add_option("-o,--output", b->output, "The SVG file to write")->required();
                 for (CLI::App* c : {list, svg}) {
                   c->add_option("--line", b->line, "The outline whose edges are numbered: auto (the sew line when the piece has one), sew or cut")
                       ->check(CLI::IsMember({"auto", "sew", "cut"}));
                   c->add_option("--units", b->units, "The file's unit, over its Units: text: mm, cm, m or in")
                       ->check(CLI::IsMember({"mm", "cm", "m", "in"}));
                 }
                 return Runner([a, b, list, svg] {
                   if (list->parsed()) {
                     print_style(read_style(b->input, b->units), b->line, b->units);
                     return 0;
                   }
                   if (svg->parsed()) {
                     const AamaStyle s = read_style(b->input, b->units);
                     const AamaPiece* piece = nullptr;
                     std::string names;
                     for (const AamaPiece& p : s.pieces) {
                       names += (names.empty() ? "'" : ", '") + p.name + (p.size.empty() ? "" : " size " + p.size) + "'";
                       if (aama_lower(p.name) == aama_lower(b->piece) && (b->size.empty() || aama_lower(p.size) == aama_lower(b->size))) {
                         if (piece != nullptr && b->size.empty())
                           throw std::invalid_argument(b->input + ": piece '" + b->piece + "' is graded; give --size");
                         piece = &p;
                       }
                     }
                     if (piece == nullptr)
                       throw std::invalid_argument(b->input + ": no piece '" + b->piece + "'" +
                                                   (b->size.empty() ? "" : " of size '" + b->size + "'") + "; its pieces: " + names);
                     write_file_atomic(b->output, aama_piece_svg(*piece, outline_of(*piece, b->line)));
                     std::fprintf(stderr, "pattern %s: piece '%s' -> %s\n", b->input.c_str(), piece->name.c_str(), b->output.c_str());
                     return 0;
                   }
                   const SourcePattern pattern = read_garmentcode_file(a->input);
                   write_file_atomic(a->output, pattern_toml(pattern));
                   std::fprintf(stderr, "pattern %s: %zu panels, %zu seams -> %s\n", a->input.c_str(), pattern.panels.size(),
                                pattern.seams.size(), a->output.c_str());
                   return 0;
                 });
               }});
  return c;
}

}  // namespace drape::cli

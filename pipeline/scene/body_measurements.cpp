#include "pipeline/scene/body_measurements.h"

#include <yaml.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "pipeline/scene/scene_error.h"

namespace drape {

namespace {

// a loaded YAML document, freed on every path out
struct Document {
  yaml_parser_t parser;
  yaml_document_t doc;
  bool parser_ready = false, doc_ready = false;
  ~Document() {
    if (doc_ready) yaml_document_delete(&doc);
    if (parser_ready) yaml_parser_delete(&parser);
  }
};

int line_of(const yaml_node_t* n) { return static_cast<int>(n->start_mark.line) + 1; }

std::string scalar(const yaml_node_t* n) {
  return std::string(reinterpret_cast<const char*>(n->data.scalar.value), n->data.scalar.length);
}

}  // namespace

Real BodyMeasurements::at_cm(const std::string& key) const {
  const auto it = cm.find(key);
  if (it == cm.end())
    throw SceneError(file, 0, key, "missing measurement; expected `" + key + ": <centimetres>` under body:");
  return it->second.first;
}

BodyMeasurements read_body_measurements(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) throw SceneError(path, 0, "", "no such measurement file");
  std::ifstream in(path, std::ios::binary);
  std::ostringstream bytes;
  bytes << in.rdbuf();
  const std::string text = bytes.str();
  BodyMeasurements out;
  out.file = path;
  Document d;
  if (!yaml_parser_initialize(&d.parser)) throw SceneError(path, 0, "", "cannot set up the YAML parser");
  d.parser_ready = true;
  yaml_parser_set_input_string(&d.parser, reinterpret_cast<const unsigned char*>(text.data()), text.size());
  if (!yaml_parser_load(&d.parser, &d.doc))
    throw SceneError(path, static_cast<int>(d.parser.problem_mark.line) + 1, "",
                     std::string("not YAML: ") + (d.parser.problem ? d.parser.problem : "unreadable"));
  d.doc_ready = true;
  yaml_node_t* root = yaml_document_get_root_node(&d.doc);
  if (root == nullptr || root->type != YAML_MAPPING_NODE)
    throw SceneError(path, root ? line_of(root) : 0, "",
                     "expected a mapping of measurement names to centimetres (body: ...)");
  // GarmentCode's files: body: {name: cm, ...}; a plain mapping of names is taken as well
  yaml_node_t* table = root;
  for (yaml_node_pair_t* p = root->data.mapping.pairs.start; p < root->data.mapping.pairs.top; ++p) {
    yaml_node_t* k = yaml_document_get_node(&d.doc, p->key);
    yaml_node_t* v = yaml_document_get_node(&d.doc, p->value);
    if (k->type == YAML_SCALAR_NODE && scalar(k) == "body") {
      if (v->type != YAML_MAPPING_NODE)
        throw SceneError(path, line_of(v), "body", "expected a mapping of measurement names to centimetres");
      table = v;
    }
  }
  for (yaml_node_pair_t* p = table->data.mapping.pairs.start; p < table->data.mapping.pairs.top; ++p) {
    yaml_node_t* k = yaml_document_get_node(&d.doc, p->key);
    yaml_node_t* v = yaml_document_get_node(&d.doc, p->value);
    if (k->type != YAML_SCALAR_NODE) throw SceneError(path, line_of(k), "", "expected a measurement name");
    const std::string key = scalar(k);
    if (v->type != YAML_SCALAR_NODE)
      throw SceneError(path, line_of(v), key, "expected a number of centimetres, got a " +
                                                 std::string(v->type == YAML_MAPPING_NODE ? "mapping" : "list"));
    const std::string value = scalar(v);
    char* end = nullptr;
    errno = 0;
    const Real x = std::strtod(value.c_str(), &end);
    if (value.empty() || end != value.c_str() + value.size() || errno == ERANGE || !std::isfinite(x))
      throw SceneError(path, line_of(v), key, "expected a number of centimetres, got '" + value + "'");
    if (!out.cm.emplace(key, std::make_pair(x, line_of(k))).second)
      throw SceneError(path, line_of(k), key, "given twice");
  }
  if (out.cm.empty()) throw SceneError(path, line_of(table), "", "no measurements");
  return out;
}

Real waist_height_cm(const BodyMeasurements& m) {
  const Real h = m.at_cm("height") - m.at_cm("head_l") - m.at_cm("waist_line");
  if (!(h > 0))
    throw SceneError(m.file, m.cm.at("waist_line").second, "waist_line",
                     "height - head_l - waist_line is not a positive height (" + std::to_string(h) + " cm)");
  return h;
}

}  // namespace drape

// The cache key: the hash over every input a result depends on, and what changed.
#include <cstdio>
#include <fstream>

#include "pipeline/scene/scene.h"

namespace drape {

std::string fnv1a64_hex(const std::string& bytes) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 0x100000001b3ull;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

const std::string& build_id() {
  static const std::string id = [] {
    const std::string h = file_hash("/proc/self/exe");
    return h == "missing" ? std::string("unknown") : h;
  }();
  return id;
}

std::string file_hash(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return "missing";
  std::uint64_t h = 0xcbf29ce484222325ull;
  char buf[1 << 16];
  while (in) {
    in.read(buf, sizeof buf);
    const std::streamsize n = in.gcount();
    for (std::streamsize i = 0; i < n; ++i) {
      h ^= static_cast<unsigned char>(buf[i]);
      h *= 0x100000001b3ull;
    }
  }
  if (in.bad()) return "missing";
  char out[32];
  std::snprintf(out, sizeof out, "fnv1a64:%016llx", static_cast<unsigned long long>(h));
  return out;
}

void SceneDesc::rekey() {
  std::string key = "build " + build_id() + "\n";
  for (const SceneInput& i : inputs) key += i.role + " " + i.hash + "\n";
  files_hash = "fnv1a64:" + fnv1a64_hex(key);
  for (const auto& [flag, value] : overrides) key += flag + " " + value + "\n";
  hash = "fnv1a64:" + fnv1a64_hex(key);
}

void SceneDesc::add_override(const std::string& flag, const std::string& value) {
  overrides.emplace_back(flag, value);
  rekey();
}

nlohmann::json key_json(const SceneDesc& scene) {
  nlohmann::json inputs = nlohmann::json::array();
  for (const SceneInput& i : scene.inputs) inputs.push_back({{"role", i.role}, {"path", i.path}, {"hash", i.hash}});
  nlohmann::json overrides = nlohmann::json::object();
  for (const auto& [flag, value] : scene.overrides) overrides[flag] = value;
  return {{"hash", scene.hash},
          {"files_hash", scene.files_hash},
          {"build", build_id()},
          {"inputs", inputs},
          {"overrides", overrides}};
}

std::vector<std::string> key_changes(const SceneDesc& scene, const nlohmann::json& recorded) {
  std::vector<std::string> out;
  const nlohmann::json now = key_json(scene);
  if (!recorded.is_object() || !recorded.contains("inputs") || !recorded.contains("build")) {
    out.push_back("the result records no complete key (an older drape wrote it)");
    return out;
  }
  if (recorded.value("build", std::string()) != now["build"].get<std::string>()) out.push_back("drape was rebuilt");
  const nlohmann::json& before = recorded["inputs"];
  auto find = [](const nlohmann::json& list, const std::string& role, const std::string& path) -> const nlohmann::json* {
    if (!list.is_array()) return nullptr;
    for (const nlohmann::json& i : list)
      if (i.value("role", std::string()) == role && i.value("path", std::string()) == path) return &i;
    return nullptr;
  };
  for (const nlohmann::json& i : now["inputs"]) {
    const std::string role = i["role"], path = i["path"];
    const nlohmann::json* b = find(before, role, path);
    if (b == nullptr)
      out.push_back(role + " " + path + " is new");
    else if (b->value("hash", std::string()) != i["hash"].get<std::string>())
      out.push_back(role + " " + path + " changed");
  }
  if (before.is_array())
    for (const nlohmann::json& b : before)
      if (find(now["inputs"], b.value("role", std::string()), b.value("path", std::string())) == nullptr)
        out.push_back(b.value("role", std::string()) + " " + b.value("path", std::string()) + " is no longer used");
  const nlohmann::json was = recorded.value("overrides", nlohmann::json::object());
  for (const auto& [flag, value] : now["overrides"].items())
    if (!was.contains(flag) || was[flag] != value)
      out.push_back(flag + " " + value.get<std::string>() + " (was " +
                    (was.contains(flag) ? was[flag].get<std::string>() : std::string("not given")) + ")");
  for (const auto& [flag, value] : was.items())
    if (!now["overrides"].contains(flag)) out.push_back(flag + " no longer given (was " + value.get<std::string>() + ")");
  if (out.empty() && recorded.value("hash", std::string()) != scene.hash) out.push_back("the key changed");
  return out;
}

}  // namespace drape

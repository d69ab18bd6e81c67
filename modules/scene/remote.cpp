#include "scene/remote.h"

#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>

#include "core/error.h"
#include "core/file.h"

namespace nytr::scene {
namespace {

// The keys whose strings name files (formats/scene/SPEC.md): textures', lights' and caches' "file",
// objects' "geometry", and the photon maps (.nyp) of photon_map and of irrcache's photon estimator.
bool names_a_file(const std::string& key) { return key == "file" || key == "geometry" || key == "photons"; }

void collect_files(const nlohmann::json& j, const std::string& base_dir, std::vector<std::string>& out) {
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it) {
      if (names_a_file(it.key()) && it->is_string()) {
        std::string path = resolve_path(base_dir, it->get<std::string>());
        if (std::filesystem::is_regular_file(path) && std::find(out.begin(), out.end(), path) == out.end())
          out.push_back(path);
      } else {
        collect_files(*it, base_dir, out);
      }
    }
  } else if (j.is_array()) {
    for (const auto& v : j) collect_files(v, base_dir, out);
  }
}

void rewrite_files(nlohmann::json& j, const std::string& base_dir, const std::map<std::string, std::string>& to) {
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it) {
      if (names_a_file(it.key()) && it->is_string()) {
        auto f = to.find(resolve_path(base_dir, it->get<std::string>()));
        if (f != to.end()) *it = f->second;
      } else {
        rewrite_files(*it, base_dir, to);
      }
    }
  } else if (j.is_array()) {
    for (auto& v : j) rewrite_files(v, base_dir, to);
  }
}

// The file of blob `id` in the node's cache, written under a temporary name and renamed (another
// process of the node may fetch the same file at the same time).
std::string cached_file(polatsk::BlobStore& blobs, polatsk::BlobId id, const std::string& name,
                        const std::string& task) {
  const char* tmp = std::getenv("TMPDIR");
  std::filesystem::path dir = std::filesystem::path(tmp && *tmp ? tmp : "/tmp") / "polatsk-cache" / id.hex();
  std::filesystem::path target = dir / std::filesystem::path(name).filename();
  if (std::filesystem::exists(target)) return target.string();
  auto data = blobs.get(id);
  std::filesystem::create_directories(dir);
  std::filesystem::path part = target;
  part += ".part" + std::to_string(::getpid());
  {
    std::ofstream out(part, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data->data()), std::streamsize(data->size()));
    if (!out.flush()) throw RuntimeError(task + ": cannot write the cached file " + part.string());
  }
  std::filesystem::rename(part, target);
  blobs.erase(id);  // on disk now; the bytes are not needed twice
  return target.string();
}

}  // namespace

std::vector<std::string> scene_files(const nlohmann::json& document, const std::string& base_dir) {
  std::vector<std::string> out;
  collect_files(document, base_dir, out);
  return out;
}

std::string remote_scene_blob(const SceneDesc& desc, polatsk::BlobStore& blobs, const nlohmann::json& extra) {
  nlohmann::json files = nlohmann::json::object();
  for (const auto& path : scene_files(desc.document, desc.base_dir))
    files[path] = blobs.put(read_file_bytes(path)).hex();
  // The material trees as the tool left them (nytr-effect and nytr-render replace a tree that ends
  // in effect nodes by its physical part before building the world): the node builds the same.
  nlohmann::json material_trees = nlohmann::json::object();
  for (const auto& [name, m] : desc.materials) material_trees[name] = m.tree;
  nlohmann::json j = {{"kind", "nytr.remote_scene"},
                      {"document", desc.document},
                      {"file", desc.file},
                      {"base_dir", desc.base_dir},
                      {"files", files},
                      {"material_trees", material_trees},
                      {"extra", extra.is_null() ? nlohmann::json::object() : extra}};
  return j.dump();
}

RemoteScene rebuild_remote_scene(polatsk::BlobStore& blobs, const polatsk::BlobStore::Bytes& bytes,
                                 const std::string& task, bool tool_trees) {
  nlohmann::json j = nlohmann::json::parse(bytes.begin(), bytes.end(), nullptr, false);
  if (j.is_discarded() || !j.is_object() || j.value("kind", "") != "nytr.remote_scene" || !j.contains("document") ||
      !j["files"].is_object() || !j["file"].is_string() || !j["base_dir"].is_string())
    throw RuntimeError(task + ": the scene blob is not a remote scene");
  std::map<std::string, std::string> to;
  for (auto it = j["files"].begin(); it != j["files"].end(); ++it) {
    if (!it->is_string()) throw RuntimeError(task + ": the scene blob names a file by a non-hash");
    to[it.key()] = cached_file(blobs, polatsk::BlobId::from_hex(it->get<std::string>()), it.key(), task);
  }
  const std::string base_dir = j["base_dir"].get<std::string>();
  nlohmann::json document = j["document"];
  rewrite_files(document, base_dir, to);
  RemoteScene r{parse_scene(std::move(document), j["file"].get<std::string>(), base_dir), j["extra"]};
  if (tool_trees && j.contains("material_trees")) {
    nlohmann::json trees = j["material_trees"];
    rewrite_files(trees, base_dir, to);
    for (auto& [name, m] : r.desc.materials)
      if (trees.contains(name)) m.tree = trees[name];
  }
  return r;
}

}  // namespace nytr::scene

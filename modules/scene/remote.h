// scene/remote.h — a scene as a polatsk blob, so that a cluster node can rebuild the world a tool
// built (DESIGN.md §6, polatsk/README.md). The blob is a JSON document: the final scene document (the
// tool's own overrides applied), its file and folder, the content hash of every file the scene reads
// (each file put as a blob of its own, fetched once per node and cached on its disk by content), and
// the tool's own job settings (`extra`). Identical scenes give identical blobs, so a node rebuilds a
// world once for every task of every batch that names it.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "polatsk/blob.h"
#include "scene/scene.h"

namespace nytr::scene {

// The blob's bytes (put them with blobs.put); the scene's files are put into `blobs` here.
std::string remote_scene_blob(const SceneDesc& desc, polatsk::BlobStore& blobs, const nlohmann::json& extra = {});

struct RemoteScene {
  SceneDesc desc;        // parsed as the tool parsed it; build the world from it as the tool did
  nlohmann::json extra;  // as given to remote_scene_blob
};
// On a cluster node: fetches the files into the node's cache ($TMPDIR/polatsk-cache/<hash>/), points
// the document at them and parses it. `task` names the task in errors (RuntimeError for a blob that
// is not a remote scene). With `tool_trees`, each material gets the tree the tool's description held
// (nytr-render's physical part of an effect material); without, the tree the document gives (for a
// node that loads the scene through the same steps as the tool, as nytr-effect's do).
RemoteScene rebuild_remote_scene(polatsk::BlobStore& blobs, const polatsk::BlobStore::Bytes& bytes,
                                 const std::string& task, bool tool_trees = true);

// Every "file", "geometry" and "photons" string of a scene document that names an existing regular file,
// resolved against base_dir, in the document's order (its keys sorted) without repeats.
std::vector<std::string> scene_files(const nlohmann::json& document, const std::string& base_dir);

}  // namespace nytr::scene

#include "scene/remote.h"

#include <gtest/gtest.h>
#include <stdlib.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "core/file.h"

using namespace nytr;
namespace fs = std::filesystem;

namespace {

// A scratch folder holding a scene whose object and texture are files beside it.
struct Folder {
  fs::path dir;
  Folder() {
    std::string templ = (fs::temp_directory_path() / "nytr-remote-XXXXXX").string();
    dir = mkdtemp(templ.data());
    std::ofstream(dir / "box.nyg") << "geometry bytes";
    std::ofstream(dir / "wood.png") << "texture bytes";
    std::ofstream(dir / "maps.nyp") << "photon bytes";
  }
  ~Folder() { fs::remove_all(dir); }
};

nlohmann::json document() {
  return nlohmann::json::parse(R"({
    "camera": {"position": [0, 1, 5], "look_at": [0, 1, 0], "fov": 45},
    "film": {"width": 8, "height": 4},
    "integrator": {"type": "photon_map", "photons": "maps.nyp"},
    "objects": [{"geometry": "box.nyg", "material": "m"}, {"geometry": "box.nyg"}, {"geometry": "absent.nyg"}],
    "materials": {"m": {"nodes": {"t": {"type": "image_texture", "file": "wood.png"},
                                  "d": {"type": "lambert", "color": "t"}}, "output": "d"}}
  })");
}

}  // namespace

TEST(RemoteScene, ListsEveryFileOnceAndOnlyThoseThatExist) {
  Folder f;
  auto files = scene::scene_files(document(), f.dir.string());
  ASSERT_EQ(files.size(), 3u);
  EXPECT_EQ(fs::path(files[0]).filename(), "maps.nyp");  // "integrator" sorts first
  EXPECT_EQ(fs::path(files[1]).filename(), "wood.png");  // then "materials", then "objects"
  EXPECT_EQ(fs::path(files[2]).filename(), "box.nyg");
}

TEST(RemoteScene, ANodeRebuildsTheSceneFromCachedCopiesOfItsFiles) {
  Folder f, cache;
  ::setenv("TMPDIR", cache.dir.c_str(), 1);
  scene::SceneDesc desc = scene::parse_scene(document(), (f.dir / "scene.json").string(), f.dir.string());
  polatsk::BlobStore tool;
  std::string blob = scene::remote_scene_blob(desc, tool, {{"spp", 7}});
  EXPECT_EQ(blob, scene::remote_scene_blob(desc, tool, {{"spp", 7}}));  // the same scene, the same blob

  // The node has only what it fetched: here the tool's blobs copied over.
  polatsk::BlobStore node;
  for (const auto& path : scene::scene_files(desc.document, desc.base_dir)) node.put(read_file_bytes(path));
  fs::remove_all(f.dir);  // the node does not see the tool's folder
  scene::RemoteScene r =
      scene::rebuild_remote_scene(node, polatsk::BlobStore::Bytes(blob.begin(), blob.end()), "test.task");
  EXPECT_EQ(r.extra["spp"], 7);
  auto text_of = [](const std::string& path) {
    std::ifstream in(path);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  ASSERT_EQ(r.desc.objects.size(), 3u);
  const std::string geometry = r.desc.objects[0].geometry;
  EXPECT_EQ(geometry, r.desc.objects[1].geometry);
  EXPECT_EQ(fs::path(geometry).parent_path().parent_path().parent_path(), cache.dir);
  EXPECT_EQ(text_of(geometry), "geometry bytes");
  EXPECT_EQ(fs::path(r.desc.objects[2].geometry).filename(), "absent.nyg");  // left for the world's own error
  EXPECT_EQ(r.desc.film.width, 8);
  // The document names the cached copies, the integrator's photon maps too (photon_map opens them).
  EXPECT_EQ(r.desc.document["objects"][0]["geometry"], geometry);
  EXPECT_EQ(fs::path(r.desc.document["materials"]["m"]["nodes"]["t"]["file"].get<std::string>())
                .parent_path()
                .parent_path()
                .parent_path(),
            cache.dir);
  const std::string photons = r.desc.document["integrator"]["photons"].get<std::string>();
  EXPECT_EQ(fs::path(photons).parent_path().parent_path().parent_path(), cache.dir);
  EXPECT_EQ(text_of(photons), "photon bytes");
  ::unsetenv("TMPDIR");
}

TEST(RemoteScene, RefusesABlobThatIsNotARemoteScene) {
  polatsk::BlobStore node;
  for (std::string bad :
       {"", "not json", "[]", R"({"kind": "other", "document": {}})",
        R"({"kind": "nytr.remote_scene", "document": {}, "files": {"a": 1}, "file": "s", "base_dir": "/"})"}) {
    polatsk::BlobStore::Bytes bytes(bad.begin(), bad.end());
    try {
      scene::rebuild_remote_scene(node, bytes, "test.task");
      ADD_FAILURE() << "accepted: " << bad;
    } catch (const RuntimeError& e) {
      EXPECT_NE(std::string(e.what()).find("test.task"), std::string::npos) << e.what();
    }
  }
}

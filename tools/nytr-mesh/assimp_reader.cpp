// PLY (ASCII and binary) and glTF 2.0 (.gltf, .glb) through assimp.
#include <assimp/GltfMaterial.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <assimp/Importer.hpp>
#include <charconv>
#include <cstring>
#include <filesystem>
#include <glm/gtc/type_ptr.hpp>
#include <map>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/file.h"
#include "core/json.h"
#include "import.h"

namespace fs = std::filesystem;

namespace nytr::mesh {
namespace {

// Refuse a file that is not what its extension says before assimp sees it (assimp would otherwise
// try its other importers on it and might accept garbage as some other format), and anything that
// assimp would crash, assert, hang or allocate without bound on (ply_check.cpp, gltf_check.cpp).
void check_input(const std::string& path, const std::string& format, const MeshOptions& options,
                 std::vector<std::string>& inputs) {
  std::vector<uint8_t> b = read_file_bytes(path);
  auto starts = [&](const char* s) {
    return b.size() >= std::strlen(s) && std::memcmp(b.data(), s, std::strlen(s)) == 0;
  };
  if (format == "ply") {
    if (!(starts("ply\n") || starts("ply\r\n")))
      throw InputError(path, "byte 0", "not a PLY file (no 'ply' line at the start)");
    check_ply(path, b);
  } else {
    check_gltf(path, b, format == "glb", options, inputs);
  }
}

double tidy(float f) {
  // The shortest decimal that reads back as this float: 0.8f prints as 0.8, not 0.800000011920929.
  char buf[32];
  auto r = std::to_chars(buf, buf + sizeof buf, f);
  double d = 0;
  std::from_chars(buf, r.ptr, d);
  return d;
}
Rgb tidy(const aiColor3D& c) { return {tidy(c.r), tidy(c.g), tidy(c.b)}; }

class AssimpReader {
 public:
  AssimpReader(const std::string& path, const std::string& output_path, const MeshOptions& options)
      : path_(path), format_(file_extension(path)), output_(fs::absolute(output_path)), options_(options) {}

  Imported read() {
    check_input(path_, format_, options_, out_.inputs);
    Assimp::Importer importer;
    importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE, aiPrimitiveType_POINT | aiPrimitiveType_LINE);
    // No aiProcess_GenNormals / GenSmoothNormals: normals the file lacks are made with crease angles later.
    scene_ = importer.ReadFile(path_, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_SortByPType |
                                          aiProcess_ValidateDataStructure);
    if (!scene_) throw InputError(path_, "", std::string("cannot import: ") + importer.GetErrorString());
    if (scene_->mFlags & AI_SCENE_FLAGS_INCOMPLETE)
      throw InputError(path_, "", "cannot import: the scene is incomplete");
    if (scene_->mRootNode) visit(scene_->mRootNode, aiMatrix4x4());
    return std::move(out_);
  }

 private:
  void visit(const aiNode* node, const aiMatrix4x4& parent) {
    const aiMatrix4x4 m = parent * node->mTransformation;
    for (unsigned i = 0; i < node->mNumMeshes; ++i) add_mesh(scene_->mMeshes[node->mMeshes[i]], m, node->mName.C_Str());
    for (unsigned i = 0; i < node->mNumChildren; ++i) visit(node->mChildren[i], m);
  }

  std::string object_name(const aiMesh* mesh, const std::string& node_name) const {
    if (format_ == "ply") return file_stem(path_);
    if (!node_name.empty()) return node_name;
    if (mesh->mName.length) return mesh->mName.C_Str();
    return file_stem(path_);
  }

  void add_mesh(const aiMesh* mesh, const aiMatrix4x4& m, const std::string& node_name) {
    const std::string name = object_name(mesh, node_name);
    auto [slot, added] = objects_.emplace(name, uint32_t(out_.object_names.size()));
    if (added) out_.object_names.push_back(name);
    const uint32_t object = slot->second, material = material_slot(mesh->mMaterialIndex);
    const glm::mat4 xf = glm::transpose(glm::make_mat4(&m.a1));  // aiMatrix4x4 is row-major
    const glm::mat3 normal_xf = glm::transpose(glm::inverse(glm::mat3(xf)));
    const bool mirrored = glm::determinant(glm::mat3(xf)) < 0;
    const std::string where = "mesh '" + std::string(mesh->mName.C_Str()) + "' (object '" + name + "')";

    const uint32_t pbase = uint32_t(out_.positions.size()), uvbase = uint32_t(out_.uvs.size()),
                   nbase = uint32_t(out_.normals.size());
    const bool has_uv = mesh->HasTextureCoords(0), has_n = mesh->HasNormals();
    std::vector<bool> zero_normal(has_n ? mesh->mNumVertices : 0, false);
    for (unsigned i = 0; i < mesh->mNumVertices; ++i) {
      const aiVector3D& v = mesh->mVertices[i];
      Vec3 p = Vec3(xf * glm::vec4(v.x, v.y, v.z, 1.f));
      if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z) || !is_finite(p))
        throw InputError(path_, where + ", vertex " + std::to_string(i),
                         std::string(std::isnan(v.x + v.y + v.z) ? "NaN" : "infinite") + " coordinate");
      out_.positions.push_back(p);
      if (has_uv) {
        const aiVector3D& t = mesh->mTextureCoords[0][i];
        if (!std::isfinite(t.x) || !std::isfinite(t.y))
          throw InputError(path_, where + ", vertex " + std::to_string(i), "non-finite texture coordinate");
        out_.uvs.push_back(Vec2(t.x, t.y));
      }
      if (has_n) {
        const aiVector3D& nn = mesh->mNormals[i];
        Vec3 n = normal_xf * Vec3(nn.x, nn.y, nn.z);
        if (!is_finite(n)) throw InputError(path_, where + ", vertex " + std::to_string(i), "non-finite normal");
        // A zero normal says nothing: the corner gets a computed one.
        const bool usable = normalize_direction(n);
        zero_normal[i] = !usable;
        out_.normals.push_back(usable ? n : Vec3(0.f, 0.f, 1.f));
      }
    }
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices != 3) continue;
      unsigned idx[3] = {face.mIndices[0], face.mIndices[1], face.mIndices[2]};
      if (mirrored) std::swap(idx[1], idx[2]);  // glTF 2.0 §3.7.4: a negative determinant flips the winding
      for (unsigned k : idx) {
        if (k >= mesh->mNumVertices)
          throw InputError(path_, where + ", face " + std::to_string(f),
                           "vertex index " + std::to_string(k) + " out of range");
        Imported::Corner c;
        c.p = pbase + k;
        c.uv = has_uv ? int32_t(uvbase + k) : -1;
        c.n = has_n && !zero_normal[k] ? int32_t(nbase + k) : -1;
        out_.corners.push_back(c);
      }
      out_.tri_object.push_back(object);
      out_.tri_material.push_back(material);
    }
  }

  uint32_t material_slot(unsigned index) {
    auto it = materials_.find(index);
    if (it != materials_.end()) return it->second;
    uint32_t slot = uint32_t(out_.materials.size());
    materials_.emplace(index, slot);
    out_.materials.push_back(convert_material(index));
    return slot;
  }

  geometry::MaterialRecord convert_material(unsigned index) {
    if (format_ == "ply" || index >= scene_->mNumMaterials) return {"default", default_shade_tree()};
    const aiMaterial* mat = scene_->mMaterials[index];
    aiString ai_name;
    mat->Get(AI_MATKEY_NAME, ai_name);
    std::string name = ai_name.C_Str();
    if (name == AI_DEFAULT_MATERIAL_NAME) return {"default", default_shade_tree()};
    if (name.empty()) name = "material" + std::to_string(index);
    PbrMaterial pbr;
    aiColor4D base;
    if (mat->Get(AI_MATKEY_BASE_COLOR, base) == AI_SUCCESS || mat->Get(AI_MATKEY_COLOR_DIFFUSE, base) == AI_SUCCESS)
      pbr.base_color = tidy(aiColor3D(base.r, base.g, base.b));
    float f;
    if (mat->Get(AI_MATKEY_METALLIC_FACTOR, f) == AI_SUCCESS) pbr.metallic = tidy(f);
    if (mat->Get(AI_MATKEY_ROUGHNESS_FACTOR, f) == AI_SUCCESS) pbr.roughness = tidy(f);
    aiColor3D emissive;
    if (mat->Get(AI_MATKEY_COLOR_EMISSIVE, emissive) == AI_SUCCESS) pbr.emissive = tidy(emissive);
    if (mat->Get(AI_MATKEY_EMISSIVE_INTENSITY, f) == AI_SUCCESS) pbr.emissive_strength = tidy(f);
    aiString tex;
    if (mat->GetTexture(aiTextureType_BASE_COLOR, 0, &tex) == AI_SUCCESS ||
        mat->GetTexture(aiTextureType_DIFFUSE, 0, &tex) == AI_SUCCESS)
      pbr.base_color_texture = texture_file(tex.C_Str(), name);
    // glTF's metallicRoughnessTexture (assimp 5.2 also files it under METALNESS).
    if (mat->GetTexture(AI_MATKEY_GLTF_PBRMETALLICROUGHNESS_METALLICROUGHNESS_TEXTURE, &tex) == AI_SUCCESS ||
        mat->GetTexture(aiTextureType_METALNESS, 0, &tex) == AI_SUCCESS)
      pbr.metallic_roughness_texture = texture_file(tex.C_Str(), name);
    if (mat->GetTexture(aiTextureType_NORMALS, 0, &tex) == AI_SUCCESS)
      pbr.normal_texture = texture_file(tex.C_Str(), name);
    return {name, gltf_shade_tree(pbr)};
  }

  // An absolute path for a texture reference: an existing file next to the input, or an embedded
  // image extracted to <output stem>.tex<N>.<ext>.
  std::string texture_file(const std::string& ref, const std::string& material) {
    const aiTexture* t = scene_->GetEmbeddedTexture(ref.c_str());
    if (!t) {
      check_name(ref, path_, "material '" + material + "'", "texture file name");
      const std::string p =
          resolve_reference(path_, ref, options_.allow_outside_files, path_, "material '" + material + "'", "texture");
      if (!fs::is_regular_file(p))
        throw InputError(path_, "material '" + material + "'", "texture '" + p + "' not found");
      out_.inputs.push_back(p);
      return p;
    }
    unsigned n = 0;
    while (n < scene_->mNumTextures && scene_->mTextures[n] != t) ++n;
    if (auto it = extracted_.find(n); it != extracted_.end()) return it->second;
    if (t->mHeight != 0)
      throw InputError(path_, "material '" + material + "'", "uncompressed embedded textures are not supported");
    std::string ext = t->achFormatHint;
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    if (ext.empty() || ext.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789") != std::string::npos) ext = "bin";
    if (ext == "jpeg") ext = "jpg";
    fs::path file = output_.parent_path() / (output_.stem().string() + ".tex" + std::to_string(n) + "." + ext);
    // The path goes into the shade tree (JSON text), which holds UTF-8 only.
    if (!name_problem(file.string()).empty())
      throw UsageError("output '" + output_.string() +
                       "': the name of a texture extracted beside it must be printable UTF-8; choose another name");
    const uint8_t* bytes = reinterpret_cast<const uint8_t*>(t->pcData);
    out_.textures.push_back({file.lexically_normal().string(), std::vector<uint8_t>(bytes, bytes + t->mWidth)});
    extracted_.emplace(n, out_.textures.back().path);
    return out_.textures.back().path;
  }

  std::string path_, format_;
  fs::path output_;
  const MeshOptions& options_;
  const aiScene* scene_ = nullptr;
  Imported out_;
  std::map<std::string, uint32_t> objects_;
  std::map<unsigned, uint32_t> materials_;
  std::map<unsigned, std::string> extracted_;
};

}  // namespace

Imported read_assimp(const std::string& path, const std::string& output_path, const MeshOptions& options) {
  return AssimpReader(path, output_path, options).read();
}

}  // namespace nytr::mesh

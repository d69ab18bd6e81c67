// nytr-mesh as a library: OBJ+MTL, PLY and glTF 2.0 in, a .nyg geometry file out
// (DESIGN.md §3). The tool's main() only parses the command line and calls run_mesh() (mesh_tool.h);
// tests and polatsk tasks call these functions in-process.
//
// Import: triangulates; keeps object names (OBJ `o`/`g`, glTF node or mesh names, the PLY file's
// stem), material names, uvs and the file's own normals; applies glTF node transforms; computes
// normals where the file has none, smooth across edges flatter than the crease angle and split
// along sharper ones. Materials become shade trees (docs/CONVENTIONS.md; mappings below).
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "core/progress.h"
#include "geometry/nyg.h"

namespace nytr::mesh {

struct MeshOptions {
  // Edges whose faces meet at more than this angle (degrees, between the face normals) stay
  // hard: 0 = flat shading, 180 = smooth everywhere. Only used where the file has no normals.
  double crease_angle_deg = 30.0;
  // Reads material libraries, textures and buffers that the model names outside its own folder
  // (`../x.mtl`, absolute paths, symbolic links pointing out). Off: such a model is refused.
  bool allow_outside_files = false;
};

// A texture held inside the input (a .glb's embedded image), to be written next to the output.
struct TextureFile {
  std::string path;  // absolute: <output dir>/<output stem>.tex<N>.<ext>
  std::vector<uint8_t> bytes;
};

struct ImportResult {
  geometry::MeshData mesh;
  std::vector<TextureFile> textures;  // the shade trees already name these paths
  std::vector<std::string> inputs;    // every file read or referenced, the input first (absolute)
};

// Reads `input` (format from its extension: obj, ply, gltf, glb). `output_path` only names
// extracted textures. Throws InputError naming the file and place (line for OBJ/MTL) for bad input.
ImportResult import_mesh(const std::string& input, const std::string& output_path, const MeshOptions& options,
                         const ProgressFn& progress = {});

// Throws UsageError unless `output` ends in .nyg and is none of `inputs` (compared as files: a hard
// link or a symbolic link to an input is that input): core's check_output_extension and
// check_output_not_input.
void check_output(const std::string& output, const std::vector<std::string>& inputs);

// import_mesh + write: extracted textures first, then the .nyg (both through AtomicOutput). On
// failure nothing is left under the output names. The output is checked (check_output) against
// the input before the work and against every file the import read after it.
void build_geometry(const std::string& input, const std::string& output, const MeshOptions& options,
                    const ProgressFn& progress = {});

// --- Material mappings (exposed for tests). Colours as written in the file. ---

using Rgb = std::array<double, 3>;

// One `newmtl` block of an MTL file.
struct MtlMaterial {
  std::string name;
  std::optional<Rgb> kd, ks, ke, tf;
  std::optional<double> ns, ni, d;  // d from `d`, or 1 - `Tr`
  std::optional<int> illum;
  std::string map_kd;          // absolute path; empty if none
  std::string map_ks;          // specular colour texture
  std::string bump;            // map_Bump / bump: a height map
  double bump_multiplier = 1;  // its -bm option
  std::string norm;            // norm: a tangent-space normal map
  std::string file;            // the MTL file, and the lines, for error messages
  int line = 0, map_kd_line = 0, map_ks_line = 0, bump_line = 0, norm_line = 0;
};

// Parses an MTL file; throws InputError(path, "line N", ...) on malformed statements, names that
// are not printable UTF-8, numbers a float cannot hold and Kd/Ks/Tf components above 1. Texture
// names are resolved against the MTL's folder and must stay inside the folder of `model` (the OBJ
// that names the library; empty: the MTL itself) unless options.allow_outside_files.
std::vector<MtlMaterial> parse_mtl(const std::string& path, const MeshOptions& options = {},
                                   const std::string& model = "");

// MTL -> shade tree:
//   illum 3/5/8                       -> mirror {color Ks, or 1 when Ks is black or absent}
//   illum 4/6/7/9, or Ni given, d < 1 -> dielectric {ior Ni (default 1.5), color Tf or 1}
//   Ks and Ns nonzero, illum not 0/1  -> phong {diffuse Kd, specular Ks, exponent Ns}
//   otherwise                         -> lambert {color Kd}     (Kd absent: 0.8)
//   map_Kd                            -> image_texture {file, colorspace auto} feeding color/diffuse
//   map_Ks                            -> image_texture {file, colorspace auto} x Ks feeding specular
//                                        (phong; Ks defaults to 1 and Ns to 32 when only map_Ks is given)
//   norm                              -> normal_map {color image_texture {file, colorspace linear}}
//                                        over the BSDF
//   map_Bump / bump (-bm b)           -> bump {height: the map's red channel, strength 0.01 b}
//                                        over the BSDF (heights in [0, 1] of the file times 1% of a
//                                        scene unit per unit of -bm; norm wins when both are given)
//   Ke nonzero                        -> emission {color Ke, strength 1}, add-ed to the BSDF
//                                        when that reflects anything, alone otherwise
std::string mtl_shade_tree(const MtlMaterial& m);

// The parts of a glTF 2.0 metallic-roughness material the mapping uses.
struct PbrMaterial {
  Rgb base_color{1, 1, 1};
  double metallic = 1, roughness = 1;  // glTF defaults
  Rgb emissive{0, 0, 0};
  double emissive_strength = 1;            // KHR_materials_emissive_strength
  std::string base_color_texture;          // absolute path; empty if none
  std::string metallic_roughness_texture;  // G = roughness, B = metallic (glTF), linear
  std::string normal_texture;              // tangent-space normals, linear
  double normal_scale = 1;
};

// glTF metallic-roughness -> shade tree (the glTF 2.0 appendix B BRDF, as nodes):
//   base     = baseColorFactor (x baseColorTexture, sRGB)
//   rough    = roughnessFactor (x metallicRoughnessTexture.g), metal = metallicFactor (x .b)
//   metal part      = rough_conductor {preset perfect, color base, roughness rough}
//                     (F0 = base, without the grazing whitening of Schlick's F)
//   dielectric part = add(lambert {color 0.96 base},
//                         rough_conductor {custom eta 1.5, k 0, roughness rough}): the exact Fresnel
//                     reflectance of an IOR-1.5 coat over the diffuse base (energy not exchanged
//                     between the two: up to the coat's reflectance too bright at grazing angles)
//   bsdf = mix(dielectric part, metal part, factor metal); a constant metal of 0 or 1 keeps one part
//   normalTexture   -> normal_map {color the texture (linear), strength normal scale} over the BSDF
//   emissive nonzero -> emission {color emissive, strength} add-ed to the BSDF
std::string gltf_shade_tree(const PbrMaterial& m);

// Lambert 0.8, for triangles without a material; named "default".
std::string default_shade_tree();

}  // namespace nytr::mesh

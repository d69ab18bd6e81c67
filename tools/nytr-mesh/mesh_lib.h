// nytr-mesh as a library: OBJ+MTL, PLY and glTF 2.0 in, a .nyg geometry file out
// (DESIGN.md §3). The tool's main() only parses the command line and calls build_geometry();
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
};

// A texture held inside the input (a .glb's embedded image), to be written next to the output.
struct TextureFile {
  std::string path;  // absolute: <output dir>/<output stem>.tex<N>.<ext>
  std::vector<uint8_t> bytes;
};

struct ImportResult {
  geometry::MeshData mesh;
  std::vector<TextureFile> textures;  // the shade trees already name these paths
};

// Reads `input` (format from its extension: obj, ply, gltf, glb). `output_path` only names
// extracted textures. Throws InputError naming the file and place (line for OBJ/MTL) for bad input.
ImportResult import_mesh(const std::string& input, const std::string& output_path, const MeshOptions& options,
                         const ProgressFn& progress = {});

// import_mesh + write: extracted textures first, then the .nyg (both through AtomicOutput). On
// failure nothing is left under the output names.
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
  std::string map_kd;  // absolute path; empty if none
  std::string file;    // the MTL file, and the lines, for error messages
  int line = 0, map_kd_line = 0;
};

// Parses an MTL file; throws InputError(path, "line N", ...) on malformed statements.
std::vector<MtlMaterial> parse_mtl(const std::string& path);

// MTL -> shade tree:
//   illum 3/5/8                       -> mirror {color Ks, or 1 when Ks is black or absent}
//   illum 4/6/7/9, or Ni given, d < 1 -> dielectric {ior Ni (default 1.5), color Tf or 1}
//   Ks and Ns nonzero, illum not 0/1  -> phong {diffuse Kd, specular Ks, exponent Ns}
//   otherwise                         -> lambert {color Kd}     (Kd absent: 0.8)
//   map_Kd                            -> image_texture {file, colorspace auto} feeding color/diffuse
//   Ke nonzero                        -> emission {color Ke, strength 1}, add-ed to the BSDF
//                                        when that reflects anything, alone otherwise
std::string mtl_shade_tree(const MtlMaterial& m);

// The parts of a glTF 2.0 metallic-roughness material the mapping uses.
struct PbrMaterial {
  Rgb base_color{1, 1, 1};
  double metallic = 1, roughness = 1;  // glTF defaults
  Rgb emissive{0, 0, 0};
  double emissive_strength = 1;   // KHR_materials_emissive_strength
  std::string base_color_texture;  // absolute path; empty if none
};

// glTF -> nearest shade tree, with alpha = roughness^2 and exponent = 2/alpha^2 - 2 in [1, 10^4]:
//   metallic >= 0.5: roughness < 0.1 -> mirror {color base}; else phong {diffuse 0, specular base}
//   dielectric:      roughness >= 0.5 -> lambert {color base};
//                    else phong {diffuse 0.96 base, specular 0.04}
//   emissive nonzero -> emission {color emissive, strength} add-ed to the BSDF
//   base colour texture -> image_texture {file, colorspace srgb} in place of the base colour
std::string gltf_shade_tree(const PbrMaterial& m);

// Lambert 0.8, for triangles without a material; named "default".
std::string default_shade_tree();

}  // namespace nytr::mesh

// The image_texture texture node: its manual and compile step (its evaluation: nodes/image_texture.h).
#include "pbs/nodes/image_texture.h"

#include <string>
#include <vector>

#include "pbs/graph.h"
#include "pbs/nodes/nodes.h"

namespace nytr::pbs {

namespace {

TexSlot compile_image_texture(TextureCompiler& c, const Node& t) {
  TexOp op;
  op.kind = TexOpKind::image;
  op.data = c.files().open(t.inputs.at("file").value.get<std::string>(),
                           t.inputs.at("colorspace").value.get<std::string>(), c.graph().file, c.where(t) + "/file");
  op.mode = uint8_t(c.choice(t, "wrap", {"periodic", "clamp", "black", "mirror"}));
  op.mode2 = uint8_t(c.choice(t, "interpolation", {"smartcubic", "cubic", "linear", "closest"}));
  op.in[0] = c.slot(t, "scale");
  const Input& uv = t.inputs.at("uv");
  op.in[1] = uv.connected || !uv.value.is_null() ? c.slot(t, "uv") : c.implicit(TexOpKind::uv, t);
  return c.push(op, t);
}

}  // namespace

NodeSpec image_texture_node() {
  using K = NodeKind;
  using S = SocketType;
  return {"image_texture",
          K::texture,
          S::color,
          "An image looked up through OpenImageIO's TextureSystem: mip-mapped (plain images get their mip "
          "levels built in memory, .tx files from maketx are used as they are) and filtered over the ray's "
          "footprint. uv (0,0) is the image's bottom-left corner, as in OBJ and glTF (v is flipped for glTF at "
          "import). 8- and 16-bit images are sRGB-encoded unless the file says otherwise; float images are "
          "linear; sRGB values are decoded after filtering. One-channel images give grey.",
          {{"file", S::string, "", "image file (any format OpenImageIO reads); relative to the scene file"},
           {"colorspace", S::string, "\"auto\"", "auto | srgb | linear: how the file's values are encoded"},
           {"wrap", S::string, "\"periodic\"", "periodic | clamp | black | mirror: outside [0, 1]"},
           {"interpolation", S::string, "\"smartcubic\"",
            "smartcubic (bicubic when magnified, else bilinear) | cubic | linear | closest: texel interpolation"},
           {"scale", S::color, "1", "multiplies the looked-up colour"},
           {"uv", S::color, "null", "lookup coordinates (x, y used); default: the surface uv"}},
          compile_image_texture};
}

}  // namespace nytr::pbs

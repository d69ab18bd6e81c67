// The effector nodes (DESIGN.md §2): artistic effects the effector compositor (nytr-effect)
// evaluates on top of light-integration results. The physical renderer never evaluates them.
//
// Each entry is the node's manual and its definition; modules/effector/effects.cpp implements
// exactly these formulas, modules/effector/nodes/NAME.cpp compiles each node's parameters, and
// modules/effector/README.md maps them onto the light breakdown. Symbols:
// Y(c) is the Rec.709 luminance of a colour, mix(a, b, t) = (1 - t) a + t b, smoothstep is the
// cubic Hermite step, clamp01 clamps to [0, 1].
#include "pbs/node.h"

namespace nytr::pbs {

namespace {

// Shared by every node that reads a part of the light (the `component` parameter).
const char* kComponentDoc =
    "part of the light the effect reads and replaces: total (the input's whole result) | direct | indirect | "
    "diffuse | specular | direct_diffuse | direct_specular | indirect_diffuse | indirect_specular | emission | "
    "group:NAME (light group NAME). Parts other than total come from the light-integration node beneath the "
    "input (the end of its chain of effector inputs). The node's result is out = in - part + effect(part)";

const char* kInputDoc = "the light-integration or effector node whose result the effect changes";

}  // namespace

std::vector<NodeSpec> effector_node_specs() {
  using K = NodeKind;
  using S = SocketType;
  return {
      {"toon_ramp",
       K::effector,
       S::closure,
       "Cel shading: the lightness of the selected part p is cut into bands coloured from a two-stop ramp. "
       "Lightness t = clamp01(Y(p) / (Y(albedo) x range)), albedo the diffuse view response of the "
       "light-integration node beneath (white where it is black). Band level q = sum over k = 1..bands-1 of "
       "step(t x bands - k), step a hard step at 0 (softness 0) or smoothstep over [-softness/2, softness/2]. "
       "effect(p) = albedo x range x mix(dark, light, q / (bands - 1)) (one band: albedo x range x light).",
       {{"input", S::closure, "", kInputDoc},
        {"component", S::string, "\"total\"", kComponentDoc},
        {"bands", S::scalar, "3", "number of bands, an integer in [1, 64]"},
        {"dark", S::color, "0.1", "ramp colour of the darkest band"},
        {"light", S::color, "1", "ramp colour of the brightest band"},
        {"softness", S::scalar, "0", "width of the band edges as a fraction of a band, in [0, 1] (0: hard edges)"},
        {"range", S::scalar, "1", "lightness Y(p) / Y(albedo) that reaches the brightest band (> 0)"}}},
      {"posterize",
       K::effector,
       S::closure,
       "Quantises each channel of the selected part p to a few levels: "
       "effect(p) = range x round(clamp01(p / range) x (levels - 1)) / (levels - 1).",
       {{"input", S::closure, "", kInputDoc},
        {"component", S::string, "\"total\"", kComponentDoc},
        {"levels", S::scalar, "4", "number of levels per channel, an integer in [2, 256]"},
        {"range", S::scalar, "1", "value mapped to the top level (> 0)"}}},
      {"shadow_emphasis",
       K::effector,
       S::closure,
       "Darkens or tints shadows. The shadow term s = 1 - Y(direct) / Y(unshadowed direct) of the light beneath "
       "is the fraction of direct light that occluders block (0 where no direct light could arrive). "
       "effect(p) = p x mix(1, color, strength x s).",
       {{"input", S::closure, "", kInputDoc},
        {"component", S::string, "\"total\"", kComponentDoc},
        {"color", S::color, "[0.25, 0.25, 0.45]", "multiplier in full shadow (below 1 darkens; a colour tints)"},
        {"strength", S::scalar, "1", "how much of it applies, in [0, 1]"}}},
      {"indirect_boost",
       K::effector,
       S::closure,
       "Scales the indirect light (\"warmth\"): effect(p) = factor x color x p, with p the indirect part by default.",
       {{"input", S::closure, "", kInputDoc},
        {"component", S::string, "\"indirect\"", kComponentDoc},
        {"factor", S::scalar, "2", "scale (>= 0)"},
        {"color", S::color, "1", "tint of the scaled part"}}},
      {"rim",
       K::effector,
       S::closure,
       "Facing-ratio rim light: with f = 1 - |N . wo| (0 facing the viewer, 1 at grazing angles), "
       "out = in + color x intensity x smoothstep(1 - width, 1, f).",
       {{"input", S::closure, "", kInputDoc},
        {"color", S::color, "1", "rim colour (a texture gives a varying rim)"},
        {"width", S::scalar, "0.3", "width of the rim in facing-ratio units, in (0, 1]"},
        {"intensity", S::scalar, "1", "radiance scale of the rim (>= 0)"}}},
      {"tint",
       K::effector,
       S::closure,
       "Recolours the selected part, keeping its luminance: effect(p) = mix(p, Y(p) x color / Y(color), amount) "
       "(p itself where Y(color) = 0).",
       {{"input", S::closure, "", kInputDoc},
        {"component", S::string, "\"total\"", kComponentDoc},
        {"color", S::color, "[1, 0.8, 0.6]", "tint colour or texture"},
        {"amount", S::scalar, "1", "blend amount in [0, 1]"}}},
      {"multiply",
       K::effector,
       S::closure,
       "Multiply blend by a colour or texture: effect(p) = mix(p, p x color, amount).",
       {{"input", S::closure, "", kInputDoc},
        {"component", S::string, "\"total\"", kComponentDoc},
        {"color", S::color, "1", "blend colour or texture"},
        {"amount", S::scalar, "1", "blend amount in [0, 1]"}}},
      {"screen",
       K::effector,
       S::closure,
       "Screen blend by a colour or texture: effect(p) = mix(p, p + color - p x color, amount) "
       "(= 1 - (1 - p)(1 - color) per channel).",
       {{"input", S::closure, "", kInputDoc},
        {"component", S::string, "\"total\"", kComponentDoc},
        {"color", S::color, "0", "blend colour or texture"},
        {"amount", S::scalar, "1", "blend amount in [0, 1]"}}},
      {"overlay",
       K::effector,
       S::closure,
       "Overlay blend by a colour or texture, per channel: o = 2 p c where p < 0.5, else 1 - 2 (1 - p)(1 - c); "
       "effect(p) = mix(p, o, amount).",
       {{"input", S::closure, "", kInputDoc},
        {"component", S::string, "\"total\"", kComponentDoc},
        {"color", S::color, "0.5", "blend colour or texture (0.5 leaves p unchanged)"},
        {"amount", S::scalar, "1", "blend amount in [0, 1]"}}},
      {"hatching",
       K::effector,
       S::closure,
       "Pen hatching in screen space. Darkness d = 1 - clamp01(Y(p) / range). Lines at `angle` (degrees, "
       "counter-clockwise from the image's x axis) every `spacing` pixels, each d x spacing wide; with cross, "
       "the first family is min(d, 0.5) x spacing wide and a second one at angle + 90 is max(0, d - 0.5) x "
       "spacing wide. A film position within half a line's width of a line's centre is ink (m = 1), else "
       "paper (m = 0); effect(p) = mix(p, color, m). Evaluated per camera sample, so lines are antialiased "
       "by the samples per pixel.",
       {{"input", S::closure, "", kInputDoc},
        {"component", S::string, "\"total\"", kComponentDoc},
        {"spacing", S::scalar, "6", "distance between lines in pixels, in [1, 1000]"},
        {"angle", S::scalar, "45", "direction of the lines in degrees"},
        {"cross", S::boolean, "true", "cross-hatch the darker half of the tones"},
        {"color", S::color, "0", "ink colour"},
        {"range", S::scalar, "1", "value of Y(p) that is paper white (> 0)"}}},
      {"halftone",
       K::effector,
       S::closure,
       "Halftone dots in screen space. Darkness d = 1 - clamp01(Y(p) / range). The film plane, rotated by "
       "`angle` degrees, is cut into square cells `cell` pixels wide; a film position closer to its cell's "
       "centre than r = cell x sqrt(d / pi) (a dot covering d of the cell) is ink (m = 1), else paper (m = 0); "
       "effect(p) = mix(p, color, m). Evaluated per camera sample.",
       {{"input", S::closure, "", kInputDoc},
        {"component", S::string, "\"total\"", kComponentDoc},
        {"cell", S::scalar, "6", "cell size in pixels, in [1, 1000]"},
        {"angle", S::scalar, "45", "screen angle in degrees"},
        {"color", S::color, "0", "ink colour"},
        {"range", S::scalar, "1", "value of Y(p) that is paper white (> 0)"}}},
      {"outline",
       K::effector,
       S::closure,
       "Image-space outline, on the pixels of the materials that have it; it must be the material's output. "
       "An edge pixel is one whose 4-neighbour differs in object id (the background counts as an id, when "
       "ids is true), or in depth by more than depth x the smaller of the two depths, or in shading normal by "
       "more than `normal` degrees (channels depth.Z, N, IndexOB.X, as in nytr-render's EXR). A pixel at "
       "distance D pixels (centre to centre) from the nearest edge pixel gets ink coverage "
       "c = clamp01(width - D); out = mix(in, color, c). Not applied to what mirrors and glass show.",
       {{"input", S::closure, "", kInputDoc},
        {"width", S::scalar, "1.5", "line width in pixels, in (0, 32]"},
        {"color", S::color, "0", "line colour"},
        {"depth", S::scalar, "0.05", "relative depth step that makes an edge (0 or less: no depth edges)"},
        {"normal", S::scalar, "50", "normal angle in degrees that makes an edge (180 or more: no normal edges)"},
        {"ids", S::boolean, "true", "object-id changes (and silhouettes against the background) make edges"}}},
  };
}

}  // namespace nytr::pbs

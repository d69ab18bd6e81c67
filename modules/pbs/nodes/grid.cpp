// The grid texture node: its manual and compile step (its evaluation: nodes/grid.h).
#include "pbs/nodes/grid.h"

#include <string>
#include <vector>

#include "pbs/graph.h"
#include "pbs/nodes/nodes.h"
#include "pbs/nodes/texture_params.h"

namespace nytr::pbs {

namespace {

TexSlot compile_grid(TextureCompiler& c, const Node& t) {
  TexOp op;
  op.kind = TexOpKind::grid;
  op.mode = uint8_t(c.choice(t, "coordinates", kCoordinateNames));
  op.in[0] = c.slot(t, "line_color");
  op.in[1] = c.slot(t, "fill_color");
  op.in[2] = c.slot(t, "scale");
  op.in[3] = c.ranged(t, "line_width", 0.f, 1.f);
  return c.push(op, t);
}

}  // namespace

NodeSpec grid_node() {
  using K = NodeKind;
  using S = SocketType;
  return {"grid",
          K::texture,
          S::color,
          "Grid lines: line_color where the fractional part of s x or s y (and s z in 3D) lies within "
          "line_width / 2 of an integer, fill_color elsewhere.",
          {{"line_color", S::color, "0.1", "colour of the lines"},
           {"fill_color", S::color, "0.8", "colour between the lines"},
           {"scale", S::scalar, "8", "cells per unit"},
           {"line_width", S::scalar, "0.05", "line width as a fraction of a cell, in [0, 1]"},
           {"coordinates", S::string, "\"uv\"", "uv | world | object"}},
          compile_grid};
}

}  // namespace nytr::pbs

// nytr-effect as a library function: tests call it in-process, main() only parses.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace nytr::tools {

struct EffectCommand {
  std::string input;     // scene .json (or a .nyg: the quick form of nytr-render)
  std::string output;    // .exr; a .png preview is written beside it unless no_preview
  std::string physical;  // path C, cached: the nytr-render frame (with film.effect_channels) to re-run the effects on
  bool live = false;     // path C, live: render the physical light in-process, then the effects as cached does
  bool filter = false;   // path C: denoise the light breakdown before the effects (effector/filter.h)
  std::optional<std::string> size;  // "WxH"
  int spp = 4;
  int max_depth = 8;
  std::string env;   // --env FILE: an image environment light added to the scene's (as nytr-render)
  bool sky = false;  // --sky: a physical sky added to the scene's lights (as nytr-render)
  std::vector<std::string> sets;
  bool no_preview = false;
  float exposure = 0.f;           // PNG preview: EV
  std::string view = "standard";  // PNG preview: standard | filmic
  int threads = 0;
  int tile_size = 32;
  std::string cluster;  // --cluster HOST:PORT ("" = this machine): path A's tiles, path C live's physical tiles
};

// Path A (renders with the Whitted tracer and the effect nodes) or, with `physical`, path C cached
// (the effect nodes on the frame's light breakdown), or with `live` path C live (the same on the
// light breakdown rendered in-process; `physical` and `live` together are a UsageError); writes the outputs and returns
// the process exit code (errors are thrown).
int run_effect(const EffectCommand& cmd);

}  // namespace nytr::tools

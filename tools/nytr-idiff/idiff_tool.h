// nytr-idiff — compares two multi-channel OpenEXR images channel by channel (after OpenImageIO's
// idiff, with the verdict in the exit code).
//
//   nytr-idiff A.exr B.exr [--channels R,G,B] [--fail RMSE]
//
// B is the reference. For each compared channel — those both files have, or the ones --channels
// names — it prints to stdout the root-mean-square error, the mean absolute error, the largest
// absolute error and the relative MSE, mean((a - b)^2 / (b^2 + 0.01)) (the relMSE of the
// denoising literature, e.g. Rousselle et al. 2011). Equal values compare as equal even when not
// finite (depth.Z is +inf where nothing was hit); any other pixel where a value is inf or NaN makes
// that channel's errors infinite and is counted. UINT channels (ids) are compared as integers.
//
// Exit status: 0 the images are within the --fail threshold (or no --fail was given), 1 some
// channel's RMSE exceeds it, 2 bad command line, 3 a missing or unreadable file, different sizes,
// or a requested channel that a file lacks.
#pragma once

#include <cstddef>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "film/film.h"

namespace nytr::tools {

struct ChannelStats {
  std::string name;
  double rmse = 0, mae = 0, max_error = 0, rel_mse = 0;
  size_t nonfinite = 0;  // pixels whose values differ and are not both finite
};

// Compares the channels of `a` and `b` (all shared channels when `channels` is empty). The names
// are used in error messages: InputError for different sizes or a channel missing from one image.
std::vector<ChannelStats> compare(const film::ExrImage& a, const std::string& a_name, const film::ExrImage& b,
                                  const std::string& b_name, const std::vector<std::string>& channels);

struct IdiffCommand {
  std::string a, b;                   // the image and the reference
  std::vector<std::string> channels;  // empty: every channel both have
  std::optional<double> fail_rmse;    // verdict threshold on each channel's RMSE (none: a report only)
};

// Reads both files, prints the table (and, with a threshold, a PASS/FAIL line) to `out` and returns
// the exit status (0 or 1). Throws nytr::InputError for bad input (exit 3).
int run_idiff(const IdiffCommand& cmd, std::ostream& out);

}  // namespace nytr::tools

// nytr-info as a library: what an intermediate file holds (version, counts, bounds, names, what
// it was made from), as iinfo does for images. One function per file type, found by extension;
// main.cpp only parses and calls run_info.
#pragma once

#include <ostream>
#include <string>
#include <vector>

namespace nytr::tools {

struct InfoOptions {
  bool sections = false;  // also list the file's section table / internal layout
};

// The command line: the files to describe, in order, and the options.
struct InfoCommand : InfoOptions {
  std::vector<std::string> files;
};

// Describes every file of the command to `out` (print_info); returns the exit code (errors, the
// first bad file's, are thrown).
int run_info(const InfoCommand& cmd, std::ostream& out);

// Prints a description of `path` to `out`. Throws InputError for a bad file or an unsupported
// file type (exit 3).
void print_info(const std::string& path, std::ostream& out, const InfoOptions& options = {});

// The per-format printers (print_info dispatches on the extension).
void print_geometry_info(const std::string& path, std::ostream& out, const InfoOptions& options);
// A multi-channel EXR from nytr-render: size, channels grouped by layer, render settings and timing.
void print_image_info(const std::string& path, std::ostream& out, const InfoOptions& options);

// A height grid from nytr-heightmap: size, spacing, georeference, CRS, no-data count, height
// range, provenance (--sections adds the section table and the full CRS WKT).
void print_heightmap_info(const std::string& path, std::ostream& out, const InfoOptions& options);
// A photon map from nytr-photons (global and caustic map counts, bounds, power) and an irradiance
// cache from nytr-irradiance (records, radii, mean irradiance); both with the scene and settings.
void print_photon_info(const std::string& path, std::ostream& out, const InfoOptions& options);
void print_irradiance_info(const std::string& path, std::ostream& out, const InfoOptions& options);
// "name (KEYWORD)" of a WKT CRS ("WGS 84 / UTM zone 32N (PROJCRS)"), or "none" when empty.
std::string crs_summary(const std::string& wkt);

}  // namespace nytr::tools

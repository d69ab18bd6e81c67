// nytr-info's .nyp and .nyi printers: what they say about small files written here, and the refusal
// of a damaged file (InputError, exit 3).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <sstream>

#include "core/error.h"
#include "info_tool.h"
#include "irradiance/nyi.h"
#include "photons/nyp.h"

namespace fs = std::filesystem;
using namespace nytr;

TEST(InfoGi, PrintsAPhotonMap) {
  std::vector<photons::Photon> g;
  for (int i = 0; i < 5; ++i) g.push_back({{float(i), 0.f, 1.f}, 2u << 8, {0.5f, 0.25f, 0.125f}, {0.f, 1.f, 0.f}});
  photons::build_kdtree(g);
  const fs::path p = fs::temp_directory_path() / ("info_gi_" + std::to_string(::getpid()) + ".nyp");
  photons::write_photon_map(p.string(), g, {},
                            {"box.json", "0123456789abcdef", {{"global_photons", 5}}, 40, 80, "", nullptr});
  std::ostringstream out;
  tools::print_info(p.string(), out);
  const std::string s = out.str();
  EXPECT_NE(s.find("photon map (.nyp) version 2"), std::string::npos) << s;
  EXPECT_NE(s.find("5 photons from 40 emitted paths"), std::string::npos) << s;
  EXPECT_NE(s.find("0 photons from 80 emitted paths"), std::string::npos) << s;
  EXPECT_NE(s.find("total power (2.5, 1.25, 0.625) W"), std::string::npos) << s;
  EXPECT_NE(s.find("box.json (key 0123456789abcdef)"), std::string::npos) << s;
  EXPECT_EQ(s.find("irradiance records"), std::string::npos) << s;  // none stored
  // With Christensen's irradiance records (nytr-photons --irradiance): their count, settings, mean.
  std::vector<photons::Photon> r = {{{0.f, 0.f, 1.f}, 0u, {1.f, 2.f, 3.f}, {0.f, 1.f, 0.f}},
                                    {{2.f, 0.f, 1.f}, 0u, {3.f, 2.f, 1.f}, {0.f, 1.f, 0.f}}};
  photons::build_kdtree(r);
  photons::PhotonMapInfo info{"box.json", "0123456789abcdef", {{"global_photons", 5}}, 40, 80, "", nullptr};
  info.irradiance = {{"stride", 2}, {"k", 3}, {"max_radius", 0.5}, {"density_filter", "box"}};
  photons::write_photon_map(p.string(), g, {}, info, r);
  std::ostringstream with;
  tools::print_info(p.string(), with);
  EXPECT_NE(with.str().find("irradiance records: 2 (Christensen 1999; {\"density_filter\":\"box\",\"k\":3,"),
            std::string::npos)
      << with.str();
  EXPECT_NE(with.str().find("mean irradiance (2, 2, 2) W/m2"), std::string::npos) << with.str();
  // A truncated copy is refused.
  fs::resize_file(p, fs::file_size(p) - 1);
  std::ostringstream bad;
  EXPECT_THROW(tools::print_info(p.string(), bad), InputError);
  fs::remove(p);
}

TEST(InfoGi, PrintsAnIrradianceCache) {
  irradiance::Record r{};
  r.n[2] = 1.f;
  r.E[0] = r.E[1] = r.E[2] = 2.f;
  r.radius = 0.5f;
  irradiance::Record r2 = r;
  r2.radius = 1.5f;
  r2.p[0] = 3.f;
  const fs::path p = fs::temp_directory_path() / ("info_gi_" + std::to_string(::getpid()) + ".nyi");
  irradiance::write_cache(p.string(), {r, r2}, {"box.json", "0123456789abcdef", {{"accuracy", 0.25}}, ""});
  std::ostringstream out;
  tools::print_info(p.string(), out);
  const std::string s = out.str();
  EXPECT_NE(s.find("irradiance cache (.nyi) version 1"), std::string::npos) << s;
  EXPECT_NE(s.find("records:   2"), std::string::npos) << s;
  EXPECT_NE(s.find("radius:    0.5 - 1.5"), std::string::npos) << s;
  EXPECT_NE(s.find("\"accuracy\":0.25"), std::string::npos) << s;
  fs::remove(p);
}

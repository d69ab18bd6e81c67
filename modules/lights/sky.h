// lights/sky.h — a physical daylight sky and sun: the analytic sky of Preetham, Shirley & Smits
// 1999 ("A Practical Analytic Model for Daylight", SIGGRAPH 99) tabulated into the importance-
// sampled lat-long environment map, and the sun's disk (0.53°) with its radiance attenuated by the
// atmosphere.
//
// Units. nytr is radiometric (W/(sr m²)) in linear Rec.709 RGB. A photometric quantity enters as
// the radiometric one with the same CIE Y at 683 lm/W: the Y of the RGB (core/math.h luminance())
// is the luminance in cd/m² divided by 683. The sky's luminance is Preetham's (zenith luminance in
// kcd/m², eq. A.1 / the Perez distribution); the sun's radiance is computed spectrally and
// integrated against the CIE 1931 observer, so both are in the same units and a Y of 1 is
// 683 cd/m².
//
// The sun (sun_radiance): extraterrestrial spectral radiance of a 5778 K black body (its disk of
// 0.53° then gives 1350 W/m² above the atmosphere, the solar constant within 1 %), times the
// transmittance of Rayleigh scattering exp(-0.008735 λ^-4.08 m) and of aerosols
// exp(-β λ^-1.3 m), β = 0.04608 T - 0.04586 (Preetham 1999, appendix A.2, λ in µm), with m the
// relative optical air mass of Kasten 1966 for the sun's zenith angle. Ozone, water-vapour and
// mixed-gas absorption are left out (their tables are not reproduced here); they take a few percent
// more in the visible. Integrated over 380–780 nm in 1 nm steps against the CIE 1931 2° observer
// in the analytic fit of Wyman, Sloan & Shirley 2013 ("Simple Analytic Approximations to the CIE
// XYZ Color Matching Functions", JCGT 2(2), the multi-lobe fit), then XYZ to linear Rec.709 (D65).
#pragma once

#include <memory>

#include "core/math.h"

namespace nytr::imageio {
struct Image;
}

namespace nytr::lights {

// Angular diameter of the sun in degrees.
inline constexpr double kSunAngularDiameterDeg = 0.53;

// CIE 1931 XYZ to linear Rec.709 RGB (sRGB primaries, D65 white; IEC 61966-2-1).
Color xyz_to_rec709(double X, double Y, double Z);
// Chromaticity (x, y) and luminance Y to linear Rec.709 (0 when y <= 0).
Color xyY_to_rec709(double x, double y, double Y);

// CIE 1931 2° colour-matching functions (Wyman et al. 2013 multi-lobe fit), λ in nm.
Vec3 cie_xyz_bar(double lambda_nm);
// Spectral radiance of a black body, W/(m² sr nm).
double planck_radiance(double lambda_nm, double kelvin);
// Relative optical air mass for a sun `zenith_deg` from the zenith (Kasten 1966), 1 at the zenith.
double air_mass(double zenith_deg);
// Radiance of the sun's disk seen from the ground (see the header comment), RGB in the units
// above. `elevation_deg` in [0, 90]; turbidity T >= 1.7. air_mass 0 (elevation ignored) gives the
// extraterrestrial radiance when `above_atmosphere`.
Color sun_radiance(double elevation_deg, double turbidity, bool above_atmosphere = false);

// Preetham's sky for one turbidity and sun position.
class PreethamSky {
 public:
  // turbidity in [1.7, 10]; sun zenith angle in [0, π/2] radians.
  PreethamSky(double turbidity, double sun_zenith_rad);
  // CIE x, y and luminance Y (cd/m²) of the sky seen in a direction `theta` from the zenith
  // (theta < π/2) at angle `gamma` from the sun (eq. 3 and appendix A.2).
  Vec3 xyY(double theta, double gamma) const;
  // The same as radiance in the units of the header comment.
  Color radiance(double theta, double gamma) const;
  double zenith_luminance() const { return Yz_; }  // cd/m²
  double zenith_x() const { return xz_; }
  double zenith_y() const { return yz_; }

 private:
  double perez(const double* c, double theta, double gamma) const;
  double cY_[5], cx_[5], cy_[5];
  double Yz_, xz_, yz_;
  double denY_, denx_, deny_;  // the Perez function at (0, θs), the normalisation of eq. 3
};

// The sky frame: the map's +Y is the world's `up`, its −Z points north and its +X east
// (east = north × up). The columns of the result map the sky frame to the world; `north` is
// made perpendicular to `up`. Both must be non-zero and not parallel.
Mat4 sky_to_world(const Vec3& up, const Vec3& north);

struct SkySettings {
  double turbidity = 3;
  double sun_azimuth_deg = 180, sun_elevation_deg = 45;  // azimuth clockwise from north; elevation >= 0
  Color ground_albedo{0.f};  // below the horizon: this albedo × horizontal irradiance / π; 0 = black
  double sun_scale = 1;      // the sun's share in the ground's irradiance (0: no sun light)
  int width = 512;           // lat-long width; the height is width / 2
};

struct Sky {
  std::shared_ptr<imageio::Image> map;  // lat-long in the sky frame (sampling/spherical.h convention)
  Vec3 sun_direction{0.f};              // towards the sun, sky frame
  Color sun_radiance{0.f};              // radiance of the disk
  Color sun_irradiance{0.f};            // from the disk at normal incidence
  Color sky_irradiance{0.f};            // the tabulated sky's irradiance on a horizontal surface
  Color ground_radiance{0.f};           // what the map holds below the horizon
};

// Direction in the sky frame for an azimuth (clockwise from north) and elevation, degrees.
Vec3 sky_direction(double azimuth_deg, double elevation_deg);
// Tabulates the sky: texel centres above the horizon get PreethamSky::radiance, those below the
// ground radiance. The sun's disk is not in the map (it is a directional light of its own).
Sky make_sky(const SkySettings& settings);

}  // namespace nytr::lights

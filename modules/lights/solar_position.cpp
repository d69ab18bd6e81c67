#include "lights/solar_position.h"

#include <cmath>

namespace nytr::lights {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

double wrap360(double a) {
  a = std::fmod(a, 360.0);
  return a < 0 ? a + 360.0 : a;
}

}  // namespace

bool valid_date(int year, int month, int day) {
  if (month < 1 || month > 12 || day < 1) return false;
  static const int days[12] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  const bool leap = (year % 4 == 0 && year % 100 != 0) || year % 400 == 0;
  return day <= days[month - 1] + (month == 2 && leap ? 1 : 0);
}

double julian_day(const SolarTime& t) {
  // Meeus eq. 7.1: January and February count as months 13 and 14 of the previous year.
  int y = t.year, m = t.month;
  if (m <= 2) {
    y -= 1;
    m += 12;
  }
  const int a = y / 100, b = 2 - a + a / 4;
  const double day_fraction =
      (double(t.hour) + double(t.minute) / 60.0 + t.second / 3600.0 - t.utc_offset_hours) / 24.0;
  return std::floor(365.25 * (y + 4716)) + std::floor(30.6001 * (m + 1)) + t.day + day_fraction + b - 1524.5;
}

double refraction_deg(double e) {
  if (e > 85.0) return 0.0;
  double arcsec;
  if (e > 5.0) {
    const double t = std::tan(e * kDeg);
    arcsec = 58.1 / t - 0.07 / (t * t * t) + 0.000086 / std::pow(t, 5.0);
  } else if (e > -0.575) {
    arcsec = 1735.0 + e * (-518.2 + e * (103.4 + e * (-12.79 + e * 0.711)));
  } else {
    arcsec = -20.774 / std::tan(e * kDeg);
  }
  return arcsec / 3600.0;
}

SolarCoordinates solar_coordinates(double jd) {
  const double T = (jd - 2451545.0) / 36525.0;  // Julian centuries since J2000.0
  // Geometric mean longitude and anomaly of the sun, eccentricity of the earth's orbit (Meeus 25.2-25.4).
  const double L0 = wrap360(280.46646 + T * (36000.76983 + T * 0.0003032));
  const double M = 357.52911 + T * (35999.05029 - 0.0001537 * T);
  const double e = 0.016708634 - T * (0.000042037 + 0.0000001267 * T);
  // Equation of the centre, true and apparent longitude (nutation and aberration, Meeus 25.8).
  const double C = std::sin(M * kDeg) * (1.914602 - T * (0.004817 + 0.000014 * T)) +
                   std::sin(2 * M * kDeg) * (0.019993 - 0.000101 * T) + std::sin(3 * M * kDeg) * 0.000289;
  const double omega = 125.04 - 1934.136 * T;
  const double lambda = L0 + C - 0.00569 - 0.00478 * std::sin(omega * kDeg);
  // Obliquity of the ecliptic (Meeus 22.2), corrected for nutation (25.8).
  const double eps0 = 23.0 + (26.0 + (21.448 - T * (46.815 + T * (0.00059 - T * 0.001813))) / 60.0) / 60.0;
  const double eps = eps0 + 0.00256 * std::cos(omega * kDeg);
  const double decl = std::asin(std::sin(eps * kDeg) * std::sin(lambda * kDeg));
  // Equation of time in minutes (Meeus 28.3, Smart's series).
  const double yv = std::tan(eps * kDeg / 2) * std::tan(eps * kDeg / 2);
  const double eot = 4.0 / kDeg *
                     (yv * std::sin(2 * L0 * kDeg) - 2 * e * std::sin(M * kDeg) +
                      4 * e * yv * std::sin(M * kDeg) * std::cos(2 * L0 * kDeg) -
                      0.5 * yv * yv * std::sin(4 * L0 * kDeg) - 1.25 * e * e * std::sin(2 * M * kDeg));
  SolarCoordinates c;
  c.apparent_longitude_deg = wrap360(lambda);
  c.declination_deg = decl / kDeg;
  c.equation_of_time_min = eot;
  return c;
}

SunAngles solar_position(double latitude_deg, double longitude_deg, const SolarTime& t) {
  const SolarCoordinates c = solar_coordinates(julian_day(t));
  const double decl = c.declination_deg * kDeg, eot = c.equation_of_time_min;
  // True solar time (minutes) and hour angle (degrees, 0 at local solar noon, positive afternoon).
  const double clock_min = t.hour * 60.0 + t.minute + t.second / 60.0;
  const double tst = std::fmod(clock_min + eot + 4.0 * longitude_deg - 60.0 * t.utc_offset_hours, 1440.0);
  const double H = (tst < 0 ? tst + 1440.0 : tst) / 4.0 - 180.0;
  const double phi = latitude_deg * kDeg;
  const double cos_zen = std::sin(phi) * std::sin(decl) + std::cos(phi) * std::cos(decl) * std::cos(H * kDeg);
  const double zen = std::acos(std::fmax(-1.0, std::fmin(1.0, cos_zen))) / kDeg;
  // Azimuth from north, clockwise (Meeus 13.5 measures from south; add 180).
  const double az =
      std::atan2(std::sin(H * kDeg), std::cos(H * kDeg) * std::sin(phi) - std::tan(decl) * std::cos(phi)) / kDeg;
  SunAngles s;
  s.azimuth_deg = wrap360(az + 180.0);
  s.elevation_deg = 90.0 - zen + refraction_deg(90.0 - zen);
  s.zenith_deg = 90.0 - s.elevation_deg;
  return s;
}

}  // namespace nytr::lights

// lights/solar_position.h — where the sun is: the NOAA solar-position algorithm (the NOAA Global
// Monitoring Division's solar calculator, after Meeus 1998, "Astronomical Algorithms", ch. 25 and
// 28), with the NOAA refraction correction for a standard atmosphere.
//
// Accuracy: about 0.01° in zenith and azimuth for 1800–2100 (Meeus's low-accuracy solar
// coordinates; no topocentric parallax, 0.0024° at most; refraction for a standard atmosphere).
// Tested against the worked example of Reda & Andreas 2008, "Solar Position Algorithm for Solar
// Radiation Applications" (NREL/TP-560-34302, rev. 2008), table A5.1.
#pragma once

namespace nytr::lights {

// A civil date and clock time in a time zone `utc_offset_hours` east of UTC (UTC-7 = -7).
struct SolarTime {
  int year = 2000, month = 1, day = 1;
  int hour = 12, minute = 0;
  double second = 0;
  double utc_offset_hours = 0;
};

// Azimuth in degrees clockwise from north (east = 90), elevation above the horizon in degrees
// (apparent: refraction included), zenith = 90 - elevation.
struct SunAngles {
  double azimuth_deg = 0, elevation_deg = 0, zenith_deg = 90;
};

// Julian day (UT) of a civil time (Meeus eq. 7.1, Gregorian calendar).
double julian_day(const SolarTime& t);
// True when the civil date exists (Gregorian, leap years included).
bool valid_date(int year, int month, int day);
// The sun's apparent geocentric coordinates at a Julian day (Meeus ch. 25, low accuracy; the
// difference between TT and UT, about a minute, moves them by less than 0.001°).
struct SolarCoordinates {
  double apparent_longitude_deg = 0, declination_deg = 0;
  double equation_of_time_min = 0;  // apparent minus mean solar time (Meeus eq. 28.3)
};
SolarCoordinates solar_coordinates(double julian_day);
// Latitude in [-90, 90] degrees (north positive), longitude in [-180, 180] (east positive).
SunAngles solar_position(double latitude_deg, double longitude_deg, const SolarTime& t);
// Atmospheric refraction (degrees) added to a geometric elevation (NOAA's piecewise fit, after
// Bennett 1982 and Meeus ch. 16), for about 1010 hPa and 10 °C.
double refraction_deg(double geometric_elevation_deg);

}  // namespace nytr::lights

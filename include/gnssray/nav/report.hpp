#pragma once
// The rows behind `gnssray sats` and `gnssray dop`, and their documented text formats
// (docs/sats-dop.md). The command line only parses options and prints these strings.

#include "gnssray/nav/dop.hpp"
#include "gnssray/nav/sky.hpp"

#include <string>
#include <vector>

namespace gnssray {

/// Where and when a report was computed, for its headers.
struct ReportContext {
  Geodetic receiver;            ///< WGS84, ellipsoidal height (m)
  std::string orbitDescription; ///< Ephemeris::description()
  bool approximate = false;     ///< nominal orbits: every output says "approximate"
  SkyOptions sky;
};

/// `sats` output. CSV header exactly `sat,x_m,y_m,z_m,az_deg,el_deg,range_m`: x, y, z are the
/// ECEF position at the instant (no light-time shift); azimuth, elevation and range are those of
/// the apparent position (light time applied unless switched off).
std::string formatSatsCsv(const std::vector<SatelliteView>& sats);
std::string formatSatsJson(const std::vector<SatelliteView>& sats, GpsTime t, const ReportContext& ctx);
std::string formatSatsTable(const std::vector<SatelliteView>& sats, GpsTime t, const ReportContext& ctx);

/// One epoch of a DOP series.
struct DopEpoch {
  GpsTime time;
  Dop dop; ///< satellites counts every satellite above the mask
};

/// DOP every `stepS` seconds from `start` to `end` inclusive (GPST instants). Coverage is
/// checked for the whole window before any work.
std::vector<DopEpoch> dopSeries(const Ephemeris& eph, const Eigen::Vector3d& receiverEcef, GpsTime start, GpsTime end,
                                double stepS, const SkyOptions& sky, const DopOptions& dop);

/// The lines of sight of a set of views, for computeDop.
std::vector<LineOfSight> linesOfSight(const std::vector<SatelliteView>& sats);

/// `dop` output. CSV header exactly `time,n_sats,gdop,pdop,hdop,vdop,tdop`, time ISO 8601 UTC,
/// DOPs with 3 decimals, NaN where unavailable.
std::string formatDopCsv(const std::vector<DopEpoch>& series);
std::string formatDopJson(const std::vector<DopEpoch>& series, const ReportContext& ctx);
std::string formatDopTable(const std::vector<DopEpoch>& series, const ReportContext& ctx);

} // namespace gnssray

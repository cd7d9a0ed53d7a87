#pragma once
// The document behind formatRaysJson, for writers that add to it (formatMeshRaysJson).
#include "gnssray/reception/sky_rays.hpp"

#include "core/json.hpp"

namespace gnssray {

Json raysJsonDocument(const std::vector<SatelliteRay>& rays, const SignalModel& model, GpsTime t, const Geodetic& rx,
                      const std::string& orbitDescription, bool approximate);

} // namespace gnssray

// gnssray._gnssray: the engine's Python bindings (nanobind). The public Python API is in
// python/gnssray/__init__.py, which checks arguments (shapes and dtypes, with messages naming the
// argument) and turns these functions' dicts of numpy arrays into xarray objects; this module
// trusts its callers' array shapes. Times cross this boundary as int64 nanoseconds of GPST since
// the GPS epoch (GpsTime::nanoseconds()); positions are ECEF metres. Long calls release the GIL.
#include "gnssray/core/error.hpp"
#include "gnssray/core/version.hpp"
#include "gnssray/forecast/forecast.hpp"
#include "gnssray/forecast/plan.hpp"
#include "gnssray/geodesy/geodesy.hpp"
#include "gnssray/nav/sky.hpp"
#include "gnssray/orbits/orbits.hpp"
#include "gnssray/raycast/raycaster.hpp"
#include "gnssray/reception/signal_model.hpp"
#include "gnssray/time/time.hpp"
#include "gnssray/voxel/voxel_map.hpp"

#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/pair.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/tuple.h>
#include <nanobind/stl/unique_ptr.h>
#include <nanobind/stl/vector.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace nb = nanobind;
using namespace nb::literals;

namespace gnssray::python {

namespace {

// Read-only inputs as the Python layer hands them over: C-contiguous, CPU, of the right dtype.
using Vec3Array = nb::ndarray<const double, nb::shape<-1, 3>, nb::c_contig, nb::device::cpu>;
using DoubleArray = nb::ndarray<const double, nb::ndim<1>, nb::c_contig, nb::device::cpu>;
using TimeArray = nb::ndarray<const std::int64_t, nb::ndim<1>, nb::c_contig, nb::device::cpu>;

/// A numpy array that owns `values` (moved to the heap, freed with the array): no copy.
template <typename T>
nb::object toNumpy(std::vector<T>&& values, std::initializer_list<std::size_t> shape) {
  auto* owned = new std::vector<T>(std::move(values));
  nb::capsule owner(owned, [](void* p) noexcept { delete static_cast<std::vector<T>*>(p); });
  return nb::cast(nb::ndarray<nb::numpy, T>(owned->data(), shape.size(), shape.begin(), owner));
}

PyObject* g_error = nullptr;
PyObject* g_inputError = nullptr;
PyObject* g_processingError = nullptr;
PyObject* g_configurationError = nullptr;

void raise(PyObject* type, const char* message) {
  nb::object instance = nb::steal(PyObject_CallFunction(type, "s", message));
  if (!instance.is_valid()) {
    return; // the constructor's own error stands
  }
  PyErr_SetObject(type, instance.ptr());
}

void translate(const std::exception_ptr& p, void*) {
  try {
    std::rethrow_exception(p);
  } catch (const InputError& e) {
    nb::object instance = nb::steal(PyObject_CallFunction(g_inputError, "s", e.what()));
    if (instance.is_valid()) {
      instance.attr("file") = e.file();
      instance.attr("line") = e.line();
      PyErr_SetObject(g_inputError, instance.ptr());
    }
  } catch (const ConfigurationError& e) {
    raise(g_configurationError, e.what());
  } catch (const ProcessingError& e) {
    raise(g_processingError, e.what());
  } catch (const Error& e) {
    raise(g_error, e.what());
  }
}

GpsTime gpsTime(std::int64_t ns) { return GpsTime::fromNanoseconds(ns); }

std::vector<GpsTime> gpsTimes(const TimeArray& times) {
  std::vector<GpsTime> out(times.shape(0));
  for (std::size_t n = 0; n < out.size(); ++n) {
    out[n] = gpsTime(times(n));
  }
  return out;
}

// Unix nanoseconds (UTC, as numpy's datetime64 counts them: no leap seconds) <-> GPST.
constexpr std::int64_t kNsPerDay = 86'400'000'000'000LL;

std::int64_t unixNsToGpst(std::int64_t unixNs) {
  std::int64_t days = unixNs / kNsPerDay, rem = unixNs % kNsPerDay;
  if (rem < 0) {
    rem += kNsPerDay;
    --days;
  }
  // The civil date of the day, then fromCalendar in UTC (leap seconds applied there).
  const std::int64_t z = days + 719468, era = (z >= 0 ? z : z - 146096) / 146097;
  const std::int64_t doe = z - era * 146097, yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
  const std::int64_t doy = doe - (365 * yoe + yoe / 4 - yoe / 100), mp = (5 * doy + 2) / 153;
  CalendarTime cal;
  cal.day = static_cast<int>(doy - (153 * mp + 2) / 5 + 1);
  cal.month = static_cast<int>(mp < 10 ? mp + 3 : mp - 9);
  cal.year = static_cast<int>(yoe + era * 400 + (cal.month <= 2 ? 1 : 0));
  const GpsTime midnight = fromCalendar(cal, TimeScale::UTC);
  return midnight.nanoseconds() + rem;
}

std::int64_t gpstToUnixNs(std::int64_t gpstNs) {
  const CalendarTime cal = toCalendar(gpsTime(gpstNs), TimeScale::UTC);
  const double whole = std::floor(cal.second);
  const std::int64_t secondNs = static_cast<std::int64_t>(whole) * 1'000'000'000LL;
  // Nanoseconds within the second, exactly: from the GPST reading of the same instant.
  const std::int64_t frac = ((gpstNs % 1'000'000'000LL) + 1'000'000'000LL) % 1'000'000'000LL;
  return daysFromCivil(cal.year, cal.month, cal.day) * kNsPerDay +
         (static_cast<std::int64_t>(cal.hour) * 3600 + cal.minute * 60) * 1'000'000'000LL + secondNs + frac;
}

// ---------------------------------------------------------------------------------------------
// Map

struct PyMap {
  std::string path;
  VoxelMap map;
  std::unique_ptr<VoxelRaycaster> caster;                 ///< every layer
  std::vector<std::unique_ptr<VoxelRaycaster>> perLayer;  ///< one per layer, when roles repeat
  std::vector<std::array<RaycastLayer, 1>> perLayerSpans; ///< what perLayer points at
  bool rolesUnique = true;
  /// Held while a probabilistic forecast segments trees into the foliage layer (adds a channel).
  std::mutex treesMutex;

  void prepare() {
    caster = std::make_unique<VoxelRaycaster>(map);
    std::array<int, kLayerRoleCount> seen{};
    for (const auto& l : map.layers) {
      rolesUnique = rolesUnique && ++seen[static_cast<std::size_t>(l.role)] == 1;
    }
    if (!rolesUnique) {
      perLayerSpans.resize(map.layers.size());
      for (std::size_t n = 0; n < map.layers.size(); ++n) {
        perLayerSpans[n][0] = {&map.layers[n].voxels, map.layers[n].role};
        perLayer.push_back(std::make_unique<VoxelRaycaster>(map.frame, perLayerSpans[n]));
      }
    }
  }
};

std::unique_ptr<PyMap> loadPyMap(const std::string& path) {
  auto m = std::make_unique<PyMap>();
  m->path = path;
  nb::gil_scoped_release release;
  m->map = loadMap(path);
  m->prepare();
  return m;
}

std::vector<Ray> makeRays(const Vec3Array& origins, const Vec3Array& directions, const DoubleArray* maxRange) {
  const std::size_t n = origins.shape(0);
  std::vector<Ray> rays(n);
  for (std::size_t r = 0; r < n; ++r) {
    rays[r].originEcef = {origins(r, 0), origins(r, 1), origins(r, 2)};
    rays[r].directionEcef = {directions(r, 0), directions(r, 1), directions(r, 2)};
    if (maxRange != nullptr) {
      rays[r].maxRangeM = (*maxRange)(r);
    }
  }
  return rays;
}

nb::dict castMap(const PyMap& m, const Vec3Array& origins, const Vec3Array& directions,
                 std::optional<DoubleArray> maxRange, unsigned threads, bool points) {
  const std::size_t n = origins.shape(0), nL = m.map.layers.size();
  std::vector<std::vector<std::uint32_t>> voxels(nL, std::vector<std::uint32_t>(n));
  std::vector<std::vector<double>> length(nL, std::vector<double>(n)), first(nL, std::vector<double>(n));
  std::vector<std::vector<std::uint64_t>> pts(nL, std::vector<std::uint64_t>(n));
  {
    nb::gil_scoped_release release;
    const auto rays = makeRays(origins, directions, maxRange ? &*maxRange : nullptr);
    std::vector<RayStats> stats(n);
    CastOptions options;
    options.points = points;
    auto store = [&](std::size_t layer, Layer role) {
      for (std::size_t r = 0; r < n; ++r) {
        const auto& s = stats[r][role];
        voxels[layer][r] = s.voxels;
        length[layer][r] = s.lengthM;
        first[layer][r] = s.firstM;
        pts[layer][r] = s.points;
      }
    };
    if (m.rolesUnique) {
      m.caster->cast(rays, stats, threads, options);
      for (std::size_t l = 0; l < nL; ++l) {
        store(l, m.map.layers[l].role);
      }
    } else {
      for (std::size_t l = 0; l < nL; ++l) {
        m.perLayer[l]->cast(rays, stats, threads, options);
        store(l, m.map.layers[l].role);
      }
    }
  }
  nb::dict out;
  for (std::size_t l = 0; l < nL; ++l) {
    nb::dict layer;
    layer["voxels"] = toNumpy(std::move(voxels[l]), {n});
    layer["length_m"] = toNumpy(std::move(length[l]), {n});
    layer["first_m"] = toNumpy(std::move(first[l]), {n});
    if (points) {
      layer["points"] = toNumpy(std::move(pts[l]), {n});
    }
    out[nb::str(m.map.layers[l].name.c_str())] = layer;
  }
  return out;
}

nb::dict firstHitMap(const PyMap& m, const Vec3Array& origins, const Vec3Array& directions,
                     std::optional<DoubleArray> maxRange, std::optional<std::vector<std::string>> layers,
                     unsigned threads) {
  const std::size_t n = origins.shape(0);
  LayerMask mask = kAllLayers;
  if (layers) {
    mask = 0;
    for (const auto& name : *layers) {
      const MapLayer* l = m.map.find(name);
      if (l == nullptr) {
        throw ConfigurationError("first_hit: the map has no layer '" + name + "'");
      }
      mask |= layerBit(l->role);
    }
  }
  std::vector<std::uint8_t> hit(n);
  std::vector<double> distance(n);
  std::vector<std::int8_t> layerIndex(n);
  std::vector<std::int32_t> voxel(3 * n);
  {
    nb::gil_scoped_release release;
    const auto rays = makeRays(origins, directions, maxRange ? &*maxRange : nullptr);
    std::vector<FirstHit> hits(n);
    m.caster->firstHit(rays, hits, mask, threads);
    for (std::size_t r = 0; r < n; ++r) {
      hit[r] = hits[r].hit ? 1 : 0;
      distance[r] = hits[r].distanceM;
      layerIndex[r] = hits[r].hit ? static_cast<std::int8_t>(hits[r].layerIndex) : std::int8_t{-1};
      voxel[3 * r] = hits[r].voxel.i;
      voxel[3 * r + 1] = hits[r].voxel.j;
      voxel[3 * r + 2] = hits[r].voxel.k;
    }
  }
  nb::dict out;
  out["hit"] = toNumpy(std::move(hit), {n});
  out["distance_m"] = toNumpy(std::move(distance), {n});
  out["layer"] = toNumpy(std::move(layerIndex), {n});
  out["voxel"] = toNumpy(std::move(voxel), {n, 3});
  return out;
}

nb::list layerInfo(nb::handle self) {
  const auto& m = *nb::inst_ptr<PyMap>(self);
  nb::list out;
  for (const auto& l : m.map.layers) {
    nb::dict d;
    d["name"] = l.name;
    d["role"] = std::string(layerName(l.role));
    d["voxels"] = l.voxels.voxelCount();
    nb::dict channels;
    for (const auto& c : l.channels) {
      // A read-only view of the channel's bytes, kept alive by the Map: (voxels, components).
      const std::size_t shape[2] = {c.elements() / c.components, c.components};
      nb::object arr;
      switch (c.type) {
      case ChannelType::U8:
        arr = nb::cast(nb::ndarray<nb::numpy, const std::uint8_t>(c.data.data(), 2, shape, self));
        break;
      case ChannelType::U16:
        arr = nb::cast(nb::ndarray<nb::numpy, const std::uint16_t>(c.data.data(), 2, shape, self));
        break;
      case ChannelType::F32: arr = nb::cast(nb::ndarray<nb::numpy, const float>(c.data.data(), 2, shape, self)); break;
      }
      nb::dict ch;
      ch["values"] = arr;
      ch["description"] = c.description;
      channels[nb::str(c.name.c_str())] = ch;
    }
    d["channels"] = channels;
    out.append(d);
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// Orbits

struct PyOrbits {
  std::vector<std::string> sources;
  std::unique_ptr<Ephemeris> eph;
  OrbitLoadReport report;
};

std::unique_ptr<PyOrbits> loadPyOrbits(const std::vector<std::string>& sources, std::optional<std::int64_t> nearNs) {
  auto o = std::make_unique<PyOrbits>();
  o->sources = sources;
  OrbitLoadOptions options;
  if (nearNs) {
    options.near = GpsTime::fromNanoseconds(*nearNs);
  }
  nb::gil_scoped_release release;
  o->eph = loadOrbits(sources, &o->report, options);
  return o;
}

// The class label, whether approximate and why, over [first, last] (GPST ns).
nb::dict orbitAccuracy(const PyOrbits& o, std::int64_t firstNs, std::int64_t lastNs) {
  const GpsTime first = GpsTime::fromNanoseconds(firstNs), last = GpsTime::fromNanoseconds(lastNs);
  const auto prov = o.eph->provenance(first, last);
  nb::dict d;
  d["label"] = prov.label();
  d["approximate"] = prov.approximate();
  d["reason"] = prov.approximateReason();
  d["description"] = describeOrbits(*o.eph, first, last);
  nb::list classes;
  for (const auto& p : prov.parts) {
    nb::dict c;
    c["class"] = std::string(orbitClassName(p.orbitClass));
    c["min_age_days"] = p.minAgeDays;
    c["max_age_days"] = p.maxAgeDays;
    c["good_for_days"] = p.goodForDays;
    classes.append(c);
  }
  d["classes"] = classes;
  return d;
}

std::vector<SatId> parseSats(const std::vector<std::string>& names) {
  std::vector<SatId> out;
  for (const auto& s : names) {
    const auto id = SatId::parse(s);
    if (!id) {
      throw ConfigurationError("sats: '" + s +
                               "' is not a satellite id (expected a system letter and a PRN, e.g. G05)");
    }
    out.push_back(*id);
  }
  return out;
}

nb::object positions(const PyOrbits& o, const TimeArray& times, const std::vector<std::string>& satNames) {
  const auto sats = parseSats(satNames);
  const std::size_t nT = times.shape(0), nS = sats.size();
  std::vector<double> out(nT * nS * 3, std::numeric_limits<double>::quiet_NaN());
  {
    nb::gil_scoped_release release;
    for (std::size_t t = 0; t < nT; ++t) {
      const GpsTime when = gpsTime(times(t));
      for (std::size_t s = 0; s < nS; ++s) {
        if (const auto st = o.eph->state(sats[s], when)) {
          for (int c = 0; c < 3; ++c) {
            out[(t * nS + s) * 3 + c] = st->positionM[c];
          }
        }
      }
    }
  }
  return toNumpy(std::move(out), {nT, nS, 3});
}

std::vector<std::string> satNames(const PyOrbits& o, const std::string& systems) {
  std::vector<std::string> out;
  for (const auto& s : o.eph->satellites()) {
    if (systems.find(s.system) != std::string::npos) {
      out.push_back(s.str());
    }
  }
  return out;
}

nb::dict sky(const PyOrbits& o, double latDeg, double lonDeg, double heightM, const TimeArray& times, double maskDeg,
             const std::string& systems, bool lightTime) {
  SkyOptions opts;
  opts.elevationMaskDeg = maskDeg;
  opts.systems = systems;
  opts.lightTime = lightTime;
  validateSystems(systems);
  const auto names = satNames(o, systems);
  const auto sats = parseSats(names);
  const std::size_t nT = times.shape(0), nS = sats.size();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> az(nT * nS, nan), el(nT * nS, nan), range(nT * nS, nan), apparent(nT * nS * 3, nan);
  {
    nb::gil_scoped_release release;
    const Eigen::Vector3d rx = geodeticToEcef({latDeg, lonDeg, heightM});
    for (std::size_t t = 0; t < nT; ++t) {
      for (const auto& v : visibleSatellites(*o.eph, rx, gpsTime(times(t)), opts)) {
        const std::size_t s =
            static_cast<std::size_t>(std::lower_bound(sats.begin(), sats.end(), v.sat) - sats.begin());
        const std::size_t k = t * nS + s;
        az[k] = v.look.azimuthDeg;
        el[k] = v.look.elevationDeg;
        range[k] = v.look.rangeM;
        for (int c = 0; c < 3; ++c) {
          apparent[k * 3 + c] = v.apparentEcef[c];
        }
      }
    }
  }
  nb::dict out;
  out["sat"] = names;
  out["azimuth_deg"] = toNumpy(std::move(az), {nT, nS});
  out["elevation_deg"] = toNumpy(std::move(el), {nT, nS});
  out["range_m"] = toNumpy(std::move(range), {nT, nS});
  out["apparent_ecef"] = toNumpy(std::move(apparent), {nT, nS, 3});
  return out;
}

// ---------------------------------------------------------------------------------------------
// Plans and the forecast

Plan planFromPoints(const DoubleArray& lat, const DoubleArray& lon, std::optional<std::vector<std::string>> names,
                    bool ordered) {
  Plan p;
  p.ordered = ordered;
  p.source = "points";
  for (std::size_t n = 0; n < lat.shape(0); ++n) {
    Waypoint w;
    w.name = names ? (*names)[n] : "WP" + std::to_string(n + 1);
    w.latDeg = lat(n);
    w.lonDeg = lon(n);
    p.waypoints.push_back(std::move(w));
  }
  return p;
}

Plan planSlice(const Plan& plan, std::size_t start, std::size_t stop) {
  Plan p = plan;
  p.waypoints.assign(plan.waypoints.begin() + static_cast<std::ptrdiff_t>(std::min(start, plan.waypoints.size())),
                     plan.waypoints.begin() + static_cast<std::ptrdiff_t>(std::min(stop, plan.waypoints.size())));
  return p;
}

// A plan as picklable values (dask sends plans to its workers): names, latitudes, longitudes,
// altitudes (NaN for none), ordered, grid columns and rows, source.
using PlanState = std::tuple<std::vector<std::string>, std::vector<double>, std::vector<double>, std::vector<double>,
                             bool, int, int, std::string>;

PlanState planState(const Plan& p) {
  PlanState s;
  for (const auto& w : p.waypoints) {
    std::get<0>(s).push_back(w.name);
    std::get<1>(s).push_back(w.latDeg);
    std::get<2>(s).push_back(w.lonDeg);
    std::get<3>(s).push_back(w.altM.value_or(std::numeric_limits<double>::quiet_NaN()));
  }
  std::get<4>(s) = p.ordered;
  std::get<5>(s) = p.gridColumns;
  std::get<6>(s) = p.gridRows;
  std::get<7>(s) = p.source;
  return s;
}

Plan planFromState(const PlanState& s) {
  Plan p;
  const auto& [names, lat, lon, alt, ordered, columns, rows, source] = s;
  for (std::size_t n = 0; n < names.size(); ++n) {
    Waypoint w{names[n], lat[n], lon[n], std::nullopt};
    if (!std::isnan(alt[n])) {
      w.altM = alt[n];
    }
    p.waypoints.push_back(std::move(w));
  }
  p.ordered = ordered;
  p.gridColumns = columns;
  p.gridRows = rows;
  p.source = source;
  return p;
}

/// One field of every waypoint, as a numpy array.
nb::object planColumn(const Plan& p, double Waypoint::*field) {
  std::vector<double> v;
  for (const auto& w : p.waypoints) {
    v.push_back(w.*field);
  }
  const std::size_t n = v.size();
  return toNumpy(std::move(v), {n});
}

/// f applied to every element of an int64 time array.
nb::object mapTimes(const TimeArray& a, std::int64_t (*f)(std::int64_t)) {
  std::vector<std::int64_t> v(a.shape(0));
  for (std::size_t n = 0; n < v.size(); ++n) {
    v[n] = f(a(n));
  }
  const std::size_t n = v.size();
  return toNumpy(std::move(v), {n});
}

AltitudeMode altitudeMode(const std::string& name) {
  for (const auto m : {AltitudeMode::Agl, AltitudeMode::Ellipsoidal, AltitudeMode::Msl}) {
    if (name == altitudeModeName(m)) {
      return m;
    }
  }
  throw ConfigurationError("altitude_mode: expected 'agl', 'ellipsoidal' or 'msl', got '" + name + "'");
}

/// The centre of a sweep's receivers (ECEF m), as runForecast computes it when it is not given.
std::tuple<double, double, double> referenceEcef(const PyMap* map, const Plan& plan, const std::vector<double>& alts,
                                                 const std::string& mode) {
  const Eigen::Vector3d centre = forecastSkyReference(plan, alts, altitudeMode(mode), map ? &map->map : nullptr);
  return {centre.x(), centre.y(), centre.z()};
}

nb::dict forecast(PyMap* map, const PyOrbits& orbits, const Plan& plan, const std::vector<double>& altitudes,
                  const TimeArray& times, const std::string& modelSpec, const std::string& systems, double maskDeg,
                  const std::string& mode, std::tuple<int, int, int> classes, int minUsable, double hdopMax,
                  bool weighted, unsigned threads, std::optional<std::tuple<double, double, double>> reference,
                  bool exact) {
  ForecastRequest req;
  req.exact = exact;
  req.plan = plan;
  req.altitudesM = altitudes;
  req.altitudeMode = altitudeMode(mode);
  req.times = gpsTimes(times);
  req.sky.elevationMaskDeg = maskDeg;
  req.sky.systems = systems;
  req.dop.elevationWeighting = weighted;
  req.thresholds = {std::get<0>(classes), std::get<1>(classes), std::get<2>(classes)};
  req.availability.minUsable = minUsable;
  req.availability.hdopMax = hdopMax;
  req.threads = threads;
  req.keepSkiesUpTo = 0;
  req.mapPicture = false;
  if (reference) {
    req.skyReferenceEcef = Eigen::Vector3d(std::get<0>(*reference), std::get<1>(*reference), std::get<2>(*reference));
  }
  ForecastResult r;
  {
    nb::gil_scoped_release release;
    const auto model = makeSignalModel(modelSpec);
    {
      // The one preparation every front end uses: trees segmented into the map when the model
      // needs them (once per map, under its lock), the map attached (skymap reads its voxels).
      std::unique_lock<std::mutex> lock;
      if (map != nullptr) {
        lock = std::unique_lock(map->treesMutex);
      }
      prepareSignalModel(*model, map ? &map->map : nullptr);
    }
    r = runForecast(req, map ? &map->map : nullptr, *orbits.eph, *model);
  }
  const std::size_t nW = r.plan.waypoints.size(), nA = r.altitudesM.size(), nT = r.times.size();
  const std::size_t nE = r.estimates.size();
  auto column = [&](auto get) {
    using T = decltype(get(r.estimates[0]));
    std::vector<T> v(nE);
    for (std::size_t e = 0; e < nE; ++e) {
      v[e] = get(r.estimates[e]);
    }
    return toNumpy(std::move(v), {nW, nA, nT});
  };
  nb::dict out;
  out["n_above_mask"] = column([](const Estimate& e) { return e.aboveMask; });
  out["n_clear"] = column([](const Estimate& e) { return e.clear; });
  out["n_attenuated"] = column([](const Estimate& e) { return e.attenuated; });
  out["n_blocked"] = column([](const Estimate& e) { return e.blocked; });
  out["n_usable"] = column([](const Estimate& e) { return e.usable; });
  out["gdop"] = column([](const Estimate& e) { return e.gdop; });
  out["pdop"] = column([](const Estimate& e) { return e.pdop; });
  out["hdop"] = column([](const Estimate& e) { return e.hdop; });
  out["vdop"] = column([](const Estimate& e) { return e.vdop; });
  out["class"] = column([](const Estimate& e) { return static_cast<std::uint8_t>(e.cls); });
  for (const char c : systems) {
    const std::size_t slot = kKnownSystems.find(c);
    if (slot != std::string_view::npos) {
      out[nb::str(("n_above_" + std::string(1, c)).c_str())] =
          column([slot](const Estimate& e) { return e.aboveMaskBySystem[slot]; });
    }
  }
  if (!r.probabilistic.empty()) {
    auto prob = [&](auto get) {
      std::vector<float> v(nE);
      for (std::size_t e = 0; e < nE; ++e) {
        v[e] = get(r.probabilistic[e]);
      }
      return toNumpy(std::move(v), {nW, nA, nT});
    };
    out["p_fix"] = prob([](const ProbabilisticEstimate& q) { return q.pFix; });
    out["e_usable"] = prob([](const ProbabilisticEstimate& q) { return q.expectedUsable; });
    out["gdop_p50"] = prob([](const ProbabilisticEstimate& q) { return q.gdopP50; });
    out["gdop_p90"] = prob([](const ProbabilisticEstimate& q) { return q.gdopP90; });
    out["hdop_p50"] = prob([](const ProbabilisticEstimate& q) { return q.hdopP50; });
    out["hdop_p90"] = prob([](const ProbabilisticEstimate& q) { return q.hdopP90; });
  }
  std::vector<double> heights(r.heightsM);
  out["height_m"] = toNumpy(std::move(heights), {nW, nA});
  out["model"] = r.modelDescription;
  out["orbits"] = r.orbitDescription;
  out["map"] = r.mapDescription;
  out["approximate"] = r.approximate;
  return out;
}

} // namespace

} // namespace gnssray::python

using namespace gnssray;
using namespace gnssray::python;

NB_MODULE(_gnssray, m) {
  m.doc() = "gnssray's C++ engine (nanobind). Use the package gnssray, which checks arguments and "
            "returns numpy and xarray objects.";
  m.attr("__version__") = std::string(versionString());

  g_error = PyErr_NewException("gnssray._gnssray.Error", PyExc_RuntimeError, nullptr);
  nb::object bases = nb::make_tuple(nb::handle(g_error), nb::handle(PyExc_ValueError));
  g_inputError = PyErr_NewException("gnssray._gnssray.InputError", bases.ptr(), nullptr);
  g_configurationError = PyErr_NewException("gnssray._gnssray.ConfigurationError", bases.ptr(), nullptr);
  g_processingError = PyErr_NewException("gnssray._gnssray.ProcessingError", g_error, nullptr);
  m.attr("Error") = nb::handle(g_error);
  m.attr("InputError") = nb::handle(g_inputError);
  m.attr("ConfigurationError") = nb::handle(g_configurationError);
  m.attr("ProcessingError") = nb::handle(g_processingError);
  nb::register_exception_translator(translate);

  nb::class_<PyMap>(m, "_Map")
      .def_static("load", &loadPyMap, "path"_a, "Reads a .gvx map (InputError naming the file and the defect).")
      .def_ro("path", &PyMap::path)
      .def_prop_ro(
          "anchor_ecef",
          [](const PyMap& p) {
            const auto& a = p.map.frame.anchorEcef;
            return std::make_tuple(a.x(), a.y(), a.z());
          },
          "ECEF (m) of the corner of voxel (0, 0, 0).")
      .def_prop_ro(
          "voxel_size_m", [](const PyMap& p) { return p.map.frame.voxelSizeM; }, "Voxel edge (m).")
      .def_prop_ro(
          "format_version", [](const PyMap& p) { return p.map.loadedFormatVersion; }, ".gvx format version read.")
      .def_prop_ro(
          "has_terrain", [](const PyMap& p) { return !p.map.terrain.empty(); },
          "True when the map has a terrain model.")
      .def("layer_info", &layerInfo, "Per layer: name, role, voxel count and channels (read-only numpy views).")
      .def("cast", &castMap, "origins"_a, "directions"_a, "max_range"_a.none(), "threads"_a, "points"_a,
           "Per layer: voxels crossed, path length (m), point count and first distance (m) of each ray.")
      .def("first_hit", &firstHitMap, "origins"_a, "directions"_a, "max_range"_a.none(), "layers"_a.none(), "threads"_a,
           "The first occupied voxel along each ray.");

  nb::class_<PyOrbits>(m, "_Orbits")
      .def_static("load", &loadPyOrbits, "sources"_a, "near_gpst_ns"_a.none(),
                  "Orbit files (SP3, RINEX navigation, almanacs, TLE; merged) or 'nominal[:GREC]'.")
      .def_ro("sources", &PyOrbits::sources)
      .def_prop_ro(
          "description", [](const PyOrbits& o) { return o.eph->description(); }, "What the orbits are.")
      .def_prop_ro(
          "approximate", [](const PyOrbits& o) { return o.eph->approximate(); },
          "True for nominal constellations and for almanacs or TLEs whose coverage reaches past what they are good "
          "for.")
      .def("accuracy", &orbitAccuracy, "first_gpst_ns"_a, "last_gpst_ns"_a,
           "Class label, approximate flag and reason, and per class the ages, over an interval.")
      .def_prop_ro(
          "coverage_gpst_ns",
          [](const PyOrbits& o) {
            const auto c = o.eph->coverage();
            return std::make_tuple(c.first.nanoseconds(), c.last.nanoseconds());
          },
          "First and last instant covered (GPST ns).")
      .def(
          "summary", [](const PyOrbits& o) { return o.report.summary(); }, "The orbits-info text.")
      .def("satellites", &satNames, "systems"_a, "Satellite ids of these systems, sorted.")
      .def("positions", &positions, "times"_a, "sats"_a, "ECEF positions (m), NaN where unavailable.")
      .def("sky", &sky, "lat_deg"_a, "lon_deg"_a, "height_m"_a, "times"_a, "mask_deg"_a, "systems"_a, "light_time"_a,
           "Azimuth, elevation, range and apparent ECEF of the satellites above the mask.");

  nb::class_<Plan>(m, "Plan", "Waypoints (a path or a grid) of a forecast, WGS84 degrees.")
      .def_static(
          "load", [](const std::string& path) { return loadPlan(path); }, "path"_a,
          "Waypoints from CSV, GeoJSON or KML (docs/forecast.md).")
      .def_static(
          "grid",
          [](double minLat, double minLon, double maxLat, double maxLon, double spacingM) {
            return gridPlan(minLat, minLon, maxLat, maxLon, spacingM);
          },
          "min_lat_deg"_a, "min_lon_deg"_a, "max_lat_deg"_a, "max_lon_deg"_a, "spacing_m"_a,
          "A grid over a latitude/longitude box, spacing in metres, row by row from the south-west.")
      .def_static(
          "parse_grid", [](const std::string& text) { return parseGridPlan(text); }, "text"_a,
          "A grid from 'MINLAT,MINLON,MAXLAT,MAXLON,SPACING_M' (the CLI's --grid).")
      .def_static("_from_points", &planFromPoints, "lat"_a, "lon"_a, "names"_a.none(), "ordered"_a)
      .def(
          "densify", [](const Plan& p, double spacingM) { return densify(p, spacingM); }, "spacing_m"_a,
          "Points every spacing_m metres between consecutive waypoints of an ordered plan.")
      .def("slice", &planSlice, "start"_a, "stop"_a, "Waypoints [start, stop) as a plan of their own.")
      .def("__len__", [](const Plan& p) { return p.waypoints.size(); })
      .def_prop_ro(
          "names",
          [](const Plan& p) {
            std::vector<std::string> v;
            for (const auto& w : p.waypoints)
              v.push_back(w.name);
            return v;
          },
          "Waypoint names.")
      .def_prop_ro(
          "lat_deg", [](const Plan& p) { return planColumn(p, &Waypoint::latDeg); }, "WGS84 latitudes (degrees).")
      .def_prop_ro(
          "lon_deg", [](const Plan& p) { return planColumn(p, &Waypoint::lonDeg); }, "WGS84 longitudes (degrees).")
      .def("__getstate__", &planState)
      .def("__setstate__", [](Plan& p, const PlanState& state) { new (&p) Plan(planFromState(state)); })
      .def_ro("ordered", &Plan::ordered, "True for a path (file order), False for a grid.")
      .def_ro("source", &Plan::source, "File name or grid description.");

  m.def("_forecast", &forecast, "map"_a.none(), "orbits"_a, "plan"_a, "altitudes"_a, "times"_a, "model"_a, "systems"_a,
        "mask_deg"_a, "altitude_mode"_a, "classes"_a, "min_usable"_a, "hdop_max"_a, "weighted"_a, "threads"_a,
        "reference_ecef"_a.none(), "exact"_a);
  m.def(
      "_signal_models",
      [] {
        std::vector<std::pair<std::string, std::string>> out;
        for (const auto& k : signalModelKinds()) {
          out.emplace_back(k.name, k.summary);
        }
        return out;
      },
      "(name, summary) of every signal model of the registry, in order.");
  m.def("_reference_ecef", &referenceEcef, "map"_a.none(), "plan"_a, "altitudes"_a, "altitude_mode"_a,
        "The centre (ECEF m) of a sweep's receivers, which every part of a split sweep must share.");
  m.def(
      "_parse_time", [](const std::string& text) { return parseIso8601(text).nanoseconds(); }, "text"_a,
      "GPST ns of an ISO 8601 time (UTC unless it has an offset).");
  m.def(
      "_unix_ns_to_gpst_ns", [](const TimeArray& a) { return mapTimes(a, unixNsToGpst); }, "unix_ns"_a,
      "UTC datetime64[ns] counts to GPST ns (leap seconds applied).");
  m.def(
      "_gpst_ns_to_unix_ns", [](const TimeArray& a) { return mapTimes(a, gpstToUnixNs); }, "gpst_ns"_a,
      "GPST ns to UTC datetime64[ns] counts (a leap second reads as the next second's start).");
  m.def(
      "_time_series",
      [](const std::string& start, const std::string& end, const std::string& step) {
        std::vector<std::int64_t> v;
        for (const auto& t : timeSeries(parseIso8601(start), parseIso8601(end), parseDuration(step))) {
          v.push_back(t.nanoseconds());
        }
        const std::size_t n = v.size();
        return toNumpy(std::move(v), {n});
      },
      "start"_a, "end"_a, "step"_a, "GPST ns of start, start + step, ... end (the CLI's --start/--end/--step).");
  m.def(
      "_geodetic_to_ecef",
      [](double lat, double lon, double h) {
        const auto e = geodeticToEcef({lat, lon, h});
        return std::make_tuple(e.x(), e.y(), e.z());
      },
      "lat_deg"_a, "lon_deg"_a, "height_m"_a, "ECEF (m) of a WGS84 position.");
}

// CrsTransformer: the cloud's CRS (or a local ENU frame) to WGS84 ECEF through PROJ.
//
// Every PROJ path ends in WGS84 geographic 3D (EPSG:4979, normalised to lon, lat, h) and the last
// step to ECEF is gnssray's geodeticToEcef, the same one the rest of the engine uses. Heights:
// ellipsoidal heights go through the horizontal CRS promoted to 3D; orthometric heights through
// the CRS's own vertical datum when PROJ has a real (non-ballpark) transformation for it, else
// through a compound CRS with EGM96 height (EPSG:5773, grid egm96_15.gtx), with a warning.
#include "gnssray/lidar/point_cloud.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/core/text.hpp"
#include "gnssray/geodesy/geodesy.hpp"

#include <proj.h>
#include <proj_experimental.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <exception>
#include <mutex>
#include <optional>

namespace gnssray {

namespace {

struct PjDeleter {
  void operator()(PJ* p) const { proj_destroy(p); }
};
using PjPtr = std::unique_ptr<PJ, PjDeleter>;

struct CtxDeleter {
  void operator()(PJ_CONTEXT* c) const { proj_context_destroy(c); }
};
using CtxPtr = std::unique_ptr<PJ_CONTEXT, CtxDeleter>;

constexpr double kFootM = 0.3048;
constexpr double kUsSurveyFootM = 1200.0 / 3937.0;
constexpr int kEgm96HeightCode = 5773;

bool contains(const std::string& haystack, const char* needle) {
  return toLower(haystack).find(needle) != std::string::npos;
}

std::string shortened(const std::string& s) { return s.size() > 80 ? s.substr(0, 77) + "..." : s; }

const char* typeName(PJ_TYPE t) {
  switch (t) {
  case PJ_TYPE_VERTICAL_CRS: return "vertical";
  case PJ_TYPE_ENGINEERING_CRS: return "engineering (local)";
  case PJ_TYPE_TEMPORAL_CRS: return "temporal";
  default: return "non-geodetic";
  }
}

/// Metres per unit of a GeoTIFF/EPSG linear unit code; throws for codes gnssray does not take.
std::optional<double> unitCodeToMetre(int code, const std::string& file, const char* key) {
  switch (code) {
  case 0: return std::nullopt;
  case 9001: return 1.0;
  case 9002: return kFootM;
  case 9003: return kUsSurveyFootM;
  default:
    throw InputError(file, 0,
                     "unsupported linear unit EPSG:" + std::to_string(code) + " in GeoTIFF key " + key +
                         "; supported: metre (9001), foot (9002), US survey foot (9003)");
  }
}

struct Worker {
  CtxPtr ctx;
  PjPtr op;
};

} // namespace

struct CrsTransformer::Impl {
  // The main context owns every PJ below; declared first so it is destroyed last.
  CtxPtr ctx;
  std::string lastLog;
  std::string file;
  bool enu = false;
  EnuFrame enuFrame;
  double xyFactor = 1.0;
  double zFactor = 1.0;
  HeightMode heights = HeightMode::Ellipsoidal;
  PjPtr op; // source -> EPSG:4979, normalised (x east/lon first; output lon, lat, h)
  std::string description;
  std::vector<std::string> warnings;
  std::mutex poolMutex;
  std::vector<Worker> pool;

  std::string projMessage() const {
    std::string m = lastLog;
    const int err = proj_context_errno(ctx.get());
    if (m.empty() && err != 0) {
      m = proj_context_errno_string(ctx.get(), err);
    }
    return m.empty() ? "unknown PROJ error" : m;
  }

  PjPtr create(const std::string& def) {
    lastLog.clear();
    return PjPtr(proj_create(ctx.get(), def.c_str()));
  }

  PjPtr epsg(int code) { return create("EPSG:" + std::to_string(code)); }

  /// Linear unit (metres per unit) of axis `index` of a CRS's coordinate system; 0 if unknown.
  double axisUnit(const PJ* crs, int index) {
    PjPtr cs(proj_crs_get_coordinate_system(ctx.get(), crs));
    if (!cs || index >= proj_cs_get_axis_count(ctx.get(), cs.get())) {
      return 0.0;
    }
    double factor = 0.0;
    proj_cs_get_axis_info(ctx.get(), cs.get(), index, nullptr, nullptr, nullptr, &factor, nullptr, nullptr, nullptr);
    return factor;
  }

  /// Unwraps a BoundCRS (WKT1 with TOWGS84) to the CRS it is bound from, for analysis only.
  PjPtr unbound(const PJ* crs) {
    if (proj_get_type(crs) == PJ_TYPE_BOUND_CRS) {
      return PjPtr(proj_get_source_crs(ctx.get(), crs));
    }
    return PjPtr(proj_clone(ctx.get(), crs));
  }

  struct Chosen {
    PjPtr op;
    bool verticalBallpark = false;
    bool horizontalBallpark = false;
    std::string name;
    double accuracyM = -1.0;
  };

  /// The best operation from `src` to EPSG:4979: operations whose grids are missing are
  /// discarded, so what remains is usable; among them, the first without any ballpark step,
  /// else the first without a ballpark vertical step, else the first.
  std::optional<Chosen> chooseOperation(const PJ* src, const PJ* dst, const std::optional<std::array<double, 4>>& aoi) {
    PJ_OPERATION_FACTORY_CONTEXT* fctx = proj_create_operation_factory_context(ctx.get(), nullptr);
    if (fctx == nullptr) {
      return std::nullopt;
    }
    proj_operation_factory_context_set_grid_availability_use(ctx.get(), fctx,
                                                             PROJ_GRID_AVAILABILITY_DISCARD_OPERATION_IF_MISSING_GRID);
    proj_operation_factory_context_set_spatial_criterion(ctx.get(), fctx, PROJ_SPATIAL_CRITERION_PARTIAL_INTERSECTION);
    if (aoi) {
      proj_operation_factory_context_set_area_of_interest(ctx.get(), fctx, (*aoi)[0], (*aoi)[1], (*aoi)[2], (*aoi)[3]);
    }
    PJ_OBJ_LIST* list = proj_create_operations(ctx.get(), src, dst, fctx);
    proj_operation_factory_context_destroy(fctx);
    if (list == nullptr) {
      return std::nullopt;
    }
    const int count = proj_list_get_count(list);
    std::optional<Chosen> best;
    int bestRank = 3;
    for (int i = 0; i < count && bestRank > 0; ++i) {
      PjPtr candidate(proj_list_get(ctx.get(), list, i));
      if (!candidate) {
        continue;
      }
      const char* rawName = proj_get_name(candidate.get());
      Chosen c;
      c.name = rawName != nullptr ? rawName : "";
      const bool ballpark = proj_coordoperation_has_ballpark_transformation(ctx.get(), candidate.get()) != 0;
      c.verticalBallpark = contains(c.name, "ballpark vertical");
      c.horizontalBallpark = ballpark && !c.verticalBallpark;
      if (contains(c.name, "ballpark geographic") || contains(c.name, "ballpark geocentric")) {
        c.horizontalBallpark = true;
      }
      const int rank = (c.verticalBallpark ? 2 : 0) + (c.horizontalBallpark ? 1 : 0);
      if (rank < bestRank) {
        c.accuracyM = proj_coordoperation_get_accuracy(ctx.get(), candidate.get());
        c.op = std::move(candidate);
        best = std::move(c);
        bestRank = rank;
      }
    }
    proj_list_destroy(list);
    if (!best) {
      return std::nullopt;
    }
    PjPtr normalised(proj_normalize_for_visualization(ctx.get(), best->op.get()));
    if (!normalised) {
      return std::nullopt;
    }
    best->op = std::move(normalised);
    return best;
  }

  /// Longitude/latitude box (degrees, west south east north) of the header bounds, through the
  /// horizontal CRS's own geographic CRS (no datum shift needed for an area of interest).
  std::optional<std::array<double, 4>> areaOfInterest(const PJ* horizontal, const CloudInfo& info) {
    if (!info.hasBounds) {
      return std::nullopt;
    }
    PjPtr geodetic(proj_crs_get_geodetic_crs(ctx.get(), horizontal));
    if (!geodetic) {
      return std::nullopt;
    }
    PjPtr raw(proj_create_crs_to_crs_from_pj(ctx.get(), horizontal, geodetic.get(), nullptr, nullptr));
    if (!raw) {
      return std::nullopt;
    }
    PjPtr conv(proj_normalize_for_visualization(ctx.get(), raw.get()));
    if (!conv) {
      return std::nullopt;
    }
    std::array<double, 4> box = {180.0, 90.0, -180.0, -90.0};
    for (int corner = 0; corner < 4; ++corner) {
      PJ_COORD c;
      c.xyzt.x = ((corner & 1) ? info.maxXyz.x() : info.minXyz.x()) * xyFactor;
      c.xyzt.y = ((corner & 2) ? info.maxXyz.y() : info.minXyz.y()) * xyFactor;
      c.xyzt.z = 0.0;
      c.xyzt.t = HUGE_VAL;
      const PJ_COORD r = proj_trans(conv.get(), PJ_FWD, c);
      if (!std::isfinite(r.lp.lam) || !std::isfinite(r.lp.phi) || std::abs(r.lp.lam) > 360.0) {
        return std::nullopt;
      }
      box[0] = std::min(box[0], r.xy.x);
      box[1] = std::min(box[1], r.xy.y);
      box[2] = std::max(box[2], r.xy.x);
      box[3] = std::max(box[3], r.xy.y);
    }
    return box;
  }

  void buildEnu(const std::string& def, const CrsOptions& options);
  void buildProj(const CloudInfo& info, const std::string& def, const std::string& sourceName,
                 const CrsOptions& options);

  /// Where errors about the source CRS point: the file (empty for --crs) and how to name the CRS.
  struct Blame {
    std::string file;
    std::string label;
  };

  /// The source CRS as given, and its horizontal and vertical parts unwrapped from BoundCRS for
  /// analysis (vertical: null when the CRS has none).
  struct SourceCrs {
    PjPtr crs;
    PjPtr base;
    PjPtr horizontal;
    PjPtr vertical;
    PjPtr horizontalBare;
    PjPtr verticalBare;
    bool projected = false;
    bool geographic2d = false;
    bool geographic3d = false;
    bool geocentric = false;
    std::string name;
  };

  /// How heights are read: the operation to EPSG:4979 and metres per z unit of its source.
  struct HeightPlan {
    HeightMode mode = HeightMode::Ellipsoidal;
    std::optional<Chosen> chosen;
    std::string text;
    double sourceZUnitM = 1.0;
  };

  SourceCrs parseSourceCrs(const std::string& def, const Blame& blame);
  /// Sets xyFactor from GeoTIFF unit keys; returns metres per z unit in the file. `vUnitM` gets
  /// the vertical CRS's unit (m), 0 without one.
  double fileZUnit(const SourceCrs& src, const CloudInfo& info, bool fileCrs, const Blame& blame, double& vUnitM);
  HeightPlan ellipsoidalHeights(const SourceCrs& src, const PJ* target, const std::optional<std::array<double, 4>>& aoi,
                                const Blame& blame);
  HeightPlan orthometricHeights(const SourceCrs& src, const PJ* target, const std::optional<std::array<double, 4>>& aoi,
                                double vUnitM, bool forced);
  void describeProj(const std::string& crsName, const std::string& sourceName, double fileZUnitM,
                    const std::string& heightText, const Chosen& chosen);

  Worker acquire() {
    {
      std::lock_guard lock(poolMutex);
      if (!pool.empty()) {
        Worker w = std::move(pool.back());
        pool.pop_back();
        return w;
      }
    }
    Worker w;
    w.ctx.reset(proj_context_create());
    if (!w.ctx) {
      throw ProcessingError("cannot create a PROJ context");
    }
    proj_log_level(w.ctx.get(), PJ_LOG_NONE);
    proj_context_set_enable_network(w.ctx.get(), 0);
    {
      std::lock_guard lock(poolMutex); // cloning reads the template operation and its context
      w.op.reset(proj_clone(w.ctx.get(), op.get()));
    }
    if (!w.op) {
      throw ProcessingError("cannot clone the PROJ operation for a worker thread");
    }
    return w;
  }

  void release(Worker w) {
    std::lock_guard lock(poolMutex);
    pool.push_back(std::move(w));
  }
};

namespace {

void logToString(void* data, int /*level*/, const char* message) {
  if (message != nullptr) {
    *static_cast<std::string*>(data) = message;
  }
}

} // namespace

void CrsTransformer::Impl::buildEnu(const std::string& def, const CrsOptions& options) {
  enu = true;
  const std::string body = def.substr(4);
  const auto parts = split(body, ',');
  std::optional<double> lat, lon, h;
  if (parts.size() == 3) {
    lat = parseDouble(parts[0]);
    lon = parseDouble(parts[1]);
    h = parseDouble(parts[2]);
  }
  if (!lat || !lon || !h || !std::isfinite(*lat) || !std::isfinite(*lon) || !std::isfinite(*h) ||
      std::abs(*lat) > 90.0 || std::abs(*lon) > 360.0) {
    throw InputError("", 0,
                     "CRS '" + def +
                         "': expected enu:LAT,LON,H with latitude -90..90 and longitude -180..180 in degrees and a "
                         "height in metres, e.g. enu:47.3769,8.5417,408");
  }
  double heightM = *h;
  std::string heightText = "ellipsoidal height (WGS84)";
  heights = HeightMode::Ellipsoidal;
  if (options.heights == HeightMode::Orthometric) {
    // The origin's height is above EGM96: add the geoid undulation at the origin.
    PjPtr geog = epsg(4326);
    PjPtr vert = epsg(kEgm96HeightCode);
    PjPtr dst = epsg(4979);
    PjPtr compound(geog && vert ? proj_create_compound_crs(ctx.get(), "WGS 84 + EGM96 height", geog.get(), vert.get())
                                : nullptr);
    std::optional<Chosen> chosen;
    if (compound && dst) {
      chosen = chooseOperation(compound.get(), dst.get(), std::nullopt);
    }
    if (!chosen || chosen->verticalBallpark) {
      throw ProcessingError("the EGM96 geoid grid (egm96_15.gtx, Debian package proj-data) is not available to PROJ; "
                            "it is needed to read the enu origin height as orthometric");
    }
    PJ_COORD c = proj_coord(*lon, *lat, *h, HUGE_VAL);
    c = proj_trans(chosen->op.get(), PJ_FWD, c);
    if (!std::isfinite(c.xyz.z)) {
      throw ProcessingError("PROJ could not apply EGM96 at the enu origin: " + projMessage());
    }
    heightM = c.xyz.z;
    heights = HeightMode::Orthometric;
    heightText = "orthometric height above EGM96 (" + formatFixed(*h, 3) + " m -> ellipsoidal " +
                 formatFixed(heightM, 3) + " m)";
    warnings.push_back("enu origin height converted from EGM96 orthometric to ellipsoidal with the EGM96 geoid "
                       "(typical error about 1 m)");
  }
  enuFrame = EnuFrame(Geodetic{*lat, *lon, heightM});
  description = "source: local ENU frame (x east, y north, z up, metres) about lat " + formatFixed(*lat, 7) + " lon " +
                formatFixed(*lon, 7) + ", origin " + heightText;
}

CrsTransformer::Impl::SourceCrs CrsTransformer::Impl::parseSourceCrs(const std::string& def, const Blame& blame) {
  SourceCrs src;
  std::string text = def;
  if (text.find("+proj=") != std::string::npos && text.find("+type=crs") == std::string::npos) {
    text += " +type=crs";
  }
  src.crs = create(text);
  if (!src.crs) {
    throw InputError(blame.file, 0,
                     blame.label + " is not a CRS PROJ knows (" + projMessage() +
                         "); expected an EPSG code such as EPSG:2154, WKT, PROJJSON or a PROJ string");
  }
  if (!proj_is_crs(src.crs.get())) {
    throw InputError(blame.file, 0, blame.label + " is not a coordinate reference system");
  }
  src.base = unbound(src.crs.get());
  if (proj_get_type(src.base.get()) == PJ_TYPE_COMPOUND_CRS) {
    PjPtr h(proj_crs_get_sub_crs(ctx.get(), src.base.get(), 0));
    PjPtr v(proj_crs_get_sub_crs(ctx.get(), src.base.get(), 1));
    if (!h || !v) {
      throw InputError(blame.file, 0,
                       blame.label + " is a compound CRS PROJ cannot split into horizontal and vertical parts");
    }
    src.horizontal = std::move(h);
    src.vertical = std::move(v);
  } else {
    src.horizontal = PjPtr(proj_clone(ctx.get(), src.base.get()));
  }
  src.horizontalBare = unbound(src.horizontal.get());
  src.verticalBare = src.vertical ? unbound(src.vertical.get()) : nullptr;
  const PJ_TYPE hType = proj_get_type(src.horizontalBare.get());
  src.projected = hType == PJ_TYPE_PROJECTED_CRS;
  src.geographic2d = hType == PJ_TYPE_GEOGRAPHIC_2D_CRS;
  src.geographic3d = hType == PJ_TYPE_GEOGRAPHIC_3D_CRS;
  src.geocentric = hType == PJ_TYPE_GEOCENTRIC_CRS;
  if (!src.projected && !src.geographic2d && !src.geographic3d && !src.geocentric) {
    throw InputError(blame.file, 0,
                     blame.label + " is a " + typeName(hType) +
                         " CRS; gnssray needs a projected, geographic or geocentric CRS (or --crs enu:LAT,LON,H for a "
                         "local frame)");
  }
  if (src.vertical && proj_get_type(src.verticalBare.get()) != PJ_TYPE_VERTICAL_CRS) {
    throw InputError(blame.file, 0, blame.label + ": the second part of the compound CRS is not a vertical CRS");
  }
  const char* crsNameRaw = proj_get_name(src.base.get());
  src.name = crsNameRaw != nullptr ? crsNameRaw : def;
  return src;
}

double CrsTransformer::Impl::fileZUnit(const SourceCrs& src, const CloudInfo& info, bool fileCrs, const Blame& blame,
                                       double& vUnitM) {
  // Horizontal: the CRS's own unit; GeoTIFF unit keys override it (x, y pre-scaled).
  const double hUnitM = src.projected ? axisUnit(src.horizontalBare.get(), 0) : 1.0;
  if (src.projected && !(hUnitM > 0.0)) {
    throw InputError(blame.file, 0, blame.label + ": cannot determine the linear unit of its axes");
  }
  // Units the file declares with its own CRS (GeoTIFF unit keys), in metres per unit; 0 when not
  // declared or when the CRS is the user's override.
  const double declaredH =
      fileCrs ? unitCodeToMetre(info.horizontalUnitCode, file, "ProjLinearUnitsGeoKey (3076)").value_or(0.0) : 0.0;
  const double declaredV =
      fileCrs ? unitCodeToMetre(info.verticalUnitCode, file, "VerticalUnitsGeoKey (4099)").value_or(0.0) : 0.0;
  if (src.projected && declaredH > 0.0 && std::abs(declaredH - hUnitM) > 1e-12) {
    xyFactor = declaredH / hUnitM;
    warnings.push_back("GeoTIFF key ProjLinearUnitsGeoKey declares x, y in " + formatFixed(declaredH, 9) +
                       " m units while " + src.name + " uses " + formatFixed(hUnitM, 9) +
                       " m; the declared unit is applied");
  }
  vUnitM = src.verticalBare ? axisUnit(src.verticalBare.get(), 0) : 0.0;
  if (src.verticalBare && !(vUnitM > 0.0)) {
    throw InputError(blame.file, 0, blame.label + ": cannot determine the unit of its vertical axis");
  }
  if (declaredV > 0.0) {
    return declaredV;
  }
  if (src.verticalBare) {
    return vUnitM;
  }
  if (src.projected) {
    return declaredH > 0.0 ? declaredH : hUnitM; // LAS convention: z in the horizontal unit
  }
  if (src.geographic3d) {
    return axisUnit(src.horizontalBare.get(), 2);
  }
  return 1.0;
}

CrsTransformer::Impl::HeightPlan
CrsTransformer::Impl::ellipsoidalHeights(const SourceCrs& src, const PJ* target,
                                         const std::optional<std::array<double, 4>>& aoi, const Blame& blame) {
  HeightPlan plan;
  plan.mode = HeightMode::Ellipsoidal;
  PjPtr src3d = src.geographic3d ? PjPtr(proj_clone(ctx.get(), src.horizontal.get()))
                                 : PjPtr(proj_crs_promote_to_3D(ctx.get(), nullptr, src.horizontal.get()));
  if (!src3d) {
    throw InputError(blame.file, 0,
                     blame.label + ": PROJ cannot make a 3D CRS of it for ellipsoidal heights (" + projMessage() + ")");
  }
  plan.sourceZUnitM = axisUnit(src3d.get(), 2);
  if (!(plan.sourceZUnitM > 0.0)) {
    plan.sourceZUnitM = 1.0;
  }
  plan.chosen = chooseOperation(src3d.get(), target, aoi);
  plan.text = "ellipsoidal (z above the ellipsoid of the CRS's datum)";
  return plan;
}

CrsTransformer::Impl::HeightPlan
CrsTransformer::Impl::orthometricHeights(const SourceCrs& src, const PJ* target,
                                         const std::optional<std::array<double, 4>>& aoi, double vUnitM, bool forced) {
  HeightPlan plan;
  plan.mode = HeightMode::Orthometric;
  if (src.vertical) {
    plan.chosen = chooseOperation(src.crs.get(), target, aoi);
    const char* vNameRaw = proj_get_name(src.verticalBare.get());
    const std::string vName = vNameRaw != nullptr ? vNameRaw : "the vertical CRS";
    if (plan.chosen && !plan.chosen->verticalBallpark) {
      plan.sourceZUnitM = vUnitM;
      plan.text = "orthometric (" + vName + ", through PROJ's geoid model for it)";
      return plan;
    }
    warnings.push_back("PROJ has no installed geoid model for " + vName +
                       ": its only transformation is a ballpark one that would take the heights as ellipsoidal; "
                       "heights are converted with the EGM96 geoid instead (egm96_15.gtx; typical error about "
                       "1 m, several metres in mountains)");
  } else if (forced || src.projected) {
    warnings.push_back(src.name +
                       " has no vertical datum: z is taken as an orthometric height and converted with the EGM96 "
                       "geoid (egm96_15.gtx; typical error about 1 m against the national geoid, several metres in "
                       "mountains). Use ellipsoidal heights if z is above the ellipsoid, or a compound CRS with the "
                       "survey's vertical datum (e.g. EPSG:2154+5720)");
  }
  PjPtr h2d = src.geographic3d ? PjPtr(proj_crs_demote_to_2D(ctx.get(), nullptr, src.horizontal.get()))
                               : PjPtr(proj_clone(ctx.get(), src.horizontal.get()));
  PjPtr egm = epsg(kEgm96HeightCode);
  PjPtr compound(h2d && egm
                     ? proj_create_compound_crs(ctx.get(), (src.name + " + EGM96 height").c_str(), h2d.get(), egm.get())
                     : nullptr);
  if (!compound) {
    throw ProcessingError("PROJ cannot combine " + src.name + " with EGM96 height: " + projMessage());
  }
  plan.chosen = chooseOperation(compound.get(), target, aoi);
  if (!plan.chosen || plan.chosen->verticalBallpark) {
    throw ProcessingError(
        "the EGM96 geoid grid (egm96_15.gtx or us_nga_egm96_15.tif, Debian package proj-data) is not available to "
        "PROJ, so orthometric heights cannot be converted; install it, or read the heights as ellipsoidal");
  }
  plan.sourceZUnitM = 1.0;
  plan.text = "orthometric, converted with the EGM96 geoid (fallback)";
  return plan;
}

void CrsTransformer::Impl::describeProj(const std::string& crsName, const std::string& sourceName, double fileZUnitM,
                                        const std::string& heightText, const Chosen& chosen) {
  description = "source CRS: " + crsName + " (" + sourceName + ")";
  if (xyFactor != 1.0) {
    description += "; x, y scaled by " + formatFixed(xyFactor, 9) + " to the CRS unit";
  }
  if (zFactor != 1.0) {
    description += "; z scaled by " + formatFixed(zFactor, 9) + " (" + formatFixed(fileZUnitM, 9) + " m per file unit)";
  }
  description += "; heights: " + heightText + "; operation: " + chosen.name;
  if (chosen.accuracyM >= 0.0) {
    description += " (accuracy " + formatFixed(chosen.accuracyM, 2) + " m)";
  }
}

void CrsTransformer::Impl::buildProj(const CloudInfo& info, const std::string& def, const std::string& sourceName,
                                     const CrsOptions& options) {
  const bool fromFile = options.crsOverride.empty();
  const Blame blame{fromFile ? file : "", fromFile ? "the file's CRS (" + sourceName + ", '" + shortened(def) + "')"
                                                   : "CRS '" + shortened(def) + "'"};
  const SourceCrs src = parseSourceCrs(def, blame);
  double vUnitM = 0.0;
  double fileZUnitM = fileZUnit(src, info, fromFile, blame, vUnitM);

  PjPtr target = epsg(4979);
  if (!target) {
    throw ProcessingError("PROJ does not know EPSG:4979 (WGS 84 geographic 3D): " + projMessage() +
                          "; is proj.db installed?");
  }
  const auto aoi = (src.projected || src.geographic2d || src.geographic3d) ? areaOfInterest(src.horizontal.get(), info)
                                                                           : std::nullopt;
  HeightMode mode = options.heights;
  if (mode == HeightMode::Auto) {
    mode = (src.vertical || src.projected) ? HeightMode::Orthometric : HeightMode::Ellipsoidal;
  }
  HeightPlan plan;
  if (src.geocentric) {
    plan.chosen = chooseOperation(src.crs.get(), target.get(), std::nullopt);
    plan.mode = HeightMode::Ellipsoidal;
    plan.text = "geocentric coordinates (no heights to interpret)";
    fileZUnitM = plan.sourceZUnitM = 1.0;
  } else if (mode == HeightMode::Ellipsoidal) {
    plan = ellipsoidalHeights(src, target.get(), aoi, blame);
  } else {
    plan = orthometricHeights(src, target.get(), aoi, vUnitM, options.heights == HeightMode::Orthometric);
  }
  if (!plan.chosen) {
    throw InputError(blame.file, 0,
                     blame.label + ": PROJ finds no transformation from it to WGS 84 (" + projMessage() + ")");
  }
  if (plan.chosen->horizontalBallpark) {
    warnings.push_back("PROJ knows no datum transformation from " + src.name +
                       " to WGS 84 with its installed grids; a ballpark (null) datum shift is used, which can be off "
                       "by a few metres");
  }
  zFactor = fileZUnitM / plan.sourceZUnitM;
  heights = plan.mode;
  op = std::move(plan.chosen->op);
  describeProj(src.name, sourceName, fileZUnitM, plan.text, *plan.chosen);
}

CrsTransformer::CrsTransformer(const CloudInfo& info, const CrsOptions& options) : m_impl(std::make_unique<Impl>()) {
  Impl& d = *m_impl;
  d.file = info.path.string();
  std::string def = options.crsOverride;
  std::string sourceName = "--crs";
  if (def.empty()) {
    def = info.crsWkt;
    sourceName = info.crsSource.empty() ? "file" : info.crsSource;
  }
  if (trim(def).empty()) {
    throw InputError(d.file, 0,
                     "has no CRS: the file declares none (no usable OGC WKT or GeoTIFF VLR) and none was given. Fix "
                     "it with a CRS in the file (e.g. write one with PDAL or LAStools), or pass --crs EPSG:<code> "
                     "(e.g. --crs EPSG:2056) or --crs enu:LAT,LON,H for a local metric frame about a WGS84 origin");
  }
  for (const auto& note : info.notes) {
    d.warnings.push_back(note);
  }
  if (toLower(trim(def).substr(0, 4)) == "enu:") {
    d.ctx.reset(proj_context_create());
    proj_log_func(d.ctx.get(), &d.lastLog, &logToString);
    proj_context_set_enable_network(d.ctx.get(), 0);
    d.buildEnu(std::string(trim(def)), options);
    return;
  }
  d.ctx.reset(proj_context_create());
  if (!d.ctx) {
    throw ProcessingError("cannot create a PROJ context");
  }
  proj_log_func(d.ctx.get(), &d.lastLog, &logToString);
  proj_context_set_enable_network(d.ctx.get(), 0);
  d.buildProj(info, def, sourceName, options);
}

CrsTransformer::~CrsTransformer() = default;
CrsTransformer::CrsTransformer(CrsTransformer&&) noexcept = default;
CrsTransformer& CrsTransformer::operator=(CrsTransformer&&) noexcept = default;

void CrsTransformer::toEcef(std::span<const LidarPoint> points, std::span<Eigen::Vector3d> ecef,
                            std::uint64_t firstRecord) const {
  if (points.size() != ecef.size()) {
    throw ProcessingError("CrsTransformer::toEcef: " + std::to_string(points.size()) + " points but room for " +
                          std::to_string(ecef.size()));
  }
  // Each point is converted on its own, so chunks on the TBB workers (each with its own PROJ
  // worker) give the same positions. Of the chunks that fail, the first in the file is reported.
  constexpr std::size_t kChunk = std::size_t{1} << 16;
  if (points.size() <= kChunk) {
    toEcefInOrder(points, ecef, firstRecord);
    return;
  }
  const std::size_t chunks = (points.size() + kChunk - 1) / kChunk;
  std::vector<std::exception_ptr> errors(chunks);
  // Isolated: a caller inside a TBB task (voxelize's pipeline) must not be handed other work of
  // its own, which could reuse the buffers this call writes into, while it waits for the chunks.
  tbb::this_task_arena::isolate([&] {
    tbb::parallel_for(std::size_t{0}, chunks, [&](std::size_t c) {
      const std::size_t first = c * kChunk, count = std::min(kChunk, points.size() - first);
      try {
        toEcefInOrder(points.subspan(first, count), ecef.subspan(first, count), firstRecord + first);
      } catch (...) {
        errors[c] = std::current_exception();
      }
    });
  });
  for (const auto& e : errors) {
    if (e) {
      std::rethrow_exception(e);
    }
  }
}

void CrsTransformer::toEcefInOrder(std::span<const LidarPoint> points, std::span<Eigen::Vector3d> ecef,
                                   std::uint64_t firstRecord) const {
  const Impl& d = *m_impl;
  auto badPoint = [&](std::size_t i, const std::string& what) {
    const LidarPoint& p = points[i];
    return InputError(d.file, 0,
                      "point record " + std::to_string(firstRecord + i + 1) + " (" + formatFixed(p.x, 3) + ", " +
                          formatFixed(p.y, 3) + ", " + formatFixed(p.z, 3) + ") " + what);
  };
  for (std::size_t i = 0; i < points.size(); ++i) {
    const LidarPoint& p = points[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
      throw badPoint(i, "has a NaN or infinite coordinate");
    }
    ecef[i] = Eigen::Vector3d(p.x * d.xyFactor, p.y * d.xyFactor, p.z * d.zFactor);
  }
  if (points.empty()) {
    return;
  }
  if (d.enu) {
    for (auto& v : ecef) {
      v = d.enuFrame.toEcef(v);
    }
    return;
  }
  Worker w = m_impl->acquire();
  constexpr auto stride = sizeof(Eigen::Vector3d);
  static_assert(sizeof(Eigen::Vector3d) == 3 * sizeof(double));
  double* base = ecef.data()->data();
  proj_trans_generic(w.op.get(), PJ_FWD, base, stride, ecef.size(), base + 1, stride, ecef.size(), base + 2, stride,
                     ecef.size(), nullptr, 0, 0);
  m_impl->release(std::move(w));
  for (std::size_t i = 0; i < ecef.size(); ++i) {
    const Eigen::Vector3d& llh = ecef[i];
    if (!std::isfinite(llh.x()) || !std::isfinite(llh.y()) || !std::isfinite(llh.z()) ||
        std::abs(llh.y()) > 90.0 + 1e-9) {
      throw badPoint(i, "cannot be transformed to WGS 84 (outside the CRS's domain, or outside a grid it needs)");
    }
    ecef[i] = geodeticToEcef(Geodetic{llh.y(), llh.x(), llh.z()});
  }
}

void CrsTransformer::fromEcef(std::span<const Eigen::Vector3d> ecef, std::span<Eigen::Vector3d> fileXyz) const {
  const Impl& d = *m_impl;
  if (ecef.size() != fileXyz.size()) {
    throw ProcessingError("CrsTransformer::fromEcef: " + std::to_string(ecef.size()) + " points but room for " +
                          std::to_string(fileXyz.size()));
  }
  for (std::size_t i = 0; i < ecef.size(); ++i) {
    if (!ecef[i].allFinite()) throw ProcessingError("CrsTransformer::fromEcef: a NaN or infinite ECEF position");
    if (d.enu) {
      fileXyz[i] = d.enuFrame.toEnu(ecef[i]);
    } else {
      const Geodetic g = ecefToGeodetic(ecef[i]);
      fileXyz[i] = Eigen::Vector3d(g.lonDeg, g.latDeg, g.heightM); // the normalised operation's target order
    }
  }
  if (!d.enu && !ecef.empty()) {
    Worker w = m_impl->acquire();
    constexpr auto stride = sizeof(Eigen::Vector3d);
    double* base = fileXyz.data()->data();
    proj_trans_generic(w.op.get(), PJ_INV, base, stride, fileXyz.size(), base + 1, stride, fileXyz.size(), base + 2,
                       stride, fileXyz.size(), nullptr, 0, 0);
    m_impl->release(std::move(w));
  }
  for (std::size_t i = 0; i < fileXyz.size(); ++i) {
    Eigen::Vector3d& p = fileXyz[i];
    if (!p.allFinite()) {
      const Geodetic g = ecefToGeodetic(ecef[i]);
      throw ProcessingError("latitude " + formatFixed(g.latDeg, 7) + ", longitude " + formatFixed(g.lonDeg, 7) +
                            ", height " + formatFixed(g.heightM, 3) + " m cannot be transformed to " +
                            (d.file.empty() ? std::string("the source CRS") : "the CRS of " + d.file) +
                            " (outside the CRS's domain, or outside a grid it needs)");
    }
    p = Eigen::Vector3d(p.x() / d.xyFactor, p.y() / d.xyFactor, p.z() / d.zFactor);
  }
}

std::string CrsTransformer::description() const { return m_impl->description; }

const std::vector<std::string>& CrsTransformer::warnings() const { return m_impl->warnings; }

HeightMode CrsTransformer::heights() const { return m_impl->heights; }

namespace {

/// A PROJ context for one-off CRS questions, closed when it goes.
struct QueryContext {
  CtxPtr ctx{proj_context_create()};
  QueryContext() {
    if (!ctx) throw ProcessingError("cannot create a PROJ context");
    proj_log_level(ctx.get(), PJ_LOG_NONE);
    proj_context_set_enable_network(ctx.get(), 0);
  }
  PjPtr crs(const std::string& def) const {
    std::string text = def;
    if (text.find("+proj=") != std::string::npos && text.find("+type=crs") == std::string::npos) text += " +type=crs";
    PjPtr p(proj_create(ctx.get(), text.c_str()));
    if (!p || !proj_is_crs(p.get())) {
      throw InputError("", 0, "CRS '" + shortened(def) + "' is not a CRS PROJ knows");
    }
    if (proj_get_type(p.get()) == PJ_TYPE_BOUND_CRS) return PjPtr(proj_get_source_crs(ctx.get(), p.get()));
    return p;
  }
  /// "EPSG:n" when the object carries an EPSG id, else its WKT2.
  std::string definition(const PJ* p) const {
    const char* auth = proj_get_id_auth_name(p, 0);
    const char* code = proj_get_id_code(p, 0);
    if (auth && code && std::string(auth) == "EPSG") return std::string("EPSG:") + code;
    const char* wkt = proj_as_wkt(ctx.get(), p, PJ_WKT2_2019, nullptr);
    return wkt ? wkt : "";
  }
};

bool isEpsgCode(const std::string& s) {
  if (s.size() <= 5 || s.compare(0, 5, "EPSG:") != 0) return false;
  return std::all_of(s.begin() + 5, s.end(), [](char c) { return std::isdigit(static_cast<unsigned char>(c)); });
}

} // namespace

CrsSummary describeCrs(const std::string& definition) {
  const QueryContext q;
  const PjPtr crs = q.crs(definition);
  CrsSummary out;
  if (const char* name = proj_get_name(crs.get())) out.name = name;
  PjPtr horizontal;
  if (proj_get_type(crs.get()) == PJ_TYPE_COMPOUND_CRS) {
    horizontal.reset(proj_crs_get_sub_crs(q.ctx.get(), crs.get(), 0));
    PjPtr vertical(proj_crs_get_sub_crs(q.ctx.get(), crs.get(), 1));
    if (vertical) out.vertical = q.definition(vertical.get());
  } else if (proj_get_type(crs.get()) == PJ_TYPE_VERTICAL_CRS) {
    out.vertical = q.definition(crs.get());
  } else {
    horizontal.reset(proj_clone(q.ctx.get(), crs.get()));
  }
  if (horizontal) {
    if (proj_get_type(horizontal.get()) == PJ_TYPE_BOUND_CRS) {
      horizontal.reset(proj_get_source_crs(q.ctx.get(), horizontal.get()));
    }
    const PJ_TYPE t = proj_get_type(horizontal.get());
    out.geographic = t == PJ_TYPE_GEOGRAPHIC_2D_CRS || t == PJ_TYPE_GEOGRAPHIC_3D_CRS;
    out.horizontal = q.definition(horizontal.get());
  }
  return out;
}

std::string compoundCrs(const std::string& horizontal, const std::string& vertical) {
  if (isEpsgCode(horizontal) && isEpsgCode(vertical)) return horizontal + "+" + vertical.substr(5);
  const QueryContext q;
  const PjPtr h = q.crs(horizontal);
  const PjPtr v = q.crs(vertical);
  const std::string name = std::string(proj_get_name(h.get()) ? proj_get_name(h.get()) : "") + " + " +
                           (proj_get_name(v.get()) ? proj_get_name(v.get()) : "");
  PjPtr c(proj_create_compound_crs(q.ctx.get(), name.c_str(), h.get(), v.get()));
  if (!c)
    throw InputError("", 0,
                     "PROJ cannot combine CRS '" + shortened(horizontal) + "' with '" + shortened(vertical) + "'");
  return q.definition(c.get());
}

} // namespace gnssray

// The GDAL C API table, loaded with dlopen on first use.
#include "raster/gdal_api.hpp"

#include "gnssray/core/error.hpp"

#include <dlfcn.h>

#include <cstring>
#include <type_traits>

namespace gnssray {

namespace {

GdalApi loadGdal() {
  void* lib = dlopen(GNSSRAY_GDAL_SONAME, RTLD_NOW | RTLD_LOCAL);
  if (!lib) {
    throw ProcessingError(std::string("GDAL (") + GNSSRAY_GDAL_SONAME + "), which cannot be loaded: " + dlerror());
  }
  GdalApi g;
  const auto bind = [&](auto& fn, const char* name) {
    fn = reinterpret_cast<std::remove_reference_t<decltype(fn)>>(dlsym(lib, name));
    if (!fn) throw ProcessingError(std::string("GDAL (") + GNSSRAY_GDAL_SONAME + "), which has no " + name);
  };
  bind(g.allRegister, "GDALAllRegister");
  bind(g.driverByName, "GDALGetDriverByName");
  bind(g.create, "GDALCreate");
  bind(g.openEx, "GDALOpenEx");
  bind(g.close, "GDALClose");
  bind(g.datasetDriver, "GDALGetDatasetDriver");
  bind(g.driverShortName, "GDALGetDriverShortName");
  bind(g.getMetadataItem, "GDALGetMetadataItem");
  bind(g.setMetadataItem, "GDALSetMetadataItem");
  bind(g.setDescription, "GDALSetDescription");
  bind(g.setGeoTransform, "GDALSetGeoTransform");
  bind(g.getGeoTransform, "GDALGetGeoTransform");
  bind(g.setProjection, "GDALSetProjection");
  bind(g.getSpatialRef, "GDALGetSpatialRef");
  bind(g.rasterXSize, "GDALGetRasterXSize");
  bind(g.rasterYSize, "GDALGetRasterYSize");
  bind(g.rasterCount, "GDALGetRasterCount");
  bind(g.rasterBand, "GDALGetRasterBand");
  bind(g.setNoData, "GDALSetRasterNoDataValue");
  bind(g.getNoData, "GDALGetRasterNoDataValue");
  bind(g.getScale, "GDALGetRasterScale");
  bind(g.getOffset, "GDALGetRasterOffset");
  bind(g.rasterIo, "GDALRasterIO");
  bind(g.layerCount, "GDALDatasetGetLayerCount");
  bind(g.layer, "GDALDatasetGetLayer");
  bind(g.layerName, "OGR_L_GetName");
  bind(g.layerSrs, "OGR_L_GetSpatialRef");
  bind(g.layerFidColumn, "OGR_L_GetFIDColumn");
  bind(g.layerFeatureCount, "OGR_L_GetFeatureCount");
  bind(g.resetReading, "OGR_L_ResetReading");
  bind(g.nextFeature, "OGR_L_GetNextFeature");
  bind(g.destroyFeature, "OGR_F_Destroy");
  bind(g.featureFid, "OGR_F_GetFID");
  bind(g.featureGeometry, "OGR_F_GetGeometryRef");
  bind(g.fieldCount, "OGR_F_GetFieldCount");
  bind(g.fieldDefn, "OGR_F_GetFieldDefnRef");
  bind(g.fieldSetAndNotNull, "OGR_F_IsFieldSetAndNotNull");
  bind(g.fieldAsString, "OGR_F_GetFieldAsString");
  bind(g.fieldAsDouble, "OGR_F_GetFieldAsDouble");
  bind(g.fieldName, "OGR_Fld_GetNameRef");
  bind(g.fieldType, "OGR_Fld_GetType");
  bind(g.geometryType, "OGR_G_GetGeometryType");
  bind(g.geometryCount, "OGR_G_GetGeometryCount");
  bind(g.geometryRef, "OGR_G_GetGeometryRef");
  bind(g.pointCount, "OGR_G_GetPointCount");
  bind(g.point, "OGR_G_GetPoint");
  bind(g.coordinateDimension, "OGR_G_GetCoordinateDimension");
  bind(g.flattenType, "OGR_GT_Flatten");
  bind(g.newSrs, "OSRNewSpatialReference");
  bind(g.importEpsg, "OSRImportFromEPSG");
  bind(g.exportWkt, "OSRExportToWkt");
  bind(g.exportWktEx, "OSRExportToWktEx");
  bind(g.srsName, "OSRGetName");
  bind(g.authorityName, "OSRGetAuthorityName");
  bind(g.authorityCode, "OSRGetAuthorityCode");
  bind(g.setAxisMapping, "OSRSetAxisMappingStrategy");
  bind(g.destroySrs, "OSRDestroySpatialReference");
  bind(g.newTransform, "OCTNewCoordinateTransformation");
  bind(g.transform, "OCTTransform");
  bind(g.destroyTransform, "OCTDestroyCoordinateTransformation");
  bind(g.free, "VSIFree");
  bind(g.lastError, "CPLGetLastErrorMsg");
  bind(g.lastErrorType, "CPLGetLastErrorType");
  bind(g.errorReset, "CPLErrorReset");
  bind(g.pushErrorHandler, "CPLPushErrorHandler");
  bind(g.popErrorHandler, "CPLPopErrorHandler");
  bind(g.quietHandler, "CPLQuietErrorHandler");
  g.allRegister();
  return g;
}

} // namespace

const GdalApi& gdalApi(const char* purpose) {
  // Loaded once; a failure is remembered and reported to every caller with what it needed GDAL for.
  static std::string failure;
  static const GdalApi loaded = [] {
    try {
      return loadGdal();
    } catch (const ProcessingError& e) {
      failure = e.what();
      return GdalApi{};
    }
  }();
  if (!loaded.allRegister) throw ProcessingError(std::string(purpose) + " needs " + failure);
  return loaded;
}

std::string gdalLastError(const GdalApi& api) {
  const char* m = api.lastError();
  return m && *m ? std::string(m) : std::string("unknown GDAL error");
}

std::string srsDefinition(const GdalApi& api, OGRSpatialReferenceH srs) {
  if (!srs) return "";
  const char* authority = api.authorityName(srs, nullptr);
  const char* code = api.authorityCode(srs, nullptr);
  if (authority && code && std::strcmp(authority, "EPSG") == 0) return std::string("EPSG:") + code;
  const char* const options[] = {"FORMAT=WKT2_2019", nullptr};
  char* wkt = nullptr;
  std::string out;
  if (api.exportWktEx(srs, &wkt, options) == OGRERR_NONE && wkt) out = wkt;
  api.free(wkt);
  return out;
}

} // namespace gnssray

#pragma once
// GDAL's C API as the raster module uses it: loaded with dlopen on first use (cmake/gdal.cmake
// says why it is not linked), one table of function pointers shared by the GeoTIFF writer, the
// raster reader and the OGR vector reader. Private to the module: GDAL types never leave it.
#include <cpl_conv.h>
#include <cpl_error.h>
#include <gdal.h>
#include <ogr_api.h>
#include <ogr_srs_api.h>

#include <string>

namespace gnssray {

struct GdalApi {
  // Datasets and drivers.
  decltype(&GDALAllRegister) allRegister = nullptr;
  decltype(&GDALGetDriverByName) driverByName = nullptr;
  decltype(&GDALCreate) create = nullptr;
  decltype(&GDALOpenEx) openEx = nullptr;
  decltype(&GDALClose) close = nullptr;
  decltype(&GDALGetDatasetDriver) datasetDriver = nullptr;
  decltype(&GDALGetDriverShortName) driverShortName = nullptr;
  decltype(&GDALGetMetadataItem) getMetadataItem = nullptr;
  decltype(&GDALSetMetadataItem) setMetadataItem = nullptr;
  decltype(&GDALSetDescription) setDescription = nullptr;
  // Rasters.
  decltype(&GDALSetGeoTransform) setGeoTransform = nullptr;
  decltype(&GDALGetGeoTransform) getGeoTransform = nullptr;
  decltype(&GDALSetProjection) setProjection = nullptr;
  decltype(&GDALGetSpatialRef) getSpatialRef = nullptr;
  decltype(&GDALGetRasterXSize) rasterXSize = nullptr;
  decltype(&GDALGetRasterYSize) rasterYSize = nullptr;
  decltype(&GDALGetRasterCount) rasterCount = nullptr;
  decltype(&GDALGetRasterBand) rasterBand = nullptr;
  decltype(&GDALSetRasterNoDataValue) setNoData = nullptr;
  decltype(&GDALGetRasterNoDataValue) getNoData = nullptr;
  decltype(&GDALGetRasterScale) getScale = nullptr;
  decltype(&GDALGetRasterOffset) getOffset = nullptr;
  decltype(&GDALRasterIO) rasterIo = nullptr;
  // Vector layers and features (OGR).
  decltype(&GDALDatasetGetLayerCount) layerCount = nullptr;
  decltype(&GDALDatasetGetLayer) layer = nullptr;
  decltype(&OGR_L_GetName) layerName = nullptr;
  decltype(&OGR_L_GetSpatialRef) layerSrs = nullptr;
  decltype(&OGR_L_GetFIDColumn) layerFidColumn = nullptr;
  decltype(&OGR_L_GetFeatureCount) layerFeatureCount = nullptr;
  decltype(&OGR_L_ResetReading) resetReading = nullptr;
  decltype(&OGR_L_GetNextFeature) nextFeature = nullptr;
  decltype(&OGR_F_Destroy) destroyFeature = nullptr;
  decltype(&OGR_F_GetFID) featureFid = nullptr;
  decltype(&OGR_F_GetGeometryRef) featureGeometry = nullptr;
  decltype(&OGR_F_GetFieldCount) fieldCount = nullptr;
  decltype(&OGR_F_GetFieldDefnRef) fieldDefn = nullptr;
  decltype(&OGR_F_IsFieldSetAndNotNull) fieldSetAndNotNull = nullptr;
  decltype(&OGR_F_GetFieldAsString) fieldAsString = nullptr;
  decltype(&OGR_F_GetFieldAsDouble) fieldAsDouble = nullptr;
  decltype(&OGR_Fld_GetNameRef) fieldName = nullptr;
  decltype(&OGR_Fld_GetType) fieldType = nullptr;
  decltype(&OGR_G_GetGeometryType) geometryType = nullptr;
  decltype(&OGR_G_GetGeometryCount) geometryCount = nullptr;
  decltype(&OGR_G_GetGeometryRef) geometryRef = nullptr;
  decltype(&OGR_G_GetPointCount) pointCount = nullptr;
  decltype(&OGR_G_GetPoint) point = nullptr;
  decltype(&OGR_G_GetCoordinateDimension) coordinateDimension = nullptr;
  decltype(&OGR_GT_Flatten) flattenType = nullptr;
  // Spatial references and coordinate transformations (OSR, through PROJ).
  decltype(&OSRNewSpatialReference) newSrs = nullptr;
  decltype(&OSRImportFromEPSG) importEpsg = nullptr;
  decltype(&OSRExportToWkt) exportWkt = nullptr;
  decltype(&OSRExportToWktEx) exportWktEx = nullptr;
  decltype(&OSRGetName) srsName = nullptr;
  decltype(&OSRGetAuthorityName) authorityName = nullptr;
  decltype(&OSRGetAuthorityCode) authorityCode = nullptr;
  decltype(&OSRSetAxisMappingStrategy) setAxisMapping = nullptr;
  decltype(&OSRDestroySpatialReference) destroySrs = nullptr;
  decltype(&OCTNewCoordinateTransformation) newTransform = nullptr;
  decltype(&OCTTransform) transform = nullptr;
  decltype(&OCTDestroyCoordinateTransformation) destroyTransform = nullptr;
  // Memory and errors.
  decltype(&VSIFree) free = nullptr;
  decltype(&CPLGetLastErrorMsg) lastError = nullptr;
  decltype(&CPLGetLastErrorType) lastErrorType = nullptr;
  decltype(&CPLErrorReset) errorReset = nullptr;
  decltype(&CPLPushErrorHandler) pushErrorHandler = nullptr;
  decltype(&CPLPopErrorHandler) popErrorHandler = nullptr;
  CPLErrorHandler quietHandler = nullptr;
};

/// The API, loaded (and every driver registered) on the first call. Throws ProcessingError
/// naming the library when it cannot be loaded or lacks a function; `purpose` says what needed
/// it ("GeoTIFF output", "reading vector files", ...).
const GdalApi& gdalApi(const char* purpose);

/// GDAL's messages kept off stderr while it lives (this thread's handler stack): the library
/// never prints, and every failure is reported by the exception with GDAL's last message.
class QuietGdalErrors {
public:
  explicit QuietGdalErrors(const GdalApi& api) : m_api(api) { m_api.pushErrorHandler(m_api.quietHandler); }
  ~QuietGdalErrors() { m_api.popErrorHandler(); }
  QuietGdalErrors(const QuietGdalErrors&) = delete;
  QuietGdalErrors& operator=(const QuietGdalErrors&) = delete;

private:
  const GdalApi& m_api;
};

/// The last GDAL message, or "unknown GDAL error" when there is none.
std::string gdalLastError(const GdalApi& api);

/// A spatial reference as text PROJ accepts: "EPSG:n" when it is identified by an EPSG code (a
/// compound CRS of two codes as "EPSG:h+v"), else its WKT2; "" for nullptr.
std::string srsDefinition(const GdalApi& api, OGRSpatialReferenceH srs);

} // namespace gnssray

// The offline basemap: GET /api/v1/basemaps (viewer: the tile sets, for the app) and the
// tiles themselves, GET /tiles/{z}/{x}/{y} (the first set that has the tile) and
// GET /tiles/{basemap}/{z}/{x}/{y} (one set), XYZ as web maps ask them, public like the app's
// own files. A tile answers with its format's media type (image/png, image/jpeg,
// image/webp), `Cache-Control: public, max-age=86400` and a strong ETag of its bytes (an
// If-None-Match with it answers 304); a tile outside every set, or coordinates that are not
// integers within the zoom level, is 404.
#pragma once

#include <memory>

#include "api/routes/basemap_service.h"
#include "api/routes/router.h"

namespace unisat::api {

inline constexpr const char* kTileCacheControl = "public, max-age=86400";

void add_basemap_routes(Router& router, std::shared_ptr<const BasemapService> basemaps);

/// image/png, image/jpeg or image/webp.
std::string tile_media_type(const std::string& format);

}  // namespace unisat::api

# The browser app, built from web/src with esbuild (web/build.mjs) into <build>/web, where
# `unisat serve` finds it by default. npm packages come from web/package-lock.json, installed
# by scripts/setup.sh (its stamp file makes a lock change rebuild the app).
find_program(UNISAT_NODE node REQUIRED)
file(GLOB_RECURSE _web_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/*")
set(UNISAT_WEB_ROOT "${PROJECT_BINARY_DIR}/web" CACHE INTERNAL "the built browser app")
add_custom_command(
  OUTPUT "${UNISAT_WEB_ROOT}/index.html" "${UNISAT_WEB_ROOT}/app.js" "${UNISAT_WEB_ROOT}/app.css"
  COMMAND "${UNISAT_NODE}" "${CMAKE_CURRENT_SOURCE_DIR}/build.mjs" "${UNISAT_WEB_ROOT}"
  DEPENDS ${_web_sources} "${CMAKE_CURRENT_SOURCE_DIR}/build.mjs" "${CMAKE_CURRENT_SOURCE_DIR}/package-lock.json"
  WORKING_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}"
  COMMENT "Building the browser app into ${UNISAT_WEB_ROOT}"
  VERBATIM)
add_custom_target(web_app ALL DEPENDS "${UNISAT_WEB_ROOT}/index.html")

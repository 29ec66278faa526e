# The SQLite mission store (db/store.h: opened in store.cpp; missions, ticks, the history read
# back and retention in store_missions.cpp, store_ticks.cpp, store_history.cpp,
# store_retention.cpp) and its integrity check (db/integrity.h). Depends on SQLite and zstd (and spdlog for logging) only: not
# on the engine, the api or the server.
find_package(SQLite3 REQUIRED)
find_package(zstd REQUIRED)

add_library(unisat_db
  cloud_blob.cpp
  integrity.cpp
  mbtiles.cpp
  migrations.cpp
  packed_text.cpp
  store.cpp
  store_history.cpp
  store_missions.cpp
  store_retention.cpp
  store_rows.cpp
  store_ticks.cpp
)
target_include_directories(unisat_db PUBLIC ${PROJECT_SOURCE_DIR})
# PUBLIC: db/migrations.h takes a sqlite3*, and the tests open files directly.
target_link_libraries(unisat_db PUBLIC SQLite::SQLite3 PRIVATE zstd::libzstd_shared spdlog::spdlog unisat_warnings)

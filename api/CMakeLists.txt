# JSON schemas, validation, and conversion between engine types and the wire format.
add_library(unisat_api
  belief_json.cpp
  mission_json.cpp
)
target_include_directories(unisat_api PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(unisat_api PUBLIC unisat_engine nlohmann_json::nlohmann_json PRIVATE unisat_warnings)

# The estimation and planning library: pure C++ (Eigen only), no I/O, no server, no database.
add_library(unisat_engine
  agent_model.cpp
  assignment.cpp
  association.cpp
  belief_init.cpp
  coverage_path.cpp
  entropy.cpp
  estimator.cpp
  filter_params.cpp
  glmb.cpp
  ground_truth.cpp
  glmb_filter.cpp
  label.cpp
  lmb.cpp
  log_math.cpp
  mission.cpp
  motion_model.cpp
  murty.cpp
  particle_cloud.cpp
  population_prior.cpp
  rng.cpp
  sensor_model.cpp
  sensor_simulator.cpp
  spatial_density.cpp
  track.cpp
)
target_include_directories(unisat_engine PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(unisat_engine PUBLIC Eigen3::Eigen PRIVATE unisat_warnings)

# Each estimator family lists its own sources, so families can grow independently.
set(RECKON_FUSION_SOURCES)
include(fusion/static_estimators.cmake)
include(fusion/recursive_estimators.cmake)
include(fusion/reckon_estimators.cmake)
# Likewise the modules that grow in parallel: each owns its source list.
set(RECKON_MODULE_SOURCES)
include(calib/sources.cmake)
include(eval/sources.cmake)
include(nav/sources.cmake)
include(sim/sources.cmake)
include(wire/sources.cmake)

add_library(reckon_common
  ${RECKON_FUSION_SOURCES}
  ${RECKON_MODULE_SOURCES}
  config/host_port.cpp
  config/mounting.cpp
  data/imu_csv.cpp
  config/json_fields.cpp
  config/lora_settings.cpp
  math/quaternion.cpp
  fusion/estimator_wire_id.cpp
  fusion/fuse_run.cpp
  fusion/madgwick.cpp
  fusion/registrations.cpp
  fusion/registry.cpp
  wire/lora_airtime.cpp
  wire/wire_error.cpp
)
# The parsers of what arrives from outside, for the fuzz targets' coverage (tests/fuzz).
reckon_fuzz_coverage(SOURCES
  config/host_port.cpp config/json_fields.cpp config/lora_settings.cpp config/mounting.cpp
  data/imu_csv.cpp eval/leg_error.cpp wire/key_file.cpp)
# Includes are spelled from the repository root ("common/math/quaternion.hpp") so that a reader
# always knows which layer a header belongs to.
target_include_directories(reckon_common PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(reckon_common PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json OpenSSL::Crypto)
target_compile_features(reckon_common PUBLIC cxx_std_20)
reckon_set_warnings(reckon_common)
add_subdirectory(hw)

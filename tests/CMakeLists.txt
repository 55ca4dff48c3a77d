include(GoogleTest)

# One test binary per layer, mirroring the source tree.
set(RECKON_FUSION_TEST_SOURCES)
include(common/static_estimator_tests.cmake)
include(common/recursive_estimator_tests.cmake)
include(common/reckon_estimator_tests.cmake)
set(RECKON_MODULE_TEST_SOURCES)
include(common/calib/tests.cmake)
include(common/eval/tests.cmake)
include(common/sim/tests.cmake)
add_executable(reckon_common_tests
  ${RECKON_FUSION_TEST_SOURCES}
  ${RECKON_MODULE_TEST_SOURCES}
  common/estimator_properties_test.cpp
  common/experiment_study_test.cpp
  common/fuse_diagnostics_test.cpp
  common/gait_zero_velocity_detector_test.cpp
  common/gyro_bias_from_rests_test.cpp
  common/rest_batch_mean_variance_test.cpp
  common/host_port_test.cpp
  common/imu_csv_test.cpp
  common/json_fields_test.cpp
  common/madgwick_test.cpp
  common/mag_disturbance_check_test.cpp
  common/nav_pipelines_test.cpp
  common/navigator_test.cpp
  common/quaternion_test.cpp
  common/madgwick_reference_test.cpp
  common/real_walks_test.cpp
  common/reference_harness.cpp
  common/simulator_test.cpp
  common/estimator_wire_id_test.cpp
)
target_link_libraries(reckon_common_tests PRIVATE reckon_common reckon_text_file GTest::gtest_main)
# The reference vectors and real recordings (tests/data, README there), read by tests/support/test_data.hpp.
target_compile_definitions(reckon_common_tests PRIVATE RECKON_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
reckon_set_warnings(reckon_common_tests)
gtest_discover_tests(reckon_common_tests DISCOVERY_TIMEOUT 60)

add_executable(reckon_gateway_tests
  gateway/airtime_command_test.cpp
  gateway/analyze_command_test.cpp
  gateway/analyze_dataset_test.cpp
  gateway/calibrate_command_test.cpp
  gateway/command_book_test.cpp
  gateway/database_file_test.cpp
  gateway/fuse_command_test.cpp
  gateway/keygen_command_test.cpp
  gateway/gateway_air_test.cpp
  gateway/gateway_app_test.cpp
  gateway/gateway_config_test.cpp
  gateway/navigate_command_test.cpp
  gateway/ingest_test.cpp
  gateway/key_directory_test.cpp
  gateway/receipt_window_test.cpp
  gateway/recording_input_test.cpp
  gateway/router_test.cpp
  gateway/serve_command_test.cpp
  gateway/simulate_command_test.cpp
  gateway/static_files_test.cpp
  gateway/store_test.cpp
  gateway/text_file_test.cpp
  gateway/websocket_session_test.cpp
)
target_link_libraries(reckon_gateway_tests PRIVATE reckon_gateway_lib SQLite::SQLite3 GTest::gtest_main)
target_compile_definitions(reckon_gateway_tests PRIVATE RECKON_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
reckon_set_warnings(reckon_gateway_tests)
gtest_discover_tests(reckon_gateway_tests DISCOVERY_TIMEOUT 60)

add_executable(reckon_node_tests
  node/fix_journal_test.cpp
  node/http_routes_test.cpp
  node/imu_fault_test.cpp
  node/live_calibration_test.cpp
  node/node_app_test.cpp
  node/node_key_test.cpp
  node/node_state_test.cpp
  node/run_flags_test.cpp
  node/probe_test.cpp
  node/node_config_test.cpp
  node/recorder_test.cpp
)
target_link_libraries(reckon_node_tests PRIVATE reckon_node_lib GTest::gtest_main)
target_compile_definitions(reckon_node_tests PRIVATE RECKON_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
reckon_set_warnings(reckon_node_tests)
gtest_discover_tests(reckon_node_tests DISCOVERY_TIMEOUT 60)

# Drivers against their register-level emulators; each chip family owns its list.
set(RECKON_HW_TEST_SOURCES)
include(hw/mpu9250_tests.cmake)
include(hw/sx127x_tests.cmake)
add_executable(reckon_hw_tests hw/hal_test.cpp hw/lora_link_test.cpp ${RECKON_HW_TEST_SOURCES})
target_link_libraries(reckon_hw_tests PRIVATE reckon_hw GTest::gtest_main)
reckon_set_warnings(reckon_hw_tests)
gtest_discover_tests(reckon_hw_tests DISCOVERY_TIMEOUT 60)

# The v1 wire format, apart from the big common binary so that it builds in seconds.
include(wire/tests.cmake)
add_executable(reckon_wire_tests ${RECKON_WIRE_TEST_SOURCES})
target_link_libraries(reckon_wire_tests PRIVATE reckon_common GTest::gtest_main)
reckon_set_warnings(reckon_wire_tests)
gtest_discover_tests(reckon_wire_tests DISCOVERY_TIMEOUT 60)
add_subdirectory(fuzz)

add_subdirectory(integration)

# The dashboard in a real headless Chromium, against the real binaries (tests/browser/README).
find_program(NODE_EXECUTABLE node)
option(RECKON_REQUIRE_BROWSER_TEST "Refuse to configure without Node.js instead of leaving the browser test out (deploy/test.sh)" OFF)
if(NOT NODE_EXECUTABLE AND RECKON_REQUIRE_BROWSER_TEST)
  message(FATAL_ERROR "Node.js (node) not found: the browser test needs it (apt-get install nodejs, or bash deploy/install-deps.sh)")
endif()
if(NODE_EXECUTABLE)
  add_test(NAME browser.dashboard
           COMMAND ${NODE_EXECUTABLE} --test ${CMAKE_CURRENT_SOURCE_DIR}/browser/dashboard.test.mjs)
  set_tests_properties(browser.dashboard PROPERTIES
    ENVIRONMENT "RECKON_GATEWAY_BIN=$<TARGET_FILE:reckon-gateway>;RECKON_NODE_BIN=$<TARGET_FILE:reckon-node>;RECKON_WEB_DIR=${PROJECT_SOURCE_DIR}/web"
    TIMEOUT 180 LABELS browser)
endif()
add_subdirectory(bench)

# The shipped systemd units: valid, with a descriptor limit and hardened (tests/deploy/).
add_test(NAME deploy.systemd_units
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/deploy/systemd_units_test.sh ${PROJECT_SOURCE_DIR}/deploy/pi
                 $<TARGET_FILE:reckon-gateway> $<TARGET_FILE:reckon-node>)
set_tests_properties(deploy.systemd_units PROPERTIES TIMEOUT 60 LABELS deploy)
# The browser test's dependency fetch (deploy/fetch-browser-deps.sh) against a loopback registry.
if(NODE_EXECUTABLE)
  add_test(NAME deploy.fetch_browser_deps
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/deploy/fetch_browser_deps_test.sh ${PROJECT_SOURCE_DIR}/deploy/fetch-browser-deps.sh)
  set_tests_properties(deploy.fetch_browser_deps PROPERTIES TIMEOUT 60 LABELS deploy)
endif()
add_subdirectory(load)

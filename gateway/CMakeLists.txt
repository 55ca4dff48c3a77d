add_library(reckon_gateway_store STATIC store/database_file.cpp store/store.cpp)
target_link_libraries(reckon_gateway_store PUBLIC reckon_common PRIVATE SQLite::SQLite3)
reckon_set_warnings(reckon_gateway_store)

# Whole-file reads (gzip or plain, bounded): the commands read recordings with it, and the test
# suites read their data (tests/data, stored compressed) with it too.
find_package(ZLIB REQUIRED)
add_library(reckon_text_file STATIC analysis/text_file.cpp)
target_include_directories(reckon_text_file PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(reckon_text_file PRIVATE ZLIB::ZLIB)
target_compile_features(reckon_text_file PUBLIC cxx_std_20)
reckon_set_warnings(reckon_text_file)

# The gateway's logic is a library so that the tests exercise the same code as the binary.
add_library(reckon_gateway_lib STATIC
  analysis/dataset.cpp
  analysis/error_table.cpp
  analysis/partial_file.cpp
  analysis/quaternion_csv.cpp
  analysis/track_csv.cpp
  analysis/track_plot.cpp
  analysis/truth_shape.cpp
  api/hub.cpp
  api/http_session.cpp
  api/json_views.cpp
  api/listener.cpp
  api/router.cpp
  api/static_files.cpp
  api/websocket_session.cpp
  command_book.cpp
  commands/airtime_command.cpp
  commands/analyze_command.cpp
  commands/calibrate_command.cpp
  commands/fuse_command.cpp
  commands/keygen_command.cpp
  commands/navigate_command.cpp
  commands/seed_group.cpp
  commands/serve_command.cpp
  commands/simulate_command.cpp
  gateway_app.cpp
  gateway_config.cpp
  ingest.cpp
  key_directory.cpp
  receipt_window.cpp
)
target_link_libraries(reckon_gateway_lib PUBLIC reckon_common reckon_hw reckon_gateway_store reckon_text_file reckon_boost_net
  nlohmann_json::nlohmann_json CLI11::CLI11 Threads::Threads)
reckon_set_warnings(reckon_gateway_lib)
reckon_fuzz_coverage(TARGET reckon_gateway_lib)  # the HTTP routers, configuration and key files

add_executable(reckon-gateway main.cpp)
target_link_libraries(reckon-gateway PRIVATE reckon_gateway_lib CLI11::CLI11)
reckon_set_warnings(reckon-gateway)
install(TARGETS reckon-gateway RUNTIME DESTINATION bin)

# The node's logic is a library so that the tests exercise the same code as the binary.
add_library(reckon_node_lib STATIC
  durable_file.cpp
  fix_journal.cpp
  http_routes.cpp
  http_server.cpp
  live_calibration.cpp
  mpu9250_source.cpp
  node_app.cpp
  node_config.cpp
  node_key.cpp
  node_state.cpp
  probe.cpp
  recorder.cpp
  run_flags.cpp
)
target_link_libraries(reckon_node_lib PUBLIC reckon_common reckon_hw reckon_boost_net nlohmann_json::nlohmann_json
  OpenSSL::Crypto Threads::Threads CLI11::CLI11)
reckon_set_warnings(reckon_node_lib)
reckon_fuzz_coverage(TARGET reckon_node_lib)  # the HTTP routers, configuration and key files

add_executable(reckon-node main.cpp)
target_link_libraries(reckon-node PRIVATE reckon_node_lib CLI11::CLI11)
reckon_set_warnings(reckon-node)
install(TARGETS reckon-node RUNTIME DESTINATION bin)

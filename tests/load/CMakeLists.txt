# Load tools: built with everything else, never run as tests (docs/security-ws.md has figures).
add_executable(reckon-ws-load ws_load.cpp)
target_link_libraries(reckon-ws-load PRIVATE
  reckon_test_clients reckon_common reckon_hw CLI11::CLI11 reckon_boost_net nlohmann_json::nlohmann_json Threads::Threads)
target_compile_definitions(reckon-ws-load PRIVATE
  RECKON_GATEWAY_BIN="$<TARGET_FILE:reckon-gateway>"
  RECKON_WEB_DIR="${PROJECT_SOURCE_DIR}/web"
)
add_dependencies(reckon-ws-load reckon-gateway)
reckon_set_warnings(reckon-ws-load)

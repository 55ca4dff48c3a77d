include(GoogleTest)

# End-to-end tests: start the real reckon-gateway and reckon-node binaries, talk to them over
# loopback (the virtual air through emulated radios, REST, WebSocket) and read the gateway's SQLite file directly.
# The clients and the process runner, compiled once for the tests and the load tool (tests/load).
add_library(reckon_test_clients STATIC http_client.cpp process.cpp)
target_include_directories(reckon_test_clients PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(reckon_test_clients PUBLIC reckon_boost_net nlohmann_json::nlohmann_json Threads::Threads)
target_compile_features(reckon_test_clients PUBLIC cxx_std_20)
set_target_properties(reckon_test_clients PROPERTIES UNITY_BUILD OFF)  # two files, each heavy alone
reckon_set_warnings(reckon_test_clients)

add_executable(reckon_integration_tests
  air_relay.cpp
  http_hardening_test.cpp
  start_up_test.cpp
  system_test.cpp
)
# Each file here is heavy on its own (Beast) and they share helper names; batching them gains little.
set_target_properties(reckon_integration_tests PROPERTIES UNITY_BUILD OFF)
target_link_libraries(reckon_integration_tests PRIVATE
  reckon_test_clients
  reckon_common  # the wire codec, to send hand-made and corrupt frames
  reckon_hw      # an emulated radio of our own on the virtual air
  GTest::gtest_main
  reckon_boost_net
  nlohmann_json::nlohmann_json
  SQLite::SQLite3
  Threads::Threads
)
target_compile_definitions(reckon_integration_tests PRIVATE
  RECKON_GATEWAY_BIN="$<TARGET_FILE:reckon-gateway>"
  RECKON_NODE_BIN="$<TARGET_FILE:reckon-node>"
  RECKON_WEB_DIR="${PROJECT_SOURCE_DIR}/web"
)
# The tests run the binaries, so building the tests must build them too.
add_dependencies(reckon_integration_tests reckon-gateway reckon-node)
reckon_set_warnings(reckon_integration_tests)
gtest_discover_tests(reckon_integration_tests
  DISCOVERY_TIMEOUT 60
  # COST: started before the unit tests, so that the store-and-forward test (it cuts the air for
  # 60 s, the longest test) waits while the rest run instead of after them; a fresh build has no
  # timing data for ctest to order by.
  PROPERTIES TIMEOUT 240 LABELS integration COST 1000
)

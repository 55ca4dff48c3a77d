# The v1 decoder fuzz target (README.md here). With clang it is a libFuzzer binary over the wire
# sources compiled with coverage and sanitizers; with any other compiler the same target runs
# under a deterministic mutation driver, so the gcc build and CI still exercise it.
set(RECKON_FUZZ_WIRE_SOURCES
  ${PROJECT_SOURCE_DIR}/common/wire/aes_cmac.cpp
  ${PROJECT_SOURCE_DIR}/common/wire/v1_frame.cpp
  ${PROJECT_SOURCE_DIR}/common/wire/v1_messages.cpp
  ${PROJECT_SOURCE_DIR}/common/wire/v1_position.cpp
  ${PROJECT_SOURCE_DIR}/common/wire/v1_verifier.cpp
  ${PROJECT_SOURCE_DIR}/common/wire/wire_error.cpp
)
option(RECKON_LIBFUZZER "Build the libFuzzer target when the compiler is clang" ON)
if(RECKON_LIBFUZZER AND CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  add_executable(wire_decoder_fuzz wire_decoder_fuzz.cpp ${RECKON_FUZZ_WIRE_SOURCES})
  target_compile_options(wire_decoder_fuzz PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all)
  target_link_options(wire_decoder_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
  # Seeds (corpus/wire_decoder/: status payloads with and without the magnetometer block, valid
  # and broken, and a sealed frame), read without writing new inputs into the source tree.
  file(GLOB RECKON_WIRE_SEEDS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/corpus/wire_decoder/*)
  list(JOIN RECKON_WIRE_SEEDS "," RECKON_WIRE_SEED_LIST)
  set(RECKON_FUZZ_COMMAND wire_decoder_fuzz -runs=20000 -seed=1 -seed_inputs=${RECKON_WIRE_SEED_LIST})
else()
  add_executable(wire_decoder_fuzz wire_decoder_fuzz.cpp fuzz_replay_main.cpp ${RECKON_FUZZ_WIRE_SOURCES})
  set(RECKON_FUZZ_COMMAND wire_decoder_fuzz 20000)
endif()
target_include_directories(wire_decoder_fuzz PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(wire_decoder_fuzz PRIVATE Eigen3::Eigen OpenSSL::Crypto)
target_compile_features(wire_decoder_fuzz PRIVATE cxx_std_20)
reckon_set_warnings(wire_decoder_fuzz)
add_test(NAME fuzz.wire_decoder COMMAND ${RECKON_FUZZ_COMMAND})
set_tests_properties(fuzz.wire_decoder PROPERTIES TIMEOUT 120 LABELS fuzz)

# Every fuzz target, so that CI builds them all with one --target.
add_custom_target(reckon_fuzz_targets)
add_dependencies(reckon_fuzz_targets wire_decoder_fuzz)

# reckon_add_fuzz_target(NAME n SOURCES a.cpp... LIBS lib... RUNS n): a target whose seeds are the
# files of corpus/<NAME>/ and whose code under test comes from LIBS. With clang it is a libFuzzer
# binary (ASan, UBSan; the libraries are instrumented for coverage when the build directory is
# configured with RECKON_FUZZ_INSTRUMENT, as deploy/test.sh does); otherwise it runs under
# fuzz_corpus_main.cpp's deterministic mutations. Test fuzz.<NAME>, label fuzz.
function(reckon_add_fuzz_target)
  cmake_parse_arguments(F "" "NAME;RUNS" "SOURCES;LIBS" ${ARGN})
  if(NOT F_RUNS)
    set(F_RUNS 20000)
  endif()
  file(GLOB seeds CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${F_NAME}/*)
  if(NOT seeds)
    message(FATAL_ERROR "fuzz target ${F_NAME} has no seeds in tests/fuzz/corpus/${F_NAME}/")
  endif()
  if(RECKON_LIBFUZZER AND CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    add_executable(${F_NAME} ${F_SOURCES})
    target_compile_options(${F_NAME} PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all)
    target_link_options(${F_NAME} PRIVATE -fsanitize=fuzzer,address,undefined)
    # -seed_inputs reads the seeds without writing new inputs into the source tree.
    list(JOIN seeds "," seed_list)
    set(command ${F_NAME} -runs=${F_RUNS} -seed=1 -seed_inputs=${seed_list})
  else()
    add_executable(${F_NAME} ${F_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_corpus_main.cpp)
    set(command ${F_NAME} ${F_RUNS} ${seeds})
  endif()
  target_include_directories(${F_NAME} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${F_NAME} PRIVATE ${F_LIBS})
  reckon_set_warnings(${F_NAME})
  add_dependencies(reckon_fuzz_targets ${F_NAME})
  add_test(NAME fuzz.${F_NAME} COMMAND ${command})
  set_tests_properties(fuzz.${F_NAME} PROPERTIES TIMEOUT 180 LABELS fuzz)
endfunction()

# The HTTP surfaces of both servers (issue 12): a raw request, parsed as the server parses it,
# through the router (and the static files); see the targets' heads for their invariants.
reckon_add_fuzz_target(NAME gateway_router_fuzz SOURCES gateway_router_fuzz.cpp LIBS reckon_gateway_lib RUNS 20000)
reckon_add_fuzz_target(NAME node_router_fuzz SOURCES node_router_fuzz.cpp LIBS reckon_node_lib RUNS 20000)
# parse_imu_csv: the recordings `fuse`, `navigate`, `analyze` and `calibrate` read.
reckon_add_fuzz_target(NAME imu_csv_fuzz SOURCES imu_csv_fuzz.cpp LIBS reckon_common RUNS 20000)
# The config and key-file parsers (issue 12): hostile text gives a result or the documented error.
reckon_add_fuzz_target(NAME config_json_fuzz SOURCES config_json_fuzz.cpp LIBS reckon_gateway_lib reckon_node_lib RUNS 20000)
reckon_add_fuzz_target(NAME key_file_fuzz SOURCES key_file_fuzz.cpp LIBS reckon_gateway_lib reckon_node_lib RUNS 20000)
# The truth files `analyze` scores against (issue 14): the shape JSON and the truth track CSV.
reckon_add_fuzz_target(NAME truth_shape_fuzz SOURCES truth_shape_fuzz.cpp LIBS reckon_gateway_lib RUNS 20000)

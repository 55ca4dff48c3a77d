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
  set(RECKON_FUZZ_COMMAND wire_decoder_fuzz -runs=20000 -seed=1)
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

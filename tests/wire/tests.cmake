# reckon_wire_tests: the v1 wire format, its MIC, verifier, key files and duty-cycle budget.
set(RECKON_WIRE_TEST_SOURCES
  wire/aes_cmac_test.cpp
  wire/duty_cycle_test.cpp
  wire/key_file_test.cpp
  wire/uplink_scheduler_test.cpp
  wire/v1_codec_test.cpp
  wire/v1_verifier_test.cpp
  wire/first_contact_limiter_test.cpp
)

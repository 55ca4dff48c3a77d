# The wire formats: v0 (walking skeleton) and v1 (authenticated, compact; docs/wire-format.md).
list(APPEND RECKON_MODULE_SOURCES
  wire/aes_cmac.cpp
  wire/duty_cycle.cpp
  wire/key_file.cpp
  wire/uplink_scheduler.cpp
  wire/v1_frame.cpp
  wire/v1_messages.cpp
  wire/v1_position.cpp
  wire/v1_verifier.cpp
)

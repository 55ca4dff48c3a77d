list(APPEND RECKON_HW_TEST_SOURCES
  hw/lora_airtime_test.cpp
  hw/sx127x_air_test.cpp
  hw/sx127x_driver_test.cpp
  hw/sx127x_linux_test.cpp
  hw/virtual_air_bounds_test.cpp
)

list(APPEND RECKON_HW_TEST_SOURCES
  hw/mpu9250_driver_test.cpp
  hw/mpu9250_emulator_test.cpp
  hw/mpu9250_linux_i2c_test.cpp
  hw/mpu9250_sim_test.cpp
)

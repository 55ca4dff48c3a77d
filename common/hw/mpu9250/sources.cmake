# MPU-9250 + AK8963: driver and register-level emulator (paths relative to common/hw).
list(APPEND RECKON_HW_SOURCES
  mpu9250/mpu9250_driver.cpp
  mpu9250/mpu9250_emulator.cpp
)

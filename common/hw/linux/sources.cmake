# Linux implementations of the HAL: i2c-dev (owned by the MPU-9250 work), spidev and libgpiod
# (owned by the SX127x work).
list(APPEND RECKON_HW_SOURCES
  linux/linux_i2c_bus.cpp
  linux/linux_spi_device.cpp
  linux/linux_gpio_line.cpp
)

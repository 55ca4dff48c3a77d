list(APPEND RECKON_HW_SOURCES
  sx127x/sx127x_driver.cpp
  sx127x/sx1276_emulator.cpp
  sx127x/virtual_air.cpp
)

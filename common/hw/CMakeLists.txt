# reckon_hw: the HAL, the chip drivers and their register-level emulators -- the only shared code
# that does I/O. Each chip family owns its source list, so the families grow independently.
set(RECKON_HW_SOURCES)
include(linux/sources.cmake)
include(mpu9250/sources.cmake)
include(sx127x/sources.cmake)

add_library(reckon_hw STATIC
  clock.cpp
  hw_error.cpp
  lora_link.cpp
  sx127x_transceiver.cpp
  lora_radio.cpp
  ${RECKON_HW_SOURCES}
)
target_include_directories(reckon_hw PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(reckon_hw PUBLIC reckon_common PkgConfig::GPIOD Threads::Threads)
target_compile_features(reckon_hw PUBLIC cxx_std_20)
reckon_set_warnings(reckon_hw)

# Boost.Asio and Boost.Beast compiled once (boost_net.cpp) instead of in every file that includes
# them. Everything that includes either links this target, which carries the two definitions that
# make the headers declare instead of define; a file that included them without it would not link.
add_library(reckon_boost_net STATIC boost_net.cpp)
target_compile_definitions(reckon_boost_net PUBLIC BOOST_ASIO_SEPARATE_COMPILATION BOOST_BEAST_SEPARATE_COMPILATION)
target_link_libraries(reckon_boost_net PUBLIC Boost::system Boost::headers Threads::Threads)
target_compile_features(reckon_boost_net PUBLIC cxx_std_20)
set_target_properties(reckon_boost_net PROPERTIES UNITY_BUILD OFF)
reckon_set_warnings(reckon_boost_net)

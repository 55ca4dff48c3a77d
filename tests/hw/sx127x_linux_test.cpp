#include "common/hw/hw_error.hpp"
#include "common/hw/linux/linux_gpio_line.hpp"
#include "common/hw/linux/linux_spi_device.hpp"

#include <gtest/gtest.h>

#include <cerrno>
#include <string>
#include <system_error>

namespace reckon::hw {
namespace {

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

TEST(LinuxSpiDevice, MissingDeviceNamesPathAndErrno) {
    try {
        LinuxSpiDevice spi("/dev/spidev-reckon-missing9.9");
        FAIL() << "opened a device that does not exist";
    } catch (const std::system_error& e) {
        EXPECT_EQ(e.code(), std::error_code(ENOENT, std::system_category()));
        EXPECT_TRUE(contains(e.what(), "/dev/spidev-reckon-missing9.9")) << e.what();
        EXPECT_TRUE(contains(e.what(), "errno 2")) << e.what();
        EXPECT_TRUE(contains(e.what(), "SPI enabled")) << e.what();
    }
}

TEST(LinuxSpiDevice, ANonSpiDeviceFailsAtTheModeIoctl) {
    try {
        LinuxSpiDevice spi("/dev/null");
        FAIL() << "/dev/null accepted SPI ioctls";
    } catch (const std::system_error& e) {
        EXPECT_EQ(e.code().category(), std::system_category());
        EXPECT_NE(e.code().value(), 0);
        EXPECT_TRUE(contains(e.what(), "setting SPI mode on /dev/null")) << e.what();
    }
}

TEST(LinuxSpiDevice, BadSettingsAreRefused) {
    SpiSettings s;
    s.mode = 4;
    EXPECT_THROW(LinuxSpiDevice("/dev/null", s), std::system_error);
}

TEST(LinuxGpioLine, MissingChipNamesChipAndErrno) {
    try {
        auto line = LinuxGpioLine::output({"reckon-no-such-chip", "22"}, true);
        FAIL() << "opened a chip that does not exist";
    } catch (const std::system_error& e) {
        EXPECT_EQ(e.code().category(), std::system_category());
        EXPECT_NE(e.code().value(), 0);
        EXPECT_TRUE(contains(e.what(), "reckon-no-such-chip")) << e.what();
        EXPECT_TRUE(contains(e.what(), "errno")) << e.what();
    }
    try {
        auto line = LinuxGpioLine::input({"/dev/null", "25"}, Edge::rising);
        FAIL() << "/dev/null accepted as a GPIO chip";
    } catch (const std::system_error& e) {
        EXPECT_NE(e.code().value(), 0);
        EXPECT_TRUE(contains(e.what(), "/dev/null")) << e.what();
    }
    EXPECT_THROW(LinuxGpioLine::input({"", "25"}, Edge::both), std::system_error);
}

}  // namespace
}  // namespace reckon::hw

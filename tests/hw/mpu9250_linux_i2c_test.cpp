// LinuxI2cBus without hardware: the failure paths must name the device and the errno.
#include "common/hw/linux/linux_i2c_bus.hpp"

#include <gtest/gtest.h>

#include <cerrno>

namespace reckon::hw {
namespace {

TEST(LinuxI2cBus, OpeningAMissingAdapterNamesThePathAndErrno) {
    LinuxI2cBus bus("/dev/i2c-99");
    const auto ec = bus.open();
    EXPECT_EQ(ec, std::error_code(ENOENT, std::system_category()));
    EXPECT_FALSE(bus.is_open());
    EXPECT_NE(bus.error_text().find("/dev/i2c-99"), std::string::npos) << bus.error_text();
    EXPECT_NE(bus.error_text().find("errno 2"), std::string::npos) << bus.error_text();
    EXPECT_EQ(bus.describe(), "/dev/i2c-99");
}

TEST(LinuxI2cBus, TransferOnAClosedBusFails) {
    LinuxI2cBus bus("/dev/i2c-99");
    std::uint8_t reg[1] = {0x75};
    std::uint8_t out[1] = {};
    EXPECT_EQ(bus.transfer(0x68, reg, out), std::error_code(EBADF, std::system_category()));
    EXPECT_NE(bus.error_text().find("not open"), std::string::npos);
}

TEST(LinuxI2cBus, ANonI2cDeviceIsRefused) {
    // /dev/null opens but is no i2c adapter: the I2C_FUNCS ioctl fails.
    LinuxI2cBus bus("/dev/null");
    const auto ec = bus.open();
    EXPECT_TRUE(ec);
    EXPECT_FALSE(bus.is_open());
    EXPECT_NE(bus.error_text().find("/dev/null"), std::string::npos) << bus.error_text();
    EXPECT_NE(bus.error_text().find("I2C_FUNCS"), std::string::npos) << bus.error_text();
}

}  // namespace
}  // namespace reckon::hw

#include "common/hw/clock.hpp"
#include "common/hw/hw_error.hpp"
#include "common/hw/i2c_bus.hpp"
#include "common/hw/spi_device.hpp"

#include <gtest/gtest.h>

#include <cerrno>
#include <vector>

namespace reckon::hw {
namespace {

// Records every transfer and answers reads with a counting pattern.
class RecordingSpi final : public SpiDevice {
public:
    std::error_code transfer(std::span<const std::uint8_t> tx, std::span<std::uint8_t> rx) override {
        if (tx.size() != rx.size()) return std::make_error_code(std::errc::invalid_argument);
        log.emplace_back(tx.begin(), tx.end());
        for (std::size_t i = 0; i < rx.size(); ++i) rx[i] = static_cast<std::uint8_t>(0xA0 + i);
        return {};
    }
    std::string describe() const override { return "recording spi"; }
    std::vector<std::vector<std::uint8_t>> log;
};

class RecordingI2c final : public I2cBus {
public:
    std::error_code transfer(std::uint8_t addr7, std::span<const std::uint8_t> tx, std::span<std::uint8_t> rx) override {
        last_addr = addr7;
        last_tx.assign(tx.begin(), tx.end());
        for (auto& b : rx) b = 0x5A;
        return {};
    }
    std::string describe() const override { return "recording i2c"; }
    std::uint8_t last_addr = 0;
    std::vector<std::uint8_t> last_tx;
};

TEST(SpiRegisters, WriteSetsBitSevenAndReadClearsIt) {
    RecordingSpi spi;
    const std::uint8_t values[2] = {0x11, 0x22};
    ASSERT_FALSE(spi_write_registers(spi, 0x06, values));
    ASSERT_EQ(spi.log.size(), 1u);
    EXPECT_EQ(spi.log[0], (std::vector<std::uint8_t>{0x86, 0x11, 0x22}));

    std::uint8_t out[3] = {};
    ASSERT_FALSE(spi_read_registers(spi, 0x86, out));  // a stray write bit is cleared
    EXPECT_EQ(spi.log[1], (std::vector<std::uint8_t>{0x06, 0x00, 0x00, 0x00}));
    // The byte clocked in during the address byte is dropped.
    EXPECT_EQ(out[0], 0xA1);
    EXPECT_EQ(out[2], 0xA3);
}

TEST(SpiRegisters, RefusesABurstLongerThanTheFifo) {
    RecordingSpi spi;
    std::vector<std::uint8_t> big(kMaxSpiBurst + 1);
    EXPECT_EQ(spi_write_registers(spi, 0x00, big), std::make_error_code(std::errc::message_size));
    EXPECT_TRUE(spi.log.empty());
}

TEST(I2cRegisters, ReadWritesTheRegisterThenReads) {
    RecordingI2c bus;
    std::uint8_t v = 0;
    ASSERT_FALSE(read_register(bus, 0x68, 0x75, v));
    EXPECT_EQ(bus.last_addr, 0x68);
    EXPECT_EQ(bus.last_tx, (std::vector<std::uint8_t>{0x75}));
    EXPECT_EQ(v, 0x5A);
    ASSERT_FALSE(write_register(bus, 0x0C, 0x0A, 0x16));
    EXPECT_EQ(bus.last_tx, (std::vector<std::uint8_t>{0x0A, 0x16}));
}

TEST(HwError, DescriptionNamesDeviceAndErrno) {
    const std::string s = describe_error("reading WHO_AM_I", "/dev/i2c-1", std::error_code(EREMOTEIO, std::system_category()));
    EXPECT_NE(s.find("/dev/i2c-1"), std::string::npos);
    EXPECT_NE(s.find("errno 121"), std::string::npos);
    const std::string h = describe_error("probing", "emulated SX1276", make_error_code(Errc::wrong_chip));
    EXPECT_NE(h.find("unexpected chip identity"), std::string::npos);
    EXPECT_EQ(h.find("errno"), std::string::npos);
}

TEST(ManualClock, SleepAdvancesWithoutWaiting) {
    ManualClock clock;
    clock.sleep_for(std::chrono::milliseconds(100));
    clock.advance(std::chrono::milliseconds(5));
    EXPECT_EQ(clock.now(), std::chrono::milliseconds(105));
}

}  // namespace
}  // namespace reckon::hw

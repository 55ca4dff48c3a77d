// The emulator alone, through raw register access: it must behave as the datasheet says, or the
// driver tests prove nothing.
#include "common/hw/hw_error.hpp"
#include "common/hw/mpu9250/ak8963_registers.hpp"
#include "common/hw/mpu9250/mpu9250_emulator.hpp"
#include "common/hw/mpu9250/mpu9250_registers.hpp"

#include <gtest/gtest.h>

#include <chrono>

namespace reckon::hw {
namespace {

using namespace std::chrono_literals;
namespace r = mpu9250;
namespace ak = ak8963;

struct EmuRig {
    explicit EmuRig(Mpu9250EmulatorConfig c = {})
        : emu(clock, [this] {
              ++served;
              ImuSample s;
              s.acc_mps2 = {0, 0, 9.80665};
              s.gyro_rads = {0, 0, 0.5};
              s.mag_uT = Eigen::Vector3d(20, 0, -40);
              return s;
          }, c) {}
    std::uint8_t rd(std::uint8_t reg) {
        std::uint8_t v = 0;
        EXPECT_FALSE(read_register(emu, 0x68, reg, v));
        return v;
    }
    ManualClock clock;
    int served = 0;
    Mpu9250Emulator emu;
};

TEST(Mpu9250Emulator, ResetValuesFromTheRegisterMap) {
    EmuRig rig;
    EXPECT_EQ(rig.rd(r::WHO_AM_I), 0x71);
    EXPECT_EQ(rig.rd(r::PWR_MGMT_1), 0x01);  // awake after reset, CLKSEL = 1
    EXPECT_EQ(rig.rd(r::SMPLRT_DIV), 0x00);
    EXPECT_EQ(rig.rd(r::INT_PIN_CFG), 0x00);
    EXPECT_EQ(rig.rd(r::ACCEL_CONFIG), 0x00);
}

TEST(Mpu9250Emulator, HardResetRestoresDefaultsAndHidesTheMagnetometer) {
    EmuRig rig;
    ASSERT_FALSE(write_register(rig.emu, 0x68, r::SMPLRT_DIV, 9));
    ASSERT_FALSE(write_register(rig.emu, 0x68, r::INT_PIN_CFG, r::INT_PIN_CFG_BYPASS_EN));
    std::uint8_t wia = 0;
    ASSERT_FALSE(read_register(rig.emu, 0x0C, ak::WIA, wia));
    EXPECT_EQ(wia, 0x48);
    ASSERT_FALSE(write_register(rig.emu, 0x68, r::PWR_MGMT_1, r::PWR_MGMT_1_H_RESET));
    std::uint8_t v = 0;
    EXPECT_EQ(read_register(rig.emu, 0x68, r::SMPLRT_DIV, v), make_error_code(Errc::nack)) << "still resetting";
    rig.clock.advance(100ms);
    EXPECT_EQ(rig.rd(r::SMPLRT_DIV), 0);
    EXPECT_EQ(rig.rd(r::PWR_MGMT_1), 0x01);
    EXPECT_EQ(read_register(rig.emu, 0x0C, ak::WIA, wia), make_error_code(Errc::nack));
}

TEST(Mpu9250Emulator, Ak8963OnlyBehindBypass) {
    EmuRig rig;
    std::uint8_t wia = 0;
    EXPECT_EQ(read_register(rig.emu, 0x0C, ak::WIA, wia), make_error_code(Errc::nack));
    ASSERT_FALSE(write_register(rig.emu, 0x68, r::INT_PIN_CFG, r::INT_PIN_CFG_BYPASS_EN));
    ASSERT_FALSE(read_register(rig.emu, 0x0C, ak::WIA, wia));
    EXPECT_EQ(wia, 0x48);
    // The MPU's own I2C master takes the auxiliary bus away again.
    ASSERT_FALSE(write_register(rig.emu, 0x68, r::USER_CTRL, r::USER_CTRL_I2C_MST_EN));
    EXPECT_EQ(read_register(rig.emu, 0x0C, ak::WIA, wia), make_error_code(Errc::nack));
    // Nobody at other addresses.
    EXPECT_EQ(read_register(rig.emu, 0x69, r::WHO_AM_I, wia), make_error_code(Errc::nack));
}

TEST(Mpu9250Emulator, DataReadyAtEachSampleTimeAndClearedByReading) {
    EmuRig rig;
    ASSERT_FALSE(write_register(rig.emu, 0x68, r::SMPLRT_DIV, 9));  // 100 Hz from now
    EXPECT_EQ(rig.rd(r::INT_STATUS) & r::INT_STATUS_RAW_DATA_RDY_INT, 0);
    rig.clock.advance(9ms);
    EXPECT_EQ(rig.rd(r::INT_STATUS) & r::INT_STATUS_RAW_DATA_RDY_INT, 0);
    EXPECT_EQ(rig.served, 0);
    rig.clock.advance(1ms);
    EXPECT_EQ(rig.rd(r::INT_STATUS) & r::INT_STATUS_RAW_DATA_RDY_INT, 1);
    EXPECT_EQ(rig.rd(r::INT_STATUS) & r::INT_STATUS_RAW_DATA_RDY_INT, 0) << "cleared by the read";
    EXPECT_EQ(rig.served, 1);
    rig.clock.advance(35ms);  // three more sample times
    EXPECT_EQ(rig.rd(r::INT_STATUS) & r::INT_STATUS_RAW_DATA_RDY_INT, 1);
    EXPECT_EQ(rig.served, 4) << "the source is asked at every sample time";
    // Big-endian +1 g on z at +-2 g, 0.5 rad/s on gyro z at 250 dps.
    std::uint8_t raw[14] = {};
    ASSERT_FALSE(read_registers(rig.emu, 0x68, r::ACCEL_XOUT_H, raw));
    EXPECT_EQ(raw[4], 0x40);
    EXPECT_EQ(raw[5], 0x00);
    const int gz = static_cast<std::int16_t>((raw[12] << 8) | raw[13]);
    EXPECT_EQ(gz, 3753);  // 0.5 rad/s = 28.648 dps * 131
}

TEST(Mpu9250Emulator, RangeWritesChangeTheScaling) {
    EmuRig rig;
    ASSERT_FALSE(write_register(rig.emu, 0x68, r::ACCEL_CONFIG, 3 << r::ACCEL_FS_SEL_SHIFT));  // 16 g
    rig.clock.advance(1ms);
    EXPECT_EQ((rig.rd(r::ACCEL_ZOUT_H) << 8) | rig.rd(r::ACCEL_ZOUT_L), 2048);
}

TEST(Mpu9250Emulator, SleepAndStuckStopTheData) {
    EmuRig rig;
    ASSERT_FALSE(write_register(rig.emu, 0x68, r::PWR_MGMT_1, r::PWR_MGMT_1_SLEEP | r::CLKSEL_AUTO_PLL));
    rig.clock.advance(50ms);
    EXPECT_EQ(rig.rd(r::INT_STATUS), 0);
    EXPECT_EQ(rig.served, 0);
    ASSERT_FALSE(write_register(rig.emu, 0x68, r::PWR_MGMT_1, r::CLKSEL_AUTO_PLL));
    rig.clock.advance(1ms);
    EXPECT_EQ(rig.rd(r::INT_STATUS), 1);
    rig.emu.set_stuck(true);
    rig.clock.advance(50ms);
    EXPECT_EQ(rig.rd(r::INT_STATUS), 0);
    EXPECT_EQ(rig.served, 1);
}

TEST(Mpu9250Emulator, IntLineEdgesAndDirection) {
    EmuRig rig;
    GpioLine& line = rig.emu.int_line();
    EXPECT_EQ(line.set(true), make_error_code(Errc::wrong_direction));
    bool fired = true;
    // RAW_RDY_EN off: no edges, the wait times out (and moves the manual clock by the timeout).
    const auto t0 = rig.clock.now();
    ASSERT_FALSE(line.wait_edge(5ms, fired));
    EXPECT_FALSE(fired);
    EXPECT_EQ(rig.clock.now() - t0, 5ms);
    ASSERT_FALSE(write_register(rig.emu, 0x68, r::SMPLRT_DIV, 4));  // 200 Hz
    ASSERT_FALSE(write_register(rig.emu, 0x68, r::INT_ENABLE, r::INT_ENABLE_RAW_RDY_EN));
    const auto t1 = rig.clock.now();
    ASSERT_FALSE(line.wait_edge(20ms, fired));
    EXPECT_TRUE(fired);
    EXPECT_EQ(rig.clock.now() - t1, 5ms) << "woken at the sample time";
    // Edges that came while nobody waited are queued, as the kernel does.
    rig.clock.advance(15ms);
    for (int i = 0; i < 3; ++i) {
        ASSERT_FALSE(line.wait_edge(0ms, fired));
        EXPECT_TRUE(fired) << i;
    }
    ASSERT_FALSE(line.wait_edge(0ms, fired));
    EXPECT_FALSE(fired);
    // A timeout shorter than the next sample: no edge.
    ASSERT_FALSE(line.wait_edge(2ms, fired));
    EXPECT_FALSE(fired);
}

TEST(Mpu9250Emulator, MagnetometerModesAsaAndDataProtection) {
    EmuRig rig;
    ASSERT_FALSE(write_register(rig.emu, 0x68, r::INT_PIN_CFG, r::INT_PIN_CFG_BYPASS_EN));
    std::uint8_t asa[3] = {};
    ASSERT_FALSE(read_registers(rig.emu, 0x0C, ak::ASAX, asa));
    EXPECT_EQ(asa[0], 0) << "ASA only readable in fuse ROM mode";
    ASSERT_FALSE(write_register(rig.emu, 0x0C, ak::CNTL1, ak::MODE_FUSE_ROM));
    ASSERT_FALSE(read_registers(rig.emu, 0x0C, ak::ASAX, asa));
    EXPECT_EQ(asa[0], 0xB0);
    EXPECT_EQ(asa[1], 0xB4);
    EXPECT_EQ(asa[2], 0xAA);
    ASSERT_FALSE(write_register(rig.emu, 0x0C, ak::CNTL1, ak::MODE_POWER_DOWN));
    ASSERT_FALSE(write_register(rig.emu, 0x0C, ak::CNTL1, ak::CNTL1_BIT_16 | ak::MODE_CONTINUOUS_2));
    std::uint8_t st1 = 0;
    rig.clock.advance(9ms);
    ASSERT_FALSE(read_register(rig.emu, 0x0C, ak::ST1, st1));
    EXPECT_EQ(st1 & ak::ST1_DRDY, 0);
    rig.clock.advance(1ms);
    ASSERT_FALSE(read_register(rig.emu, 0x0C, ak::ST1, st1));
    EXPECT_EQ(st1 & ak::ST1_DRDY, 1) << "100 Hz";
    std::uint8_t d[7] = {};
    ASSERT_FALSE(read_registers(rig.emu, 0x0C, ak::HXL, d));
    // body (20, 0, -40) uT -> chip (0, 20, 40) uT
    EXPECT_EQ(static_cast<std::int16_t>(d[0] | (d[1] << 8)), 0);
    EXPECT_EQ(static_cast<std::int16_t>(d[2] | (d[3] << 8)), std::lround(20.0 / (0.15 * ak::asa_factor(0xB4))));
    EXPECT_EQ(static_cast<std::int16_t>(d[4] | (d[5] << 8)), std::lround(40.0 / (0.15 * ak::asa_factor(0xAA))));
    EXPECT_EQ(d[6], ak::ST2_BITM);
    ASSERT_FALSE(read_register(rig.emu, 0x0C, ak::ST1, st1));
    EXPECT_EQ(st1 & ak::ST1_DRDY, 0) << "reading ST2 ends the read";
    // Two measurements without a read: DOR.
    rig.clock.advance(20ms);
    ASSERT_FALSE(read_register(rig.emu, 0x0C, ak::ST1, st1));
    EXPECT_EQ(st1, ak::ST1_DRDY | ak::ST1_DOR);
}

TEST(Mpu9250Emulator, FaultsAndLog) {
    EmuRig rig;
    rig.emu.nack_next(2);
    std::uint8_t v = 0;
    EXPECT_EQ(read_register(rig.emu, 0x68, r::WHO_AM_I, v), make_error_code(Errc::nack));
    EXPECT_EQ(read_register(rig.emu, 0x68, r::WHO_AM_I, v), make_error_code(Errc::nack));
    EXPECT_FALSE(read_register(rig.emu, 0x68, r::WHO_AM_I, v));
    rig.emu.set_who_am_i(0x12);
    EXPECT_EQ(rig.rd(r::WHO_AM_I), 0x12);
    ASSERT_EQ(rig.emu.log().size(), 4u);
    EXPECT_EQ(rig.emu.log()[0].result, make_error_code(Errc::nack));
    EXPECT_EQ(rig.emu.log()[3].tx, std::vector<std::uint8_t>{r::WHO_AM_I});
    EXPECT_EQ(rig.emu.log()[3].rx_size, 1u);
    rig.emu.set_magnetometer_present(false);
    ASSERT_FALSE(write_register(rig.emu, 0x68, r::INT_PIN_CFG, r::INT_PIN_CFG_BYPASS_EN));
    EXPECT_EQ(read_register(rig.emu, 0x0C, ak::WIA, v), make_error_code(Errc::nack));
}

}  // namespace
}  // namespace reckon::hw

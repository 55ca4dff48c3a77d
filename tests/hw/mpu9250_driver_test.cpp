// The MPU-9250 driver against the register-level emulator: what it writes, what it reads back,
// and how it fails.
#include "common/hw/hw_error.hpp"
#include "common/hw/mpu9250/ak8963_registers.hpp"
#include "common/hw/mpu9250/mpu9250_driver.hpp"
#include "common/hw/mpu9250/mpu9250_emulator.hpp"
#include "common/hw/mpu9250/mpu9250_registers.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <numbers>
#include <tuple>
#include <vector>

namespace reckon::hw {
namespace {

using namespace std::chrono_literals;
constexpr double kG = 9.80665;

struct Write {
    std::uint8_t addr, reg, value;
    bool operator==(const Write&) const = default;
};

std::vector<Write> writes_in(const std::vector<Mpu9250Emulator::Transfer>& log) {
    std::vector<Write> w;
    for (const auto& t : log)
        if (t.tx.size() == 2 && t.rx_size == 0) w.push_back({t.addr7, t.tx[0], t.tx[1]});
    return w;
}

ImuSample still_sample() {
    ImuSample s;
    s.acc_mps2 = {1.5, -2.5, kG};
    s.gyro_rads = {0.1, -0.2, 0.3};
    s.mag_uT = Eigen::Vector3d(10, 20, -30);
    return s;
}

struct Rig {
    explicit Rig(Mpu9250EmulatorConfig ec = {}, ImuSample sample = still_sample())
        : value(sample), emu(clock, [this] {
              ++served;
              if (tag_samples) value.gyro_rads.x() = 0.001 * served;  // tells the samples apart
              return value;
          }, ec) {}
    ManualClock clock;
    ImuSample value;
    int served = 0;
    bool tag_samples = false;
    Mpu9250Emulator emu;
};

TEST(Mpu9250Driver, InitSequenceWritesTheDatasheetRegisters) {
    Rig rig;
    Mpu9250Config cfg;
    cfg.sample_rate_hz = 200;
    cfg.dlpf_bandwidth_hz = 92;
    cfg.accel_range_g = 8;
    cfg.gyro_range_dps = 1000;
    Mpu9250 imu(rig.emu, rig.clock, cfg);
    ASSERT_FALSE(imu.init()) << imu.status().last_error;

    namespace r = mpu9250;
    namespace ak = ak8963;
    const std::vector<Write> expected = {
        {0x68, r::PWR_MGMT_1, 0x80},  // H_RESET
        {0x68, r::PWR_MGMT_1, 0x01},  // awake, PLL
        {0x68, r::PWR_MGMT_2, 0x00},
        {0x68, r::CONFIG, 0x02},        // DLPF_CFG 2: 92 Hz
        {0x68, r::SMPLRT_DIV, 4},       // 1000 / (1 + 4) = 200 Hz
        {0x68, r::GYRO_CONFIG, 0x10},   // GYRO_FS_SEL 2: 1000 dps
        {0x68, r::ACCEL_CONFIG, 0x10},  // ACCEL_FS_SEL 2: 8 g
        {0x68, r::ACCEL_CONFIG2, 0x02},
        {0x68, r::USER_CTRL, 0x00},
        {0x68, r::INT_PIN_CFG, 0x02},   // BYPASS_EN
        {0x68, r::INT_ENABLE, 0x01},    // RAW_RDY_EN
        {0x0C, ak::CNTL1, 0x00},        // power-down
        {0x0C, ak::CNTL1, 0x0F},        // fuse ROM
        {0x0C, ak::CNTL1, 0x00},
        {0x0C, ak::CNTL1, 0x16},        // 16-bit, continuous mode 2
    };
    EXPECT_EQ(writes_in(rig.emu.log()), expected);
    // Every transfer was acknowledged: in particular none came during the 100 ms reset.
    for (const auto& t : rig.emu.log()) EXPECT_FALSE(t.result) << "to 0x" << std::hex << int(t.addr7);
    // The first read is WHO_AM_I, and the ASA is read as one 3-byte burst in fuse-ROM mode.
    ASSERT_FALSE(rig.emu.log().empty());
    EXPECT_EQ(rig.emu.log()[0].tx, std::vector<std::uint8_t>{r::WHO_AM_I});
    bool asa_read = false;
    for (const auto& t : rig.emu.log())
        if (t.addr7 == 0x0C && t.tx == std::vector<std::uint8_t>{ak::ASAX} && t.rx_size == 3) asa_read = true;
    EXPECT_TRUE(asa_read);
    EXPECT_EQ(rig.emu.mpu_register(r::SMPLRT_DIV), 4);
    EXPECT_DOUBLE_EQ(imu.sample_rate_hz(), 200.0);
}

TEST(Mpu9250Driver, ResetWaitIsNeeded) {
    // The emulator does not answer during the start-up time after H_RESET: a driver that did not
    // wait would see a NACK on the next write.
    Rig rig;
    ASSERT_FALSE(write_register(rig.emu, 0x68, mpu9250::PWR_MGMT_1, 0x80));
    rig.clock.advance(99ms);
    EXPECT_EQ(write_register(rig.emu, 0x68, mpu9250::PWR_MGMT_1, 0x01), make_error_code(Errc::nack));
    rig.clock.advance(1ms);
    EXPECT_FALSE(write_register(rig.emu, 0x68, mpu9250::PWR_MGMT_1, 0x01));
}

TEST(Mpu9250Driver, IdentityAndDescription) {
    Rig rig;
    Mpu9250 imu(rig.emu, rig.clock);
    ASSERT_FALSE(imu.init());
    EXPECT_EQ(imu.identity().chip, ImuChip::mpu9250);
    EXPECT_EQ(imu.identity().who_am_i, 0x71);
    EXPECT_TRUE(imu.identity().magnetometer);
    EXPECT_EQ(imu.identity().ak8963_wia, 0x48);
    EXPECT_EQ(imu.identity().asa, (std::array<std::uint8_t, 3>{0xB0, 0xB4, 0xAA}));
    EXPECT_DOUBLE_EQ(imu.identity().asa_factor[0], 1.0 + (0xB0 - 128) / 256.0);
    const std::string d = imu.describe();
    EXPECT_NE(d.find("MPU-9250 (WHO_AM_I 0x71) at 0x68 on emulated I2C bus"), std::string::npos) << d;
    EXPECT_NE(d.find("ASA 0xB0 0xB4 0xAA"), std::string::npos) << d;
}

TEST(Mpu9250Driver, AcceptsMpu9255) {
    Mpu9250EmulatorConfig ec;
    ec.who_am_i = 0x73;
    Rig rig(ec);
    Mpu9250 imu(rig.emu, rig.clock);
    ASSERT_FALSE(imu.init()) << imu.status().last_error;
    EXPECT_EQ(imu.identity().chip, ImuChip::mpu9255);
    EXPECT_TRUE(imu.identity().magnetometer);
}

TEST(Mpu9250Driver, Mpu6500RunsWithoutMagnetometer) {
    Mpu9250EmulatorConfig ec;
    ec.who_am_i = 0x70;
    Rig rig(ec);
    Mpu9250 imu(rig.emu, rig.clock);
    ASSERT_FALSE(imu.init()) << imu.status().last_error;
    EXPECT_EQ(imu.identity().chip, ImuChip::mpu6500);
    EXPECT_FALSE(imu.identity().magnetometer);
    EXPECT_NE(imu.identity().note.find("no magnetometer"), std::string::npos);
    for (const auto& t : rig.emu.log()) EXPECT_NE(t.addr7, 0x0C) << "an MPU-6500 has no AK8963 to talk to";
    ImuSample s;
    ASSERT_FALSE(imu.read(s)) << imu.status().last_error;
    EXPECT_FALSE(s.mag_uT.has_value());
    EXPECT_NEAR(s.acc_mps2.z(), kG, 0.01);
}

TEST(Mpu9250Driver, RefusesAnUnknownChipNamingWhatItRead) {
    Mpu9250EmulatorConfig ec;
    ec.who_am_i = 0x12;
    Rig rig(ec);
    Mpu9250 imu(rig.emu, rig.clock);
    EXPECT_EQ(imu.init(), make_error_code(Errc::wrong_chip));
    const std::string& m = imu.status().last_error;
    EXPECT_NE(m.find("read 0x12"), std::string::npos) << m;
    EXPECT_NE(m.find("0x71 (MPU-9250)"), std::string::npos) << m;
    EXPECT_NE(m.find("emulated I2C bus"), std::string::npos) << m;
    // Nothing was written to a chip that is not ours.
    EXPECT_TRUE(writes_in(rig.emu.log()).empty());
    ImuSample s;
    EXPECT_EQ(imu.read(s), make_error_code(Errc::busy));
}

TEST(Mpu9250Driver, WrongChangedWhoAmIIsSeenAtTheNextInit) {
    Rig rig;
    Mpu9250 imu(rig.emu, rig.clock);
    ASSERT_FALSE(imu.init());
    rig.emu.set_who_am_i(0x68);  // an MPU-6050 answering instead
    EXPECT_EQ(imu.init(), make_error_code(Errc::wrong_chip));
    EXPECT_NE(imu.status().last_error.find("read 0x68"), std::string::npos);
}

TEST(Mpu9250Driver, RefusesUnsupportedConfigurationsWithAReason) {
    Rig rig;
    auto refused = [&](const Mpu9250Config& c, const char* words) {
        Mpu9250 imu(rig.emu, rig.clock, c);
        const auto ec = imu.init();
        EXPECT_EQ(ec, make_error_code(Errc::bad_argument)) << words;
        EXPECT_NE(imu.status().last_error.find(words), std::string::npos) << imu.status().last_error;
    };
    Mpu9250Config c;
    c.sample_rate_hz = 300;
    refused(c, "nearest: 250 or 333.333 Hz");
    c.sample_rate_hz = 2000;
    refused(c, "not 1000/(1+SMPLRT_DIV)");
    c.sample_rate_hz = 3;
    refused(c, "not 1000/(1+SMPLRT_DIV)");
    c = {};
    c.accel_range_g = 3;
    refused(c, "accelerometer range 3 g");
    c = {};
    c.gyro_range_dps = 300;
    refused(c, "gyro range 300 dps");
    c = {};
    c.dlpf_bandwidth_hz = 250;
    refused(c, "DLPF bandwidth 250 Hz");
    c = {};
    c.max_retries = 100;
    refused(c, "max_retries 100");
    c = {};
    c.i2c_address = 0x0C;
    refused(c, "I2C address 0x0C");
    c = {};
    c.data_ready = DataReadyMode::interrupt;
    refused(c, "needs the INT line");
    EXPECT_TRUE(rig.emu.log().empty()) << "a bad configuration must not touch the chip";

    // The rates the divider can make are accepted, including the non-integer ones.
    for (double hz : {1000.0, 500.0, 1000.0 / 3.0, 100.0, 20.0, 1000.0 / 256.0}) {
        Mpu9250::RegisterValues rv;
        std::string why;
        c = {};
        c.sample_rate_hz = hz;
        EXPECT_FALSE(Mpu9250::registers_for(c, rv, why)) << hz << ": " << why;
        EXPECT_NEAR(1000.0 / (1 + rv.smplrt_div), hz, 1e-9);
    }
}

// Scaling for every range: the driver's output equals what the emulator was given, within half
// a count, and the raw registers carry the datasheet's sensitivities.
class Mpu9250Ranges : public ::testing::TestWithParam<std::tuple<int, int>> {};

TEST_P(Mpu9250Ranges, ScalesToSiWithinHalfACount) {
    const auto [acc_g, gyro_dps] = GetParam();
    Rig rig;
    rig.value.acc_mps2 = {0.3 * acc_g * kG, -0.7 * acc_g * kG, kG};
    const double gyro_full_rads = gyro_dps * std::numbers::pi / 180.0;
    rig.value.gyro_rads = {0.25 * gyro_full_rads, -0.5 * gyro_full_rads, 0.9 * gyro_full_rads};
    Mpu9250Config cfg;
    cfg.accel_range_g = acc_g;
    cfg.gyro_range_dps = gyro_dps;
    Mpu9250 imu(rig.emu, rig.clock, cfg);
    ASSERT_FALSE(imu.init()) << imu.status().last_error;
    ImuSample s;
    ASSERT_FALSE(imu.read(s)) << imu.status().last_error;

    const double acc_lsb_mps2 = kG * acc_g / 32768.0;
    const double gyro_lsb_per_dps = gyro_dps == 250 ? 131.0 : gyro_dps == 500 ? 65.5 : gyro_dps == 1000 ? 32.8 : 16.4;
    const double gyro_lsb_rads = std::numbers::pi / 180.0 / gyro_lsb_per_dps;
    for (int i = 0; i < 3; ++i) {
        EXPECT_NEAR(s.acc_mps2[i], rig.value.acc_mps2[i], 0.5 * acc_lsb_mps2 + 1e-12) << i;
        EXPECT_NEAR(s.gyro_rads[i], rig.value.gyro_rads[i], 0.5 * gyro_lsb_rads + 1e-12) << i;
    }
    // 1 g on z is 16384 / (range / 2) counts, big-endian in ACCEL_ZOUT_H/L.
    const int z_counts = (rig.emu.mpu_register(mpu9250::ACCEL_ZOUT_H) << 8) | rig.emu.mpu_register(mpu9250::ACCEL_ZOUT_L);
    EXPECT_EQ(z_counts, 32768 / acc_g);
    EXPECT_EQ(imu.status().saturated_samples, 0u);
}

INSTANTIATE_TEST_SUITE_P(AllRanges, Mpu9250Ranges,
                         ::testing::Combine(::testing::Values(2, 4, 8, 16), ::testing::Values(250, 500, 1000, 2000)));

TEST(Mpu9250Driver, GyroRegistersCarryTheDatasheetSensitivity) {
    Rig rig;
    rig.value.gyro_rads = {0, 0, 1.0};  // a turn about body z at 1 rad/s = 57.2958 dps
    Mpu9250Config cfg;
    cfg.gyro_range_dps = 250;
    Mpu9250 imu(rig.emu, rig.clock, cfg);
    ASSERT_FALSE(imu.init());
    ImuSample s;
    ASSERT_FALSE(imu.read(s));
    const auto z = static_cast<std::int16_t>((rig.emu.mpu_register(mpu9250::GYRO_ZOUT_H) << 8) |
                                             rig.emu.mpu_register(mpu9250::GYRO_ZOUT_L));
    EXPECT_EQ(z, 7506);  // 57.2958 * 131 LSB/dps
    EXPECT_NEAR(s.gyro_rads.z(), 1.0, 1e-3);
    EXPECT_DOUBLE_EQ(s.gyro_rads.x(), 0.0);
    EXPECT_DOUBLE_EQ(s.gyro_rads.y(), 0.0);
}

TEST(Mpu9250Driver, SaturatesAtFullScaleAndCountsIt) {
    Rig rig;
    rig.value.acc_mps2 = {0, 0, 3 * kG};  // beyond +-2 g
    Mpu9250Config cfg;
    cfg.accel_range_g = 2;
    Mpu9250 imu(rig.emu, rig.clock, cfg);
    ASSERT_FALSE(imu.init());
    ImuSample s;
    ASSERT_FALSE(imu.read(s));
    EXPECT_NEAR(s.acc_mps2.z(), 32767 * kG * 2 / 32768.0, 1e-9);
    EXPECT_EQ(imu.status().saturated_samples, 1u);
}

TEST(Mpu9250Driver, MagnetometerInBodyFrameWithAsa) {
    Rig rig;
    Mpu9250Config cfg;
    cfg.sample_rate_hz = 100;
    Mpu9250 imu(rig.emu, rig.clock, cfg);
    ASSERT_FALSE(imu.init());
    ImuSample s;
    int with_mag = 0;
    for (int i = 0; i < 5; ++i) {
        ASSERT_FALSE(imu.read(s)) << imu.status().last_error;
        if (!s.mag_uT) continue;
        ++with_mag;
        for (int k = 0; k < 3; ++k) {
            // Body x is the chip's y (ASAY 0xB4), body y its x (ASAX 0xB0), body z its z (ASAZ 0xAA).
            constexpr std::uint8_t kAsaOfBodyAxis[3] = {0xB4, 0xB0, 0xAA};
            const double asa = ak8963::asa_factor(kAsaOfBodyAxis[k]);
            EXPECT_NEAR((*s.mag_uT)[k], (*rig.value.mag_uT)[k], 0.15 * asa) << k;
        }
    }
    EXPECT_GE(with_mag, 4);
    // In the chip's own axes: x_mag = y_body = 20 uT, y_mag = x_body = 10 uT, z_mag = -z_body
    // = 30 uT, each divided by 0.15 uT/LSB and its ASA factor; little-endian.
    auto le = [&](std::uint8_t r) {
        return static_cast<std::int16_t>((rig.emu.ak_register(static_cast<std::uint8_t>(r + 1)) << 8) | rig.emu.ak_register(r));
    };
    EXPECT_EQ(le(ak8963::HXL), std::lround(20.0 / (0.15 * ak8963::asa_factor(0xB0))));
    EXPECT_EQ(le(ak8963::HYL), std::lround(10.0 / (0.15 * ak8963::asa_factor(0xB4))));
    EXPECT_EQ(le(ak8963::HZL), std::lround(30.0 / (0.15 * ak8963::asa_factor(0xAA))));
}

TEST(Mpu9250Driver, AsaIsApplied) {
    // The same field through two parts with very different fuse-ROM values reads the same; the
    // raw counts differ by the ratio of the adjustments.
    Mpu9250EmulatorConfig low, high;
    low.asa = {128, 128, 128};   // x1.0
    high.asa = {255, 255, 0};    // x1.496, x1.496, x0.5
    Rig a(low), b(high);
    Mpu9250 ia(a.emu, a.clock), ib(b.emu, b.clock);
    ASSERT_FALSE(ia.init());
    ASSERT_FALSE(ib.init());
    ImuSample sa, sb;
    for (int i = 0; i < 3; ++i) {
        ASSERT_FALSE(ia.read(sa));
        ASSERT_FALSE(ib.read(sb));
    }
    ASSERT_TRUE(sa.mag_uT && sb.mag_uT);
    for (int k = 0; k < 3; ++k) {
        EXPECT_NEAR((*sa.mag_uT)[k], (*a.value.mag_uT)[k], 0.075 + 1e-9);
        EXPECT_NEAR((*sb.mag_uT)[k], (*b.value.mag_uT)[k], 0.075 * 1.5 + 1e-9);
    }
    EXPECT_EQ(ib.identity().asa, (std::array<std::uint8_t, 3>{255, 255, 0}));
    EXPECT_NE(a.emu.ak_register(ak8963::HXL), b.emu.ak_register(ak8963::HXL));
}

TEST(Mpu9250Driver, MagAxisMappingPerAxis) {
    const Eigen::Vector3d fields[] = {{40, 0, 0}, {0, 40, 0}, {0, 0, 40}, {-25, 35, -45}};
    for (const auto& f : fields) {
        Rig rig;
        rig.value.mag_uT = f;
        Mpu9250 imu(rig.emu, rig.clock);
        ASSERT_FALSE(imu.init());
        ImuSample s;
        for (int i = 0; i < 3; ++i) ASSERT_FALSE(imu.read(s));
        ASSERT_TRUE(s.mag_uT);
        EXPECT_LT((*s.mag_uT - f).cwiseAbs().maxCoeff(), 0.15 * 1.19) << f.transpose() << " -> " << s.mag_uT->transpose();
    }
    // And the chip sees body z as its -z.
    Rig rig;
    rig.value.mag_uT = Eigen::Vector3d(0, 0, 40);
    Mpu9250 imu(rig.emu, rig.clock);
    ASSERT_FALSE(imu.init());
    ImuSample s;
    for (int i = 0; i < 3; ++i) ASSERT_FALSE(imu.read(s));
    EXPECT_GE(rig.emu.ak_register(ak8963::HZH), 0x80) << "z_mag must be negative";
}

TEST(Mpu9250Driver, OverflowDropsTheFieldAndIsCounted) {
    Rig rig;
    // Each axis is within range, but |x| + |y| + |z| >= 4912 uT sets HOFL.
    rig.value.mag_uT = Eigen::Vector3d(3000, 2000, 0);
    Mpu9250 imu(rig.emu, rig.clock);
    ASSERT_FALSE(imu.init());
    ImuSample s;
    for (int i = 0; i < 4; ++i) {
        ASSERT_FALSE(imu.read(s));
        EXPECT_FALSE(s.mag_uT.has_value());
    }
    EXPECT_GE(imu.status().mag_overflows, 3u);
    EXPECT_EQ(imu.status().mag_samples, 0u);
    // Back in range, the field comes back.
    rig.value.mag_uT = Eigen::Vector3d(30, 20, 0);
    for (int i = 0; i < 3; ++i) ASSERT_FALSE(imu.read(s));
    EXPECT_TRUE(s.mag_uT.has_value());
}

TEST(Mpu9250Driver, PollingGivesEverySampleOnceAtItsTime) {
    Rig rig;
    Mpu9250Config cfg;
    cfg.sample_rate_hz = 200;
    Mpu9250 imu(rig.emu, rig.clock, cfg);
    ASSERT_FALSE(imu.init());
    rig.tag_samples = true;
    std::vector<double> t;
    std::vector<long> tag;
    ImuSample s;
    const int served_before = rig.served;
    for (int i = 0; i < 50; ++i) {
        ASSERT_FALSE(imu.read(s)) << imu.status().last_error;
        t.push_back(s.t_s);
        tag.push_back(std::lround(s.gyro_rads.x() / 0.001));
    }
    EXPECT_EQ(rig.served - served_before, 50) << "one source sample per sample time";
    for (std::size_t i = 1; i < tag.size(); ++i) EXPECT_EQ(tag[i], tag[i - 1] + 1) << "no repeat, no skip";
    for (std::size_t i = 1; i < t.size(); ++i) EXPECT_NEAR(t[i] - t[i - 1], 0.005, 0.0005 + 1e-9);
    EXPECT_EQ(imu.status().samples, 50u);
    // 200 Hz IMU, 100 Hz magnetometer: about every other sample has a field.
    EXPECT_NEAR(static_cast<double>(imu.status().mag_samples), 25.0, 1.0);
    EXPECT_EQ(imu.status().read_errors, 0u);
}

TEST(Mpu9250Driver, InterruptModeWaitsForTheIntEdge) {
    Rig rig;
    Mpu9250Config cfg;
    cfg.sample_rate_hz = 100;
    cfg.data_ready = DataReadyMode::interrupt;
    cfg.int_line = &rig.emu.int_line();
    Mpu9250 imu(rig.emu, rig.clock, cfg);
    ASSERT_FALSE(imu.init()) << imu.status().last_error;
    rig.emu.clear_log();
    std::vector<double> t;
    ImuSample s;
    for (int i = 0; i < 20; ++i) {
        ASSERT_FALSE(imu.read(s)) << imu.status().last_error;
        t.push_back(s.t_s);
    }
    // Edges come exactly at the sample times.
    for (std::size_t i = 1; i < t.size(); ++i) EXPECT_NEAR(t[i] - t[i - 1], 0.01, 1e-9);
    int status_reads = 0;
    for (const auto& x : rig.emu.log())
        if (x.addr7 == 0x68 && x.tx == std::vector<std::uint8_t>{mpu9250::INT_STATUS}) ++status_reads;
    EXPECT_EQ(status_reads, 20) << "one INT_STATUS check per edge, no polling";
    EXPECT_GE(imu.status().mag_samples, 18u);
    EXPECT_EQ(imu.status().stale_edges, 0u);
}

TEST(Mpu9250Driver, ALateReaderInInterruptModeNeverGetsASampleTwice) {
    Rig rig;
    rig.tag_samples = true;
    Mpu9250Config cfg;
    cfg.sample_rate_hz = 100;
    cfg.data_ready = DataReadyMode::interrupt;
    cfg.int_line = &rig.emu.int_line();
    Mpu9250 imu(rig.emu, rig.clock, cfg);
    ASSERT_FALSE(imu.init());
    ImuSample s;
    long last_tag = -1;
    for (int i = 0; i < 10; ++i) {
        ASSERT_FALSE(imu.read(s)) << imu.status().last_error;
        const long tag = std::lround(s.gyro_rads.x() / 0.001);
        EXPECT_GT(tag, last_tag) << "sample delivered twice";
        last_tag = tag;
        rig.clock.advance(std::chrono::milliseconds(25));  // busy elsewhere: two or three edges queue up
    }
    // Catching up: the queued edges are for data already read and are skipped, then the reads
    // follow the sample times again.
    std::vector<double> t;
    for (int i = 0; i < 5; ++i) {
        ASSERT_FALSE(imu.read(s)) << imu.status().last_error;
        const long tag = std::lround(s.gyro_rads.x() / 0.001);
        // The first read still finds the newest of the samples that came while it was away.
        if (i == 0) EXPECT_GT(tag, last_tag) << "sample delivered twice";
        else EXPECT_EQ(tag, last_tag + 1) << "sample delivered twice or skipped";
        last_tag = tag;
        t.push_back(s.t_s);
    }
    EXPECT_GT(imu.status().stale_edges, 5u);
    for (std::size_t i = 1; i < t.size(); ++i) EXPECT_NEAR(t[i] - t[i - 1], 0.01, 1e-9);
}

TEST(Mpu9250Driver, NackIsRetriedCountedThenReportedWithTheDevice) {
    Rig rig;
    Mpu9250Config cfg;
    cfg.max_retries = 2;
    Mpu9250 imu(rig.emu, rig.clock, cfg);
    ASSERT_FALSE(imu.init());
    ImuSample s;
    // A glitch shorter than the retries is absorbed, but counted.
    rig.emu.nack_next(2);
    ASSERT_FALSE(imu.read(s)) << imu.status().last_error;
    EXPECT_EQ(imu.status().read_errors, 2u);
    EXPECT_EQ(imu.status().retries, 2u);

    rig.emu.set_nack_all(true);
    s.t_s = -1;
    const auto ec = imu.read(s);
    EXPECT_EQ(ec, make_error_code(Errc::nack));
    EXPECT_EQ(s.t_s, -1) << "no sample is produced on failure";
    EXPECT_EQ(imu.status().read_errors, 2u + 3u);
    EXPECT_EQ(imu.status().retries, 2u + 2u);
    EXPECT_EQ(imu.status().consecutive_failures, 1u);
    const std::string& m = imu.status().last_error;
    EXPECT_NE(m.find("MPU-9250 at 0x68 on emulated I2C bus"), std::string::npos) << m;
    EXPECT_NE(m.find("3 attempts"), std::string::npos) << m;
    EXPECT_NE(m.find("did not acknowledge"), std::string::npos) << m;
    EXPECT_TRUE(imu.read(s));
    EXPECT_EQ(imu.status().consecutive_failures, 2u);

    rig.emu.set_nack_all(false);
    ASSERT_FALSE(imu.read(s));
    EXPECT_EQ(imu.status().consecutive_failures, 0u);
}

TEST(Mpu9250Driver, StuckDataIsNoDataNotARepeat) {
    for (const auto mode : {DataReadyMode::poll, DataReadyMode::interrupt}) {
        Rig rig;
        Mpu9250Config cfg;
        cfg.sample_rate_hz = 100;
        cfg.data_ready = mode;
        cfg.int_line = &rig.emu.int_line();
        Mpu9250 imu(rig.emu, rig.clock, cfg);
        ASSERT_FALSE(imu.init());
        ImuSample s;
        ASSERT_FALSE(imu.read(s));
        rig.emu.set_stuck(true);
        const auto t0 = rig.clock.now();
        EXPECT_EQ(imu.read(s), make_error_code(Errc::no_data));
        const double waited_s = std::chrono::duration<double>(rig.clock.now() - t0).count();
        EXPECT_GE(waited_s, 0.025 - 1e-9);
        EXPECT_LE(waited_s, 0.030);
        EXPECT_EQ(imu.status().data_ready_timeouts, 1u);
        EXPECT_NE(imu.status().last_error.find("stopped producing data"), std::string::npos) << imu.status().last_error;
        rig.emu.set_stuck(false);
        EXPECT_FALSE(imu.read(s)) << imu.status().last_error;
    }
}

TEST(Mpu9250Driver, MissingMagnetometerIsReported) {
    Mpu9250EmulatorConfig ec;
    ec.magnetometer = false;
    Rig rig(ec);
    Mpu9250 imu(rig.emu, rig.clock);
    EXPECT_EQ(imu.init(), make_error_code(Errc::nack));
    const std::string& m = imu.status().last_error;
    EXPECT_NE(m.find("AK8963 at 0x0C"), std::string::npos) << m;
    EXPECT_NE(m.find("use_magnetometer = false"), std::string::npos) << m;

    Mpu9250Config cfg;
    cfg.use_magnetometer = false;
    Mpu9250 without(rig.emu, rig.clock, cfg);
    ASSERT_FALSE(without.init()) << without.status().last_error;
    ImuSample s;
    ASSERT_FALSE(without.read(s));
    EXPECT_FALSE(s.mag_uT);
}

TEST(Mpu9250Driver, Ad0HighAddress) {
    Mpu9250EmulatorConfig ec;
    ec.ad0_high = true;
    Rig rig(ec);
    Mpu9250 wrong(rig.emu, rig.clock);
    EXPECT_EQ(wrong.init(), make_error_code(Errc::nack));
    EXPECT_NE(wrong.status().last_error.find("reading WHO_AM_I"), std::string::npos);
    Mpu9250Config cfg;
    cfg.i2c_address = 0x69;
    Mpu9250 right(rig.emu, rig.clock, cfg);
    EXPECT_FALSE(right.init()) << right.status().last_error;
}

}  // namespace
}  // namespace reckon::hw

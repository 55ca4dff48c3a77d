#include "node/probe.hpp"

#include <gtest/gtest.h>

#include <sstream>

namespace reckon::node {
namespace {

ProbeOptions emulated() {
    ProbeOptions o;
    o.imu.imu = "sim:square-4";
    o.imu.fast = true;
    o.radio.kind = hw::LoraRadioSetup::Kind::emulated;
    o.samples = 3;
    return o;
}

TEST(Probe, ReportsTheEmulatedChipsTheirCalibrationAndTheNoiseFloor) {
    std::ostringstream out, err;
    EXPECT_EQ(run_probe(emulated(), out, err), 0) << err.str();
    const std::string s = out.str();
    EXPECT_NE(s.find("WHO_AM_I 0x71"), std::string::npos) << s;
    EXPECT_NE(s.find("AK8963 (WIA 0x48) ASA 0xB0 0xB4 0xAA"), std::string::npos) << s;
    EXPECT_NE(s.find("sample 3:"), std::string::npos) << s;
    EXPECT_NE(s.find("RegVersion 0x12"), std::string::npos) << s;
    EXPECT_NE(s.find("noise floor RSSI: -120.0 dBm"), std::string::npos) << s;
    EXPECT_TRUE(err.str().empty()) << err.str();
}

TEST(Probe, MissingDevicesFailNamingEachAndWhatToCheck) {
    ProbeOptions o;
    o.imu.imu = "mpu9250";
    o.imu.i2c = "/dev/i2c-reckon-missing";
    o.radio.kind = hw::LoraRadioSetup::Kind::sx127x;
    o.radio.spi = "/dev/spidev-reckon-missing";
    std::ostringstream out, err;
    EXPECT_EQ(run_probe(o, out, err), 1);
    const std::string e = err.str();
    EXPECT_NE(e.find("/dev/i2c-reckon-missing"), std::string::npos) << e;
    EXPECT_NE(e.find("errno 2"), std::string::npos) << e;
    EXPECT_NE(e.find("is I2C enabled"), std::string::npos) << e;
    EXPECT_NE(e.find("/dev/spidev-reckon-missing"), std::string::npos) << e;
}

TEST(Probe, ARateTheDividerCannotMakeIsRefusedBeforeAnyBusTraffic) {
    ProbeOptions o = emulated();
    o.imu.rate_hz = 30.0;
    std::ostringstream out, err;
    EXPECT_EQ(run_probe(o, out, err), 1);
    EXPECT_NE(err.str().find("1000/N"), std::string::npos) << err.str();
}

}  // namespace
}  // namespace reckon::node

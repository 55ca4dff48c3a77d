#include "common/wire/lora_airtime.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

namespace reckon {
namespace {

LoraModulation at(int sf, double bw_hz = 125000.0) {
    LoraModulation m;
    m.spreading_factor = sf;
    m.bandwidth_hz = bw_hz;
    return m;
}

TEST(LoraAirtime, SymbolTimeIsTwoToTheSfOverBandwidth) {
    EXPECT_DOUBLE_EQ(symbol_time_s(at(7)), 1.024e-3);
    EXPECT_DOUBLE_EQ(symbol_time_s(at(12)), 32.768e-3);
    EXPECT_DOUBLE_EQ(symbol_time_s(at(9, 500000.0)), 1.024e-3);
}

// The issue's figures: SF7/125 kHz/4/5, 8-symbol preamble, explicit header, CRC, 16 bytes is
// (8 + 4.25 + 38) symbols of 1.024 ms; SF12 with LDRO is (12.25 + 28) * 32.768 ms.
TEST(LoraAirtime, IssueExamplesSf7AndSf12With16Bytes) {
    EXPECT_EQ(payload_symbols(at(7), 16), 38);
    EXPECT_NEAR(time_on_air_s(at(7), 16) * 1e3, 51.456, 1e-9);
    EXPECT_EQ(payload_symbols(at(12), 16), 28);
    EXPECT_NEAR(time_on_air_s(at(12), 16) * 1e3, 1318.912, 1e-9);
}

// Semtech LoRa calculator / TTN airtime figures for a 23-byte PHY payload (10 bytes of
// application data plus 13 of LoRaWAN overhead) at 125 kHz, CR 4/5: 61.7, 205.8, 370.7,
// 823.3 (LDRO) and 1482.8 ms (LDRO) at SF7, SF9, SF10, SF11 and SF12.
TEST(LoraAirtime, PublishedLoRaWanExamples) {
    EXPECT_NEAR(time_on_air_s(at(7), 23) * 1e3, 61.696, 1e-6);
    EXPECT_NEAR(time_on_air_s(at(9), 23) * 1e3, 205.824, 1e-6);
    EXPECT_NEAR(time_on_air_s(at(10), 23) * 1e3, 370.688, 1e-6);
    EXPECT_NEAR(time_on_air_s(at(11), 23) * 1e3, 823.296, 1e-6);
    EXPECT_NEAR(time_on_air_s(at(12), 23) * 1e3, 1482.752, 1e-6);
}

TEST(LoraAirtime, LowDataRateOptimiseFollowsTheSixteenMillisecondRule) {
    EXPECT_FALSE(low_data_rate_optimize_on(at(10)));        // 8.2 ms
    EXPECT_TRUE(low_data_rate_optimize_on(at(11)));         // 16.4 ms
    EXPECT_TRUE(low_data_rate_optimize_on(at(12, 250e3)));  // 16.4 ms
    EXPECT_FALSE(low_data_rate_optimize_on(at(11, 250e3)));
    LoraModulation forced = at(12);
    forced.low_data_rate_optimize = false;
    EXPECT_FALSE(low_data_rate_optimize_on(forced));
    // Without LDRO each block carries 4 more bits: fewer symbols than with it.
    EXPECT_LT(time_on_air_s(forced, 16), time_on_air_s(at(12), 16));
    EXPECT_EQ(payload_symbols(forced, 16), 23);  // ceil(124 / 48) = 3 blocks of 5
}

TEST(LoraAirtime, HeaderCrcCodingRateAndPreambleCount) {
    LoraModulation m = at(7);
    m.crc_on = false;
    EXPECT_EQ(payload_symbols(m, 16), 33);  // ceil(128 / 28) = 5 blocks
    m = at(7);
    m.coding_rate_denominator = 8;
    EXPECT_EQ(payload_symbols(m, 16), 56);  // 6 blocks of 8
    m = at(7);
    m.preamble_symbols = 16;
    EXPECT_NEAR(time_on_air_s(m, 16) - time_on_air_s(at(7), 16), 8 * 1.024e-3, 1e-12);
    m = at(7);
    m.explicit_header = false;
    EXPECT_EQ(payload_symbols(m, 16), 33);  // ceil(124 / 28) = 5 blocks
    // An empty payload still has the 8 fixed symbols.
    EXPECT_GE(payload_symbols(at(12), 0), 8);
}

TEST(LoraAirtime, Sf6NeedsImplicitHeader) {
    LoraModulation m = at(6);
    EXPECT_THROW(time_on_air_s(m, 10), std::invalid_argument);
    m.explicit_header = false;
    EXPECT_EQ(payload_symbols(m, 10), 28);  // ceil(80 / 24) = 4 blocks of 5
    EXPECT_NEAR(time_on_air_s(m, 10) * 1e3, 40.25 * 0.512, 1e-9);
}

TEST(LoraAirtime, RefusesWhatTheModemCannotDo) {
    EXPECT_THROW(time_on_air_s(at(13), 10), std::invalid_argument);
    EXPECT_THROW(time_on_air_s(at(5), 10), std::invalid_argument);
    EXPECT_THROW(time_on_air_s(at(7, 0.0), 10), std::invalid_argument);
    EXPECT_THROW(time_on_air_s(at(7), 256), std::invalid_argument);
    LoraModulation m = at(7);
    m.coding_rate_denominator = 9;
    EXPECT_THROW(time_on_air_s(m, 10), std::invalid_argument);
    m = at(7);
    m.preamble_symbols = 5;
    EXPECT_THROW(time_on_air_s(m, 10), std::invalid_argument);
    try {
        time_on_air_s(at(13), 10);
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("13"), std::string::npos);
    }
}

}  // namespace
}  // namespace reckon

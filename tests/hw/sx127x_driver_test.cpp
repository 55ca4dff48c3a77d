#include "common/hw/clock.hpp"
#include "common/hw/hw_error.hpp"
#include "common/hw/sx127x/sx1276_emulator.hpp"
#include "common/hw/sx127x/sx127x_driver.hpp"
#include "common/hw/sx127x/sx127x_registers.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <vector>

namespace reckon::hw {
namespace {

using namespace std::chrono_literals;
using namespace sx127x;
using W = Sx1276Emulator::RegisterWrite;

struct Bench {
    ManualClock clock;
    Sx1276Emulator chip{clock};
    Sx127x radio{chip, chip.reset(), chip.dio0(), clock};
};

std::uint8_t last_write(const Sx1276Emulator& chip, std::uint8_t reg) {
    const auto& log = chip.write_log();
    for (auto it = log.rbegin(); it != log.rend(); ++it)
        if (it->reg == reg) return it->value;
    ADD_FAILURE() << "register " << int(reg) << " never written";
    return 0;
}

TEST(Sx127xDriver, InitResetsChecksVersionAndEntersLoRaStandby) {
    Bench b;
    // Scribble on the chip so that the reset is observable.
    const std::uint8_t v = 0x55;
    ASSERT_FALSE(spi_write_register(b.chip, RegSyncWord, v));
    const std::size_t resets_before = b.chip.reset_count();
    b.chip.clear_write_log();

    ASSERT_FALSE(b.radio.init()) << b.radio.last_error();
    EXPECT_EQ(b.chip.reset_count(), resets_before + 1);
    EXPECT_EQ(b.chip.peek(RegSyncWord), 0x12);  // back to its reset value
    EXPECT_EQ(b.radio.version(), 0x12);
    // 200 us pulse + 5 ms start-up, on the manual clock.
    EXPECT_GE(b.clock.now(), 5200us);
    EXPECT_EQ(b.chip.write_log(), (std::vector<W>{{RegOpMode, 0x00}, {RegOpMode, 0x80}, {RegOpMode, 0x81}}));
    EXPECT_EQ(b.chip.peek(RegOpMode), 0x81);
}

TEST(Sx127xDriver, ShortResetPulseDoesNotResetTheEmulator) {
    Bench b;
    const std::size_t before = b.chip.reset_count();
    ASSERT_FALSE(b.chip.reset().set(false));
    b.clock.advance(50us);
    ASSERT_FALSE(b.chip.reset().set(true));
    EXPECT_EQ(b.chip.reset_count(), before);
    bool fired = true;
    EXPECT_EQ(b.chip.reset().wait_edge(1ms, fired), make_error_code(Errc::wrong_direction));
}

TEST(Sx127xDriver, MissingChipIsRefusedWithTheValueRead) {
    Bench b;
    b.chip.set_fault(Sx1276Fault::no_chip);
    EXPECT_EQ(b.radio.init(), make_error_code(Errc::wrong_chip));
    EXPECT_NE(b.radio.last_error().find("0x00"), std::string::npos) << b.radio.last_error();
    EXPECT_NE(b.radio.last_error().find("0x12"), std::string::npos);
    EXPECT_EQ(b.radio.version(), 0x00);
    EXPECT_EQ(b.radio.configure(LoraConfig{}), make_error_code(Errc::busy));
}

TEST(Sx127xDriver, LongRangeModeChangesOnlyInSleep) {
    Bench b;
    ASSERT_FALSE(spi_write_register(b.chip, RegOpMode, 0x81));  // from FSK standby: refused
    EXPECT_EQ(b.chip.peek(RegOpMode), 0x01);
    ASSERT_FALSE(spi_write_register(b.chip, RegOpMode, 0x00));
    ASSERT_FALSE(spi_write_register(b.chip, RegOpMode, 0x80));
    EXPECT_EQ(b.chip.peek(RegOpMode), 0x80);
}

TEST(Sx127xDriver, FrfFor868And433And915) {
    EXPECT_EQ(sx127x_frf_from_hz(868'100'000), 0xD90666u);
    EXPECT_EQ(sx127x_frf_from_hz(433'000'000), 0x6C4000u);
    EXPECT_EQ(sx127x_frf_from_hz(915'000'000), 0xE4C000u);
    EXPECT_EQ(sx127x_frf_from_hz(434'000'000), 0x6C8000u);  // the chip's reset value

    Bench b;
    ASSERT_FALSE(b.radio.init());
    LoraConfig c;
    ASSERT_FALSE(b.radio.configure(c)) << b.radio.last_error();
    EXPECT_EQ(b.chip.peek(RegFrfMsb), 0xD9);
    EXPECT_EQ(b.chip.peek(RegFrfMid), 0x06);
    EXPECT_EQ(b.chip.peek(RegFrfLsb), 0x66);
    EXPECT_EQ(b.chip.peek(RegOpMode) & OpModeLowFrequencyModeOn, 0);
    EXPECT_EQ(b.chip.peek(RegLna), 0x23);  // max gain, HF boost

    c.frequency_hz = 433'000'000;
    ASSERT_FALSE(b.radio.configure(c));
    EXPECT_EQ(b.chip.peek(RegFrfMsb), 0x6C);
    EXPECT_EQ(b.chip.peek(RegFrfMid), 0x40);
    EXPECT_EQ(b.chip.peek(RegFrfLsb), 0x00);
    EXPECT_EQ(b.chip.peek(RegOpMode), 0x89);  // LoRa, LF registers, standby
    EXPECT_EQ(b.chip.peek(RegLna), 0x20);

    c.frequency_hz = 915'000'000;
    ASSERT_FALSE(b.radio.configure(c));
    EXPECT_EQ(b.chip.peek(RegFrfMsb), 0xE4);
    EXPECT_EQ(b.chip.peek(RegFrfMid), 0xC0);
    EXPECT_EQ(b.chip.peek(RegFrfLsb), 0x00);
}

TEST(Sx127xDriver, ModemRegistersForTheDefaultConfiguration) {
    Bench b;
    ASSERT_FALSE(b.radio.init());
    LoraConfig c;
    c.sync_word = SyncWordLoRaWanPublic;
    c.preamble_symbols = 0x0123;
    ASSERT_FALSE(b.radio.configure(c));
    EXPECT_EQ(b.chip.peek(RegModemConfig1), 0x72);  // 125 kHz, 4/5, explicit
    EXPECT_EQ(b.chip.peek(RegModemConfig2), 0x74);  // SF7, CRC on
    EXPECT_EQ(b.chip.peek(RegModemConfig3), 0x04);  // AGC on, LDRO off
    EXPECT_EQ(b.chip.peek(RegPreambleMsb), 0x01);
    EXPECT_EQ(b.chip.peek(RegPreambleLsb), 0x23);
    EXPECT_EQ(b.chip.peek(RegSyncWord), 0x34);
    EXPECT_EQ(b.chip.peek(RegDetectOptimize), 0xC3);
    EXPECT_EQ(b.chip.peek(RegDetectionThreshold), 0x0A);
    EXPECT_EQ(b.chip.peek(RegPaConfig), 0xFC);  // PA_BOOST, 14 dBm = 2 + 12
}

TEST(Sx127xDriver, LowDataRateOptimiseOnAtSf11AndSf12At125kHzOffAtSf7) {
    Bench b;
    ASSERT_FALSE(b.radio.init());
    LoraConfig c;
    for (int sf : {11, 12}) {
        c.spreading_factor = sf;
        ASSERT_FALSE(b.radio.configure(c));
        EXPECT_TRUE(b.chip.peek(RegModemConfig3) & ModemConfig3LowDataRateOptimize) << "SF" << sf;
        EXPECT_EQ(b.chip.peek(RegModemConfig2) >> 4, sf);
    }
    c.spreading_factor = 7;
    ASSERT_FALSE(b.radio.configure(c));
    EXPECT_FALSE(b.chip.peek(RegModemConfig3) & ModemConfig3LowDataRateOptimize);
    c.spreading_factor = 12;
    c.bandwidth_hz = 500'000;  // 8.2 ms symbols: no LDRO
    ASSERT_FALSE(b.radio.configure(c));
    EXPECT_FALSE(b.chip.peek(RegModemConfig3) & ModemConfig3LowDataRateOptimize);
    c.low_data_rate_optimize = true;  // forced
    ASSERT_FALSE(b.radio.configure(c));
    EXPECT_TRUE(b.chip.peek(RegModemConfig3) & ModemConfig3LowDataRateOptimize);
}

TEST(Sx127xDriver, Sf6SetsImplicitHeaderAndDetectionValues) {
    Bench b;
    ASSERT_FALSE(b.radio.init());
    LoraConfig c;
    c.spreading_factor = 6;
    c.explicit_header = false;
    c.implicit_payload_length = 12;
    ASSERT_FALSE(b.radio.configure(c)) << b.radio.last_error();
    EXPECT_EQ(b.chip.peek(RegModemConfig1) & ModemConfig1ImplicitHeaderModeOn, 1);
    EXPECT_EQ(b.chip.peek(RegDetectOptimize), 0xC5);
    EXPECT_EQ(b.chip.peek(RegDetectionThreshold), 0x0C);
    EXPECT_EQ(b.chip.peek(RegPayloadLength), 12);
    const std::vector<std::uint8_t> wrong_length(5, 0x01);
    EXPECT_EQ(b.radio.transmit(wrong_length, 1s), make_error_code(Errc::bad_argument));
}

TEST(Sx127xDriver, OutputPowerOnPaBoostAndRfo) {
    Bench b;
    ASSERT_FALSE(b.radio.init());
    LoraConfig c;
    struct Case {
        bool boost;
        int dbm;
        std::uint8_t pa_config, pa_dac, ocp;
    };
    for (const Case& k : {Case{true, 2, 0xF0, 0x84, 0x2B}, Case{true, 17, 0xFF, 0x84, 0x2B}, Case{true, 20, 0xFF, 0x87, 0x31},
                          Case{true, 18, 0xFD, 0x87, 0x31}, Case{false, 15, 0x7F, 0x84, 0x2B}, Case{false, 0, 0x70, 0x84, 0x2B},
                          Case{false, -4, 0x00, 0x84, 0x2B}}) {
        c.pa_boost = k.boost;
        c.tx_power_dbm = k.dbm;
        ASSERT_FALSE(b.radio.configure(c)) << b.radio.last_error();
        EXPECT_EQ(b.chip.peek(RegPaConfig), k.pa_config) << k.dbm << " dBm boost=" << k.boost;
        EXPECT_EQ(b.chip.peek(RegPaDac), k.pa_dac) << k.dbm;
        EXPECT_EQ(b.chip.peek(RegOcp), k.ocp) << k.dbm;
    }
}

TEST(Sx127xDriver, ConfigurationErrorsNameTheField) {
    Bench b;
    ASSERT_FALSE(b.radio.init());
    struct Case {
        LoraConfig c;
        const char* word;
    };
    std::vector<Case> cases;
    auto add = [&](auto mutate, const char* word) {
        LoraConfig c;
        mutate(c);
        cases.push_back({c, word});
    };
    add([](LoraConfig& c) { c.frequency_hz = 100'000'000; }, "frequency");
    add([](LoraConfig& c) { c.frequency_hz = 1'100'000'000; }, "frequency");
    add([](LoraConfig& c) { c.bandwidth_hz = 100'000; }, "bandwidth");
    add([](LoraConfig& c) { c.frequency_hz = 169'000'000; c.bandwidth_hz = 500'000; }, "169 MHz");
    add([](LoraConfig& c) { c.spreading_factor = 5; }, "spreading factor");
    add([](LoraConfig& c) { c.spreading_factor = 13; }, "spreading factor");
    add([](LoraConfig& c) { c.spreading_factor = 6; }, "SF6");
    add([](LoraConfig& c) { c.coding_rate_denominator = 4; }, "coding rate");
    add([](LoraConfig& c) { c.coding_rate_denominator = 9; }, "coding rate");
    add([](LoraConfig& c) { c.explicit_header = false; }, "implicit_payload_length");
    add([](LoraConfig& c) { c.preamble_symbols = 5; }, "preamble");
    add([](LoraConfig& c) { c.tx_power_dbm = 21; }, "PA_BOOST");
    add([](LoraConfig& c) { c.tx_power_dbm = 1; }, "PA_BOOST");
    add([](LoraConfig& c) { c.pa_boost = false; c.tx_power_dbm = 16; }, "RFO");
    add([](LoraConfig& c) { c.pa_boost = false; c.tx_power_dbm = -5; }, "RFO");
    for (const Case& k : cases) {
        b.chip.clear_write_log();
        EXPECT_EQ(b.radio.configure(k.c), make_error_code(Errc::bad_argument)) << k.word;
        EXPECT_NE(b.radio.last_error().find(k.word), std::string::npos) << b.radio.last_error();
        EXPECT_TRUE(b.chip.write_log().empty()) << "nothing is written for a refused configuration";
    }
}

TEST(Sx127xDriver, RssiAndSnrFormulas) {
    // SNR: signed register / 4.
    EXPECT_DOUBLE_EQ(sx127x_packet_snr_db(0x24), 9.0);
    EXPECT_DOUBLE_EQ(sx127x_packet_snr_db(0xEC), -5.0);
    EXPECT_DOUBLE_EQ(sx127x_packet_snr_db(0x80), -32.0);
    // SNR >= 0: offset + PacketRssi, HF -157, LF -164.
    EXPECT_DOUBLE_EQ(sx127x_packet_rssi_dbm(60, 0x24, false), -97.0);
    EXPECT_DOUBLE_EQ(sx127x_packet_rssi_dbm(60, 0x24, true), -104.0);
    // SNR < 0: PacketSnr * 0.25 is added.
    EXPECT_DOUBLE_EQ(sx127x_packet_rssi_dbm(40, 0xEC, false), -122.0);
    EXPECT_DOUBLE_EQ(sx127x_packet_rssi_dbm(40, 0xEC, true), -129.0);
    EXPECT_DOUBLE_EQ(sx127x_packet_rssi_dbm(40, 0xF6, false), -119.5);  // -2.5 dB
    EXPECT_DOUBLE_EQ(sx127x_current_rssi_dbm(37, false), -120.0);
    EXPECT_DOUBLE_EQ(sx127x_current_rssi_dbm(44, true), -120.0);
}

TEST(Sx127xDriver, TxThatNeverCompletesTimesOutAndReturnsToStandby) {
    Bench b;
    ASSERT_FALSE(b.radio.init());
    ASSERT_FALSE(b.radio.configure(LoraConfig{}));
    b.chip.set_fault(Sx1276Fault::tx_never_completes);
    const auto t0 = b.clock.now();
    const std::vector<std::uint8_t> payload(16, 0xAB);
    EXPECT_EQ(b.radio.transmit(payload, 200ms), make_error_code(Errc::timeout));
    EXPECT_NE(b.radio.last_error().find("TxDone"), std::string::npos) << b.radio.last_error();
    EXPECT_EQ(b.clock.now() - t0, 200ms);
    EXPECT_EQ(b.chip.peek(RegOpMode) & OpModeModeMask, ModeStdby);
    EXPECT_EQ(b.chip.frames_transmitted(), 0u);
}

TEST(Sx127xDriver, TransmitWritesFifoAndTakesTheTimeOnAir) {
    Bench b;
    ASSERT_FALSE(b.radio.init());
    ASSERT_FALSE(b.radio.configure(LoraConfig{}));
    b.chip.clear_write_log();
    const std::vector<std::uint8_t> payload = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16};
    const auto t0 = b.clock.now();
    ASSERT_FALSE(b.radio.transmit(payload, 1s)) << b.radio.last_error();
    EXPECT_EQ(b.clock.now() - t0, 51456us);  // SF7/125k/4/5, 16 bytes
    EXPECT_EQ(b.chip.frames_transmitted(), 1u);
    const auto& log = b.chip.write_log();
    std::vector<std::uint8_t> fifo;
    for (const W& w : log)
        if (w.reg == RegFifo) fifo.push_back(w.value);
    EXPECT_EQ(fifo, payload);
    EXPECT_EQ(last_write(b.chip, RegPayloadLength), 16);
    EXPECT_EQ(last_write(b.chip, RegDioMapping1), Dio0TxDone);
    EXPECT_NE(std::find(log.begin(), log.end(), W{RegOpMode, 0x83}), log.end());  // LoRa TX
    EXPECT_EQ(b.chip.peek(RegIrqFlags), 0x00);                                   // cleared
    EXPECT_EQ(b.chip.peek(RegOpMode), 0x81);
}

TEST(Sx127xDriver, TransmitTimeoutShorterThanTheTimeOnAirAbandonsThePacket) {
    Bench b;
    ASSERT_FALSE(b.radio.init());
    LoraConfig c;
    c.spreading_factor = 12;
    ASSERT_FALSE(b.radio.configure(c));
    const std::vector<std::uint8_t> payload(16, 0x11);
    EXPECT_EQ(b.radio.transmit(payload, 500ms), make_error_code(Errc::timeout));  // needs 1.32 s
    EXPECT_EQ(b.chip.frames_transmitted(), 0u);
    ASSERT_FALSE(b.radio.transmit(payload, 2s));
    EXPECT_EQ(b.chip.frames_transmitted(), 1u);
}

TEST(Sx127xDriver, MisuseIsRefused) {
    Bench b;
    ASSERT_FALSE(b.radio.init());
    const std::vector<std::uint8_t> payload(4, 0);
    EXPECT_EQ(b.radio.transmit(payload, 1s), make_error_code(Errc::busy));
    ASSERT_FALSE(b.radio.configure(LoraConfig{}));
    Packet p;
    bool got = true;
    EXPECT_EQ(b.radio.receive(1s, p, got), make_error_code(Errc::busy));
    EXPECT_FALSE(got);
    double rssi = 0;
    EXPECT_EQ(b.radio.current_rssi_dbm(rssi), make_error_code(Errc::busy));
    EXPECT_EQ(b.radio.transmit({}, 1s), make_error_code(Errc::bad_argument));
    const std::vector<std::uint8_t> big(256, 0);
    EXPECT_EQ(b.radio.transmit(big, 1s), make_error_code(Errc::bad_argument));
    EXPECT_EQ(b.radio.finish_transmit(1s), make_error_code(Errc::busy));
}

TEST(Sx127xDriver, SleepAndStandby) {
    Bench b;
    ASSERT_FALSE(b.radio.init());
    ASSERT_FALSE(b.radio.sleep());
    EXPECT_EQ(b.chip.peek(RegOpMode), 0x80);
    ASSERT_FALSE(b.radio.standby());
    EXPECT_EQ(b.chip.peek(RegOpMode), 0x81);
}

}  // namespace
}  // namespace reckon::hw

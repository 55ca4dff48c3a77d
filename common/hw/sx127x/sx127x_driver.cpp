#include "common/hw/sx127x/sx127x_driver.hpp"

#include "common/hw/hw_error.hpp"
#include "common/hw/spi_registers.hpp"
#include "common/hw/sx127x/sx127x_registers.hpp"
#include "common/wire/lora_airtime.hpp"

#include <array>
#include <cstdio>

namespace reckon::hw {

using namespace sx127x;
using std::chrono::nanoseconds;

namespace {

constexpr auto kResetPulse = std::chrono::microseconds(200);  // datasheet: > 100 us
constexpr auto kResetStartup = std::chrono::milliseconds(5);  // datasheet 7.2.2: 5 ms before use
constexpr std::uint8_t kOcp100mA = OcpOn | 11;                // Imax = 45 + 5 * 11 mA
constexpr std::uint8_t kOcp140mA = OcpOn | 17;                // Imax = -30 + 10 * 17 mA

std::string hex(unsigned v) {
    char buf[8];
    std::snprintf(buf, sizeof buf, "0x%02X", v & 0xFFu);
    return buf;
}

int bandwidth_code(std::uint32_t hz) {
    for (int i = 0; i < 10; ++i)
        if (kNominalBandwidthsHz[i] == hz) return i;
    return -1;
}

std::string ms(nanoseconds d) { return std::to_string(std::chrono::duration_cast<std::chrono::milliseconds>(d).count()) + " ms"; }

}  // namespace

std::string validate_lora_config(const LoraConfig& c) {
    if (c.frequency_hz < 137'000'000u || c.frequency_hz > 1'020'000'000u)
        return "frequency " + std::to_string(c.frequency_hz) + " Hz outside the SX1276's 137..1020 MHz";
    const int bw = bandwidth_code(c.bandwidth_hz);
    if (bw < 0)
        return "bandwidth " + std::to_string(c.bandwidth_hz) +
               " Hz is not one of 7800 10400 15600 20800 31250 41700 62500 125000 250000 500000";
    if (bw >= 8 && c.frequency_hz < 175'000'000u)
        return "bandwidths of 250 and 500 kHz are not supported in the 169 MHz band";
    if (c.spreading_factor < 6 || c.spreading_factor > 12)
        return "spreading factor " + std::to_string(c.spreading_factor) + " outside 6..12";
    if (c.spreading_factor == 6 && c.explicit_header) return "SF6 needs implicit header mode (explicit_header = false)";
    if (c.coding_rate_denominator < 5 || c.coding_rate_denominator > 8)
        return "coding rate 4/" + std::to_string(c.coding_rate_denominator) + " outside 4/5..4/8";
    if (!c.explicit_header && (c.implicit_payload_length < 1 || c.implicit_payload_length > 255))
        return "implicit header mode needs implicit_payload_length 1..255, got " + std::to_string(c.implicit_payload_length);
    if (c.preamble_symbols < 6 || c.preamble_symbols > 65535)
        return "preamble of " + std::to_string(c.preamble_symbols) + " symbols outside 6..65535";
    if (c.pa_boost && (c.tx_power_dbm < 2 || c.tx_power_dbm > 20))
        return "TX power " + std::to_string(c.tx_power_dbm) + " dBm outside PA_BOOST's 2..20 dBm";
    if (!c.pa_boost && (c.tx_power_dbm < -4 || c.tx_power_dbm > 15))
        return "TX power " + std::to_string(c.tx_power_dbm) + " dBm outside RFO's -4..15 dBm";
    return {};
}

std::uint32_t sx127x_frf_from_hz(std::uint32_t frequency_hz) {
    // Frf = f * 2^19 / Fxosc, rounded to the nearest step (61.035 Hz).
    const std::uint64_t num = (std::uint64_t{frequency_hz} << 19) + 16'000'000u;
    return static_cast<std::uint32_t>(num / 32'000'000u);
}

double sx127x_packet_snr_db(std::uint8_t pkt_snr_value) { return static_cast<std::int8_t>(pkt_snr_value) / 4.0; }

double sx127x_packet_rssi_dbm(std::uint8_t pkt_rssi_value, std::uint8_t pkt_snr_value, bool lf_port) {
    const double snr = sx127x_packet_snr_db(pkt_snr_value);
    double rssi = (lf_port ? kRssiOffsetLf : kRssiOffsetHf) + static_cast<double>(pkt_rssi_value);
    // Below the noise floor PacketRssi saturates at the noise; the (negative) SNR says how far
    // below it the packet was.
    if (snr < 0) rssi += snr;
    return rssi;
}

double sx127x_current_rssi_dbm(std::uint8_t rssi_value, bool lf_port) {
    return (lf_port ? kRssiOffsetLf : kRssiOffsetHf) + static_cast<double>(rssi_value);
}

Sx127x::Sx127x(SpiDevice& spi, GpioLine& reset, GpioLine& dio0, Clock& clock)
    : spi_(spi), reset_(reset), dio0_(dio0), clock_(clock) {}

bool Sx127x::lf_port() const { return config_.frequency_hz < kLfBandLimitHz; }

std::error_code Sx127x::fail(std::error_code ec, const std::string& what) {
    last_error_ = describe_error(what, spi_.describe(), ec);
    return ec;
}

std::error_code Sx127x::read(std::uint8_t reg, std::uint8_t& value) {
    if (auto ec = spi_read_register(spi_, reg, value)) return fail(ec, "reading register " + hex(reg));
    return {};
}

std::error_code Sx127x::write(std::uint8_t reg, std::uint8_t value) {
    if (auto ec = spi_write_register(spi_, reg, value)) return fail(ec, "writing register " + hex(reg));
    return {};
}

std::error_code Sx127x::set_mode(std::uint8_t mode_bits, Mode mode) {
    const std::uint8_t v = static_cast<std::uint8_t>(OpModeLongRangeMode | (lf_port() ? OpModeLowFrequencyModeOn : 0) | mode_bits);
    if (auto ec = write(RegOpMode, v)) return ec;
    mode_ = mode;
    return {};
}

std::error_code Sx127x::init() {
    initialised_ = false;
    configured_ = false;
    if (auto ec = reset_.set(false)) return fail(ec, "driving RESET (" + reset_.describe() + ") low");
    clock_.sleep_for(kResetPulse);
    if (auto ec = reset_.set(true)) return fail(ec, "releasing RESET (" + reset_.describe() + ")");
    clock_.sleep_for(kResetStartup);
    if (auto ec = read(RegVersion, version_)) return ec;
    if (version_ != kVersionSx1276) {
        last_error_ = "SX127x on " + spi_.describe() + ": RegVersion reads " + hex(version_) + ", expected " +
                      hex(kVersionSx1276) + (version_ == 0x00 || version_ == 0xFF ? " (no chip answering: check wiring and NSS)" : "");
        return make_error_code(Errc::wrong_chip);
    }
    // LongRangeMode can only be set in sleep: FSK sleep, LoRa sleep, then LoRa standby.
    const std::uint8_t lf = lf_port() ? OpModeLowFrequencyModeOn : 0;
    if (auto ec = write(RegOpMode, static_cast<std::uint8_t>(lf | ModeSleep))) return ec;
    if (auto ec = write(RegOpMode, static_cast<std::uint8_t>(OpModeLongRangeMode | lf | ModeSleep))) return ec;
    std::uint8_t op = 0;
    if (auto ec = read(RegOpMode, op)) return ec;
    if (!(op & OpModeLongRangeMode)) {
        last_error_ = "SX127x on " + spi_.describe() + ": LoRa mode did not engage (RegOpMode " + hex(op) + ")";
        return make_error_code(Errc::wrong_chip);
    }
    mode_ = Mode::sleep;
    if (auto ec = set_mode(ModeStdby, Mode::standby)) return ec;
    initialised_ = true;
    return {};
}

std::error_code Sx127x::configure(const LoraConfig& c) {
    if (const std::string why = validate_lora_config(c); !why.empty()) {
        last_error_ = "LoRa configuration: " + why;
        return make_error_code(Errc::bad_argument);
    }
    if (!initialised_) {
        last_error_ = "SX127x on " + spi_.describe() + ": configure() before init()";
        return make_error_code(Errc::busy);
    }
    config_ = c;
    configured_ = false;
    if (auto ec = set_mode(ModeStdby, Mode::standby)) return ec;

    const std::uint32_t frf = sx127x_frf_from_hz(c.frequency_hz);
    const std::array<std::uint8_t, 3> frf_bytes = {static_cast<std::uint8_t>(frf >> 16), static_cast<std::uint8_t>(frf >> 8),
                                                   static_cast<std::uint8_t>(frf)};
    if (auto ec = spi_write_registers(spi_, RegFrfMsb, frf_bytes)) return fail(ec, "writing RegFrf");

    std::uint8_t pa_config = 0, pa_dac = PaDacDefault, ocp = kOcp100mA;
    if (c.pa_boost) {
        // PA_BOOST: Pout = 2 + OutputPower (2..17 dBm); with PaDac high power Pout = 5 + OutputPower.
        if (c.tx_power_dbm > 17) {
            pa_dac = PaDacHighPower;
            ocp = kOcp140mA;
            pa_config = static_cast<std::uint8_t>(PaConfigPaSelect | (7u << PaConfigMaxPowerShift) | (c.tx_power_dbm - 5));
        } else {
            pa_config = static_cast<std::uint8_t>(PaConfigPaSelect | (7u << PaConfigMaxPowerShift) | (c.tx_power_dbm - 2));
        }
    } else if (c.tx_power_dbm >= 0) {
        // RFO: Pmax = 10.8 + 0.6 MaxPower = 15 dBm at MaxPower 7, Pout = Pmax - (15 - OutputPower).
        pa_config = static_cast<std::uint8_t>((7u << PaConfigMaxPowerShift) | c.tx_power_dbm);
    } else {
        // MaxPower 0: Pmax = 10.8 dBm, so OutputPower = P + 4 gives P - 0.2 dBm.
        pa_config = static_cast<std::uint8_t>(c.tx_power_dbm + 4);
    }
    if (auto ec = write(RegPaConfig, pa_config)) return ec;
    if (auto ec = write(RegPaDac, pa_dac)) return ec;
    if (auto ec = write(RegOcp, ocp)) return ec;
    if (auto ec = write(RegLna, static_cast<std::uint8_t>(LnaGainG1 | (lf_port() ? 0 : LnaBoostHfOn)))) return ec;

    LoraModulation mod;
    mod.spreading_factor = c.spreading_factor;
    mod.bandwidth_hz = kBandwidthsHz[bandwidth_code(c.bandwidth_hz)];
    mod.coding_rate_denominator = c.coding_rate_denominator;
    mod.low_data_rate_optimize = c.low_data_rate_optimize;
    const bool ldro = low_data_rate_optimize_on(mod);

    const auto mc1 = static_cast<std::uint8_t>((bandwidth_code(c.bandwidth_hz) << ModemConfig1BwShift) |
                                               ((c.coding_rate_denominator - 4) << ModemConfig1CodingRateShift) |
                                               (c.explicit_header ? 0 : ModemConfig1ImplicitHeaderModeOn));
    const auto mc2 = static_cast<std::uint8_t>((c.spreading_factor << ModemConfig2SpreadingFactorShift) |
                                               (c.crc_on ? ModemConfig2RxPayloadCrcOn : 0));
    const auto mc3 = static_cast<std::uint8_t>((ldro ? ModemConfig3LowDataRateOptimize : 0) | ModemConfig3AgcAutoOn);
    if (auto ec = write(RegModemConfig1, mc1)) return ec;
    if (auto ec = write(RegModemConfig2, mc2)) return ec;
    if (auto ec = write(RegModemConfig3, mc3)) return ec;
    if (auto ec = write(RegPreambleMsb, static_cast<std::uint8_t>(c.preamble_symbols >> 8))) return ec;
    if (auto ec = write(RegPreambleLsb, static_cast<std::uint8_t>(c.preamble_symbols))) return ec;
    if (!c.explicit_header)
        if (auto ec = write(RegPayloadLength, static_cast<std::uint8_t>(c.implicit_payload_length))) return ec;

    std::uint8_t detect = 0;
    if (auto ec = read(RegDetectOptimize, detect)) return ec;
    const bool sf6 = c.spreading_factor == 6;
    detect = static_cast<std::uint8_t>((detect & ~DetectOptimizeMask) | (sf6 ? DetectOptimizeSf6 : DetectOptimizeSf7To12));
    if (auto ec = write(RegDetectOptimize, detect)) return ec;
    if (auto ec = write(RegDetectionThreshold, sf6 ? DetectionThresholdSf6 : DetectionThresholdSf7To12)) return ec;
    if (auto ec = write(RegSyncWord, c.sync_word)) return ec;
    // TX and RX each get the whole FIFO: the radio is half duplex.
    if (auto ec = write(RegFifoTxBaseAddr, 0x00)) return ec;
    if (auto ec = write(RegFifoRxBaseAddr, 0x00)) return ec;
    if (auto ec = write(RegIrqFlagsMask, 0x00)) return ec;
    configured_ = true;
    return {};
}

std::error_code Sx127x::wait_irq(std::uint8_t flag, nanoseconds timeout, bool& fired, std::uint8_t& flags) {
    fired = false;
    const nanoseconds deadline = clock_.now() + timeout;
    for (;;) {
        const nanoseconds left = deadline - clock_.now();
        bool edge = false;
        if (left > nanoseconds(0))
            if (auto ec = dio0_.wait_edge(left, edge)) return fail(ec, "waiting on DIO0 (" + dio0_.describe() + ")");
        if (auto ec = read(RegIrqFlags, flags)) return ec;
        // An edge left over from an earlier operation is skipped: only the flag counts.
        if (flags & flag) {
            fired = true;
            return {};
        }
        if (!edge || clock_.now() >= deadline) return {};
    }
}

std::error_code Sx127x::start_transmit(std::span<const std::uint8_t> payload) {
    if (!configured_) {
        last_error_ = "SX127x on " + spi_.describe() + ": transmit before configure()";
        return make_error_code(Errc::busy);
    }
    if (payload.empty() || payload.size() > 255) {
        last_error_ = "LoRa payload of " + std::to_string(payload.size()) + " bytes outside 1..255";
        return make_error_code(Errc::bad_argument);
    }
    if (!config_.explicit_header && payload.size() != config_.implicit_payload_length) {
        last_error_ = "implicit header mode sends exactly " + std::to_string(config_.implicit_payload_length) +
                      " bytes, got " + std::to_string(payload.size());
        return make_error_code(Errc::bad_argument);
    }
    if (auto ec = set_mode(ModeStdby, Mode::standby)) return ec;
    if (auto ec = write(RegDioMapping1, Dio0TxDone)) return ec;
    if (auto ec = write(RegIrqFlags, IrqAll)) return ec;
    if (auto ec = write(RegFifoAddrPtr, 0x00)) return ec;  // = RegFifoTxBaseAddr
    if (auto ec = spi_write_registers(spi_, RegFifo, payload)) return fail(ec, "writing the FIFO");
    if (auto ec = write(RegPayloadLength, static_cast<std::uint8_t>(payload.size()))) return ec;
    return set_mode(ModeTx, Mode::tx);
}

std::error_code Sx127x::finish_transmit(nanoseconds timeout) {
    if (mode_ != Mode::tx) {
        last_error_ = "SX127x on " + spi_.describe() + ": finish_transmit without start_transmit";
        return make_error_code(Errc::busy);
    }
    bool fired = false;
    std::uint8_t flags = 0;
    if (auto ec = wait_irq(IrqTxDone, timeout, fired, flags)) return ec;
    if (!fired) {
        // Abandon the packet: back to standby so the next operation starts clean.
        (void)set_mode(ModeStdby, Mode::standby);
        last_error_ = "SX127x on " + spi_.describe() + ": no TxDone within " + ms(timeout);
        return make_error_code(Errc::timeout);
    }
    if (auto ec = write(RegIrqFlags, IrqAll)) return ec;
    return set_mode(ModeStdby, Mode::standby);
}

std::error_code Sx127x::transmit(std::span<const std::uint8_t> payload, nanoseconds timeout) {
    if (auto ec = start_transmit(payload)) return ec;
    return finish_transmit(timeout);
}

std::error_code Sx127x::start_receive() {
    if (!configured_) {
        last_error_ = "SX127x on " + spi_.describe() + ": receive before configure()";
        return make_error_code(Errc::busy);
    }
    if (auto ec = set_mode(ModeStdby, Mode::standby)) return ec;
    if (auto ec = write(RegDioMapping1, Dio0RxDone)) return ec;
    if (auto ec = write(RegIrqFlags, IrqAll)) return ec;
    if (auto ec = write(RegFifoAddrPtr, 0x00)) return ec;  // = RegFifoRxBaseAddr
    return set_mode(ModeRxContinuous, Mode::rx);
}

std::error_code Sx127x::receive(nanoseconds timeout, Packet& out, bool& received) {
    received = false;
    if (mode_ != Mode::rx) {
        last_error_ = "SX127x on " + spi_.describe() + ": receive() needs start_receive() first";
        return make_error_code(Errc::busy);
    }
    bool fired = false;
    std::uint8_t flags = 0;
    if (auto ec = wait_irq(IrqRxDone, timeout, fired, flags)) return ec;
    if (!fired) return {};
    std::uint8_t start = 0, count = 0;
    if (auto ec = read(RegFifoRxCurrentAddr, start)) return ec;
    if (auto ec = read(RegRxNbBytes, count)) return ec;
    if (auto ec = write(RegFifoAddrPtr, start)) return ec;
    out.bytes.assign(count, 0);
    if (auto ec = spi_read_registers(spi_, RegFifo, out.bytes)) return fail(ec, "reading the FIFO");
    std::array<std::uint8_t, 2> q{};  // RegPktSnrValue, RegPktRssiValue
    if (auto ec = spi_read_registers(spi_, RegPktSnrValue, q)) return fail(ec, "reading packet SNR/RSSI");
    out.snr_db = sx127x_packet_snr_db(q[0]);
    out.rssi_dbm = sx127x_packet_rssi_dbm(q[1], q[0], lf_port());
    out.crc_error = (flags & IrqPayloadCrcError) != 0;
    if (auto ec = write(RegIrqFlags, IrqAll)) return ec;
    received = true;
    return {};
}

std::error_code Sx127x::current_rssi_dbm(double& rssi_dbm) {
    if (mode_ != Mode::rx) {
        last_error_ = "SX127x on " + spi_.describe() + ": RSSI is only measured in receive mode";
        return make_error_code(Errc::busy);
    }
    std::uint8_t v = 0;
    if (auto ec = read(RegRssiValue, v)) return ec;
    rssi_dbm = sx127x_current_rssi_dbm(v, lf_port());
    return {};
}

std::error_code Sx127x::channel_activity(nanoseconds timeout, bool& detected) {
    detected = false;
    if (!configured_) {
        last_error_ = "SX127x on " + spi_.describe() + ": CAD before configure()";
        return make_error_code(Errc::busy);
    }
    if (auto ec = set_mode(ModeStdby, Mode::standby)) return ec;
    if (auto ec = write(RegDioMapping1, Dio0CadDone)) return ec;
    if (auto ec = write(RegIrqFlags, IrqAll)) return ec;
    if (auto ec = set_mode(ModeCad, Mode::cad)) return ec;
    bool fired = false;
    std::uint8_t flags = 0;
    if (auto ec = wait_irq(IrqCadDone, timeout, fired, flags)) return ec;
    if (!fired) {
        (void)set_mode(ModeStdby, Mode::standby);
        last_error_ = "SX127x on " + spi_.describe() + ": no CadDone within " + ms(timeout);
        return make_error_code(Errc::timeout);
    }
    detected = (flags & IrqCadDetected) != 0;
    if (auto ec = write(RegIrqFlags, IrqAll)) return ec;
    mode_ = Mode::standby;  // the chip returns to standby by itself after CAD
    return {};
}

std::error_code Sx127x::sleep() { return set_mode(ModeSleep, Mode::sleep); }
std::error_code Sx127x::standby() { return set_mode(ModeStdby, Mode::standby); }

}  // namespace reckon::hw

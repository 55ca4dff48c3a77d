#pragma once

#include "common/hw/clock.hpp"
#include "common/hw/gpio_line.hpp"
#include "common/hw/spi_device.hpp"

#include <chrono>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <system_error>
#include <vector>

namespace reckon::hw {

/// LoRa settings of an SX1276/77/78/79. Defaults: EU868 channel 868.1 MHz, SF7, 125 kHz, 4/5,
/// explicit header, CRC, 8-symbol preamble, private sync word, 14 dBm on PA_BOOST.
struct LoraConfig {
    std::uint32_t frequency_hz = 868'100'000;  ///< 137..1020 MHz (what the module's matching supports is the user's business)
    std::uint32_t bandwidth_hz = 125'000;      ///< one of 7800 10400 15600 20800 31250 41700 62500 125000 250000 500000
    int spreading_factor = 7;                  ///< 6..12; SF6 needs explicit_header = false
    int coding_rate_denominator = 5;           ///< 5..8 for 4/5..4/8
    bool explicit_header = true;
    std::size_t implicit_payload_length = 0;   ///< implicit header only: the fixed payload length, 1..255
    bool crc_on = true;
    int preamble_symbols = 8;                  ///< 6..65535 (the modem adds 4.25)
    std::uint8_t sync_word = 0x12;             ///< 0x12 private networks, 0x34 LoRaWAN public
    int tx_power_dbm = 14;                     ///< PA_BOOST: 2..17, 18..20 with the high-power PaDac; RFO: -4..15
    bool pa_boost = true;                      ///< RFM95W and most modules wire only PA_BOOST
    std::optional<bool> low_data_rate_optimize;  ///< empty = on when the symbol lasts >= 16 ms
};

/// Empty when `c` is usable, else what is wrong with it (one field per message).
std::string validate_lora_config(const LoraConfig& c);

/// A received packet. A packet whose payload CRC failed is still reported (crc_error = true,
/// bytes as received) so that the caller can count it; it must not be trusted.
struct Packet {
    std::vector<std::uint8_t> bytes;
    double rssi_dbm = 0.0;
    double snr_db = 0.0;
    bool crc_error = false;
};

// Section 5.5.5 of the datasheet, exposed for tests and tools.
/// Frf register value for a carrier frequency: f * 2^19 / 32 MHz, rounded.
std::uint32_t sx127x_frf_from_hz(std::uint32_t frequency_hz);
/// Signed RegPktSnrValue / 4.
double sx127x_packet_snr_db(std::uint8_t pkt_snr_value);
/// -157 (HF port) or -164 (LF port) + PacketRssi, plus PacketSnr / 4 when the SNR is negative.
double sx127x_packet_rssi_dbm(std::uint8_t pkt_rssi_value, std::uint8_t pkt_snr_value, bool lf_port);
/// -157 / -164 + RegRssiValue.
double sx127x_current_rssi_dbm(std::uint8_t rssi_value, bool lf_port);

/// Driver for the SX1276/77/78/79 (HopeRF RFM95W/96W/98W) in LoRa mode. Every call returns an
/// error_code: the SPI or GPIO errno (std::system_category) or an hw::Errc; last_error() says
/// in words what failed on which device. Blocking calls wait on DIO0 through the GpioLine, with
/// the timeouts measured on the injected Clock.
class Sx127x {
public:
    Sx127x(SpiDevice& spi, GpioLine& reset, GpioLine& dio0, Clock& clock);

    /// Reset pulse (RESET low 200 us, then 5 ms start-up), RegVersion check (0x12, else
    /// Errc::wrong_chip naming the value read), sleep -> LoRa mode -> standby.
    std::error_code init();
    /// Validates (Errc::bad_argument, message in last_error()) and programs the modem; standby.
    std::error_code configure(const LoraConfig& config);

    /// Sends one packet (1..255 bytes; exactly implicit_payload_length in implicit mode) and
    /// waits for TxDone; Errc::timeout (radio back in standby) if it does not come in time.
    std::error_code transmit(std::span<const std::uint8_t> payload, std::chrono::nanoseconds timeout);
    /// The two halves of transmit(), for a caller that does something while the packet is on air.
    std::error_code start_transmit(std::span<const std::uint8_t> payload);
    std::error_code finish_transmit(std::chrono::nanoseconds timeout);

    /// RX continuous with DIO0 = RxDone. The radio stays in RX across receive() calls.
    std::error_code start_receive();
    /// Waits up to `timeout` for a packet; `received` false on timeout (not an error). Needs
    /// start_receive() first (Errc::busy otherwise).
    std::error_code receive(std::chrono::nanoseconds timeout, Packet& out, bool& received);
    /// RegRssiValue in dBm, the noise floor when nothing is on air; needs RX mode (Errc::busy).
    std::error_code current_rssi_dbm(double& rssi_dbm);

    /// Channel activity detection (CAD): `detected` true when a LoRa preamble with our SF/BW was
    /// heard. Errc::timeout if CadDone does not come. Leaves the radio in standby.
    std::error_code channel_activity(std::chrono::nanoseconds timeout, bool& detected);

    std::error_code sleep();
    std::error_code standby();
    /// RegVersion as read by init() (0 before).
    std::uint8_t version() const { return version_; }
    const LoraConfig& config() const { return config_; }
    const std::string& last_error() const { return last_error_; }

private:
    enum class Mode { unknown, sleep, standby, tx, rx, cad };

    std::error_code read(std::uint8_t reg, std::uint8_t& value);
    std::error_code write(std::uint8_t reg, std::uint8_t value);
    std::error_code set_mode(std::uint8_t mode_bits, Mode mode);
    /// Waits for DIO0 and then for `flag` in RegIrqFlags (stale edges are skipped).
    std::error_code wait_irq(std::uint8_t flag, std::chrono::nanoseconds timeout, bool& fired, std::uint8_t& flags);
    std::error_code fail(std::error_code ec, const std::string& what);
    bool lf_port() const;

    SpiDevice& spi_;
    GpioLine& reset_;
    GpioLine& dio0_;
    Clock& clock_;
    LoraConfig config_;
    bool initialised_ = false;
    bool configured_ = false;
    Mode mode_ = Mode::unknown;
    std::uint8_t version_ = 0;
    std::string last_error_;
};

}  // namespace reckon::hw

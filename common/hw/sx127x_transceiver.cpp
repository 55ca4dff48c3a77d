#include "common/hw/sx127x_transceiver.hpp"

#include "common/hw/hw_error.hpp"

#include <stdexcept>

namespace reckon::hw {

LoraModulation modulation_of(const LoraConfig& c) noexcept {
    LoraModulation mod;
    mod.spreading_factor = c.spreading_factor;
    mod.bandwidth_hz = c.bandwidth_hz;
    mod.coding_rate_denominator = c.coding_rate_denominator;
    mod.preamble_symbols = c.preamble_symbols;
    mod.explicit_header = c.explicit_header;
    mod.crc_on = c.crc_on;
    mod.low_data_rate_optimize = c.low_data_rate_optimize;
    return mod;
}

std::error_code Sx127xTransceiver::transmit(std::span<const std::uint8_t> payload) {
    double air_s = 0.0;
    try {
        air_s = time_on_air_s(modulation_of(radio_.config()), payload.size());
    } catch (const std::invalid_argument&) {
        return make_error_code(Errc::bad_argument);
    }
    // TxDone comes after the time on air; twice that plus 100 ms leaves room for a slow SPI bus
    // and scheduling, while a radio that never finishes is still noticed within seconds.
    const auto timeout = std::chrono::duration_cast<std::chrono::nanoseconds>(
        std::chrono::duration<double>(2.0 * air_s + 0.1));
    return radio_.transmit(payload, timeout);
}

std::error_code Sx127xTransceiver::receive(std::chrono::nanoseconds timeout, std::optional<LoraPacket>& out) {
    Packet p;
    bool received = false;
    if (const auto ec = radio_.receive(timeout, p, received)) return ec;
    out.reset();
    if (received) out = LoraPacket{std::move(p.bytes), p.rssi_dbm, p.snr_db, p.crc_error};
    return {};
}

}  // namespace reckon::hw

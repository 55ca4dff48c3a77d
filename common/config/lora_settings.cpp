#include "common/config/lora_settings.hpp"

#include "common/config/config_error.hpp"

#include <array>
#include <cmath>

namespace reckon {

void read_lora_settings(const JsonFields& f, LoraSettings& s) {
    if (f.has("frequency_hz")) s.frequency_hz = f.number("frequency_hz");
    if (f.has("spreading_factor")) s.spreading_factor = f.int_integer("spreading_factor");
    if (f.has("bandwidth_hz")) s.bandwidth_hz = f.number("bandwidth_hz");
    if (f.has("coding_rate")) s.coding_rate_denominator = f.int_integer("coding_rate");
    if (f.has("tx_power_dbm")) s.tx_power_dbm = f.int_integer("tx_power_dbm");
    if (f.has("sync_word")) s.sync_word = f.int_integer("sync_word");
}

void validate(const LoraSettings& s) {
    // The SX127x family tunes 137-1020 MHz; the ISM bands we document are 433, 868 and 915 MHz.
    if (!(s.frequency_hz >= 137e6 && s.frequency_hz <= 1020e6)) {
        throw ConfigError("--frequency (frequency_hz) must be 137e6..1020e6 Hz, got " + std::to_string(s.frequency_hz));
    }
    if (s.spreading_factor < 7 || s.spreading_factor > 12) {
        throw ConfigError("--sf (spreading_factor) must be 7..12, got " + std::to_string(s.spreading_factor));
    }
    constexpr std::array<double, 10> kBandwidths{7800, 10400, 15600, 20800, 31250, 41700, 62500, 125000, 250000, 500000};
    bool bw_ok = false;
    for (const double b : kBandwidths) bw_ok = bw_ok || std::abs(s.bandwidth_hz - b) < 1.0;
    if (!bw_ok) {
        throw ConfigError("--bw (bandwidth_hz) must be one of 7800 10400 15600 20800 31250 41700 62500 125000 250000 "
                          "500000, got " + std::to_string(s.bandwidth_hz));
    }
    if (s.coding_rate_denominator < 5 || s.coding_rate_denominator > 8) {
        throw ConfigError("--cr (coding_rate) must be 5..8 (4/5..4/8), got " + std::to_string(s.coding_rate_denominator));
    }
    if (s.tx_power_dbm < 2 || s.tx_power_dbm > 20) {
        throw ConfigError("--tx-power (tx_power_dbm) must be 2..20 dBm (PA_BOOST), got " + std::to_string(s.tx_power_dbm));
    }
    if (s.sync_word < 0 || s.sync_word > 0xFF) {
        throw ConfigError("--sync-word (sync_word) must be a byte, 0x12 private or 0x34 LoRaWAN, got " +
                          std::to_string(s.sync_word));
    }
}

}  // namespace reckon

#pragma once

#include "common/config/json_fields.hpp"

#include <cstdint>
#include <string>
#include <string_view>

namespace reckon {

/// The LoRa channel and modulation a node and its gateway agree on, as configured (the radio
/// driver validates them again against the chip). Defaults: EU868 868.1 MHz, SF7, 125 kHz,
/// coding rate 4/5, private sync word 0x12, 14 dBm.
struct LoraSettings {
    double frequency_hz = 868.1e6;
    int spreading_factor = 7;
    double bandwidth_hz = 125000.0;
    int coding_rate_denominator = 5;  ///< 5..8 for 4/5..4/8
    int tx_power_dbm = 14;
    int sync_word = 0x12;             ///< 0x12 private networks, 0x34 LoRaWAN public
};

/// The config-file keys of LoraSettings (the second list of JsonFields::allow_only).
inline constexpr std::string_view kLoraKeys[] = {"frequency_hz", "spreading_factor", "bandwidth_hz",
                                                 "coding_rate",  "tx_power_dbm",     "sync_word"};

/// Reads whichever of those keys `f` has into `s` (ConfigError naming the key on a wrong type).
void read_lora_settings(const JsonFields& f, LoraSettings& s);

/// Checks ranges; throws ConfigError naming the flag and key ("--sf (spreading_factor) must be
/// 7..12"). SF6 is left out: it needs implicit headers, which our frames do not use.
void validate(const LoraSettings& s);

}  // namespace reckon

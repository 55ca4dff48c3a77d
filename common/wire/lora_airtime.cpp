#include "common/wire/lora_airtime.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace reckon {
namespace {

void validate(const LoraModulation& mod, std::size_t payload_bytes) {
    if (mod.spreading_factor < 6 || mod.spreading_factor > 12)
        throw std::invalid_argument("LoRa spreading factor " + std::to_string(mod.spreading_factor) +
                                    " outside 6..12");
    if (!(mod.bandwidth_hz > 0.0) || !std::isfinite(mod.bandwidth_hz))
        throw std::invalid_argument("LoRa bandwidth must be a positive number of Hz");
    if (mod.spreading_factor == 6 && mod.explicit_header)
        throw std::invalid_argument("LoRa SF6 works only in implicit header mode");
    if (mod.coding_rate_denominator < 5 || mod.coding_rate_denominator > 8)
        throw std::invalid_argument("LoRa coding rate 4/" + std::to_string(mod.coding_rate_denominator) +
                                    " outside 4/5..4/8");
    if (mod.preamble_symbols < 6 || mod.preamble_symbols > 65535)
        throw std::invalid_argument("LoRa preamble of " + std::to_string(mod.preamble_symbols) +
                                    " symbols outside 6..65535");
    if (payload_bytes > 255)
        throw std::invalid_argument("LoRa payload of " + std::to_string(payload_bytes) +
                                    " bytes exceeds 255");
}

}  // namespace

double symbol_time_s(const LoraModulation& mod) {
    if (mod.spreading_factor < 6 || mod.spreading_factor > 12)
        throw std::invalid_argument("LoRa spreading factor " + std::to_string(mod.spreading_factor) +
                                    " outside 6..12");
    if (!(mod.bandwidth_hz > 0.0) || !std::isfinite(mod.bandwidth_hz))
        throw std::invalid_argument("LoRa bandwidth must be a positive number of Hz");
    return std::ldexp(1.0, mod.spreading_factor) / mod.bandwidth_hz;
}

bool low_data_rate_optimize_on(const LoraModulation& mod) {
    if (mod.low_data_rate_optimize) return *mod.low_data_rate_optimize;
    // 16 ms exactly is reached by SF11/125k (16.384 ms); a small tolerance is not needed because
    // no SF/BW step lands within rounding of the threshold.
    return symbol_time_s(mod) >= 16e-3;
}

int payload_symbols(const LoraModulation& mod, std::size_t payload_bytes) {
    validate(mod, payload_bytes);
    const int sf = mod.spreading_factor;
    const int crc = mod.crc_on ? 1 : 0;
    const int ih = mod.explicit_header ? 0 : 1;
    const int de = low_data_rate_optimize_on(mod) ? 1 : 0;
    const int cr = mod.coding_rate_denominator - 4;
    const int numerator = 8 * static_cast<int>(payload_bytes) - 4 * sf + 28 + 16 * crc - 20 * ih;
    const int denominator = 4 * (sf - 2 * de);
    // Integer ceiling of a possibly negative numerator; negative counts clamp to zero below.
    const int blocks = numerator <= 0 ? 0 : (numerator + denominator - 1) / denominator;
    return 8 + std::max(blocks * (cr + 4), 0);
}

double time_on_air_s(const LoraModulation& mod, std::size_t payload_bytes) {
    const int n_payload = payload_symbols(mod, payload_bytes);
    const double t_sym = symbol_time_s(mod);
    return (mod.preamble_symbols + 4.25 + n_payload) * t_sym;
}

}  // namespace reckon

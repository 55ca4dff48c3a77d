#pragma once

#include <cstddef>
#include <optional>

namespace reckon {

/// The LoRa modulation parameters that decide how long a packet occupies the channel.
struct LoraModulation {
    int spreading_factor = 7;          ///< 6..12 (chips per symbol = 2^SF)
    double bandwidth_hz = 125000.0;    ///< signal bandwidth; the SX127x steps are 7.8125k..500k
    int coding_rate_denominator = 5;   ///< 5..8 for coding rates 4/5..4/8
    int preamble_symbols = 8;          ///< programmed preamble length (the modem adds 4.25 symbols)
    bool explicit_header = true;       ///< SF6 allows only implicit header mode
    bool crc_on = true;                ///< 16-bit payload CRC
    /// Forced on or off; empty = automatic, on when a symbol lasts 16 ms or more (as the SX127x
    /// datasheet mandates, e.g. SF11 and SF12 at 125 kHz).
    std::optional<bool> low_data_rate_optimize;
};

/// 2^SF / BW in seconds. Throws std::invalid_argument for an SF outside 6..12 or BW <= 0.
double symbol_time_s(const LoraModulation& mod);

/// Whether low data rate optimisation is in effect (the forced value, or the 16 ms rule).
bool low_data_rate_optimize_on(const LoraModulation& mod);

/// Number of payload symbols (header, payload and CRC) after the preamble, per Semtech's
/// formula (SX1276 datasheet section 4.1.1.7, AN1200.13):
///   8 + max(ceil((8 PL - 4 SF + 28 + 16 CRC - 20 IH) / (4 (SF - 2 DE))) (CR + 4), 0).
int payload_symbols(const LoraModulation& mod, std::size_t payload_bytes);

/// Time on air of one packet in seconds: (preamble + 4.25 + payload symbols) * symbol time.
/// Throws std::invalid_argument with a message for parameters the modem cannot use (SF outside
/// 6..12, SF6 with an explicit header, CR outside 5..8, preamble outside 6..65535, more than 255
/// payload bytes, BW <= 0).
double time_on_air_s(const LoraModulation& mod, std::size_t payload_bytes);

}  // namespace reckon

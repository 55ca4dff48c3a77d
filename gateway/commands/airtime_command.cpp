#include "gateway/commands/airtime_command.hpp"

#include "common/wire/lora_airtime.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <iostream>

namespace reckon::gateway {
namespace {

/// The whole of `text` as an integer in [lo, hi], or a UsageError naming `flag`.
long parse_int(const std::string& text, const char* flag, long lo, long hi) {
    long v = 0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
    if (ec != std::errc{} || end != text.data() + text.size() || v < lo || v > hi)
        throw UsageError(std::string(flag) + " '" + text + "': expected an integer " + std::to_string(lo) + ".." + std::to_string(hi));
    return v;
}

}  // namespace

AirtimeCommand::AirtimeCommand(CLI::App& app)
    : sub_(app.add_subcommand("airtime", "print the LoRa time on air of one packet in ms (Semtech's formula)")) {
    sub_->add_option("--sf", sf_, "spreading factor 6..12 (default 7; SF6 needs --implicit-header)");
    sub_->add_option("--bw", bw_, "bandwidth in Hz (default 125000)");
    sub_->add_option("--cr", cr_, "coding rate denominator 5..8 for 4/5..4/8 (default 5)");
    sub_->add_option("--bytes", bytes_, "payload bytes 0..255 (required)");
    sub_->add_option("--preamble", preamble_, "programmed preamble symbols 6..65535 (default 8)");
    sub_->add_option("--ldro", ldro_, "low data rate optimisation: auto (default; on when a symbol lasts >= 16 ms), on, off");
    sub_->add_flag("--implicit-header", implicit_header_, "implicit header mode (no PHY header)");
    sub_->add_flag("--no-crc", no_crc_, "payload CRC off");
}

int AirtimeCommand::run() {
    LoraModulation mod;
    long bytes = 0;
    try {
        mod.spreading_factor = static_cast<int>(parse_int(sf_, "--sf", 6, 12));
        double bw = 0.0;
        const auto [end, ec] = std::from_chars(bw_.data(), bw_.data() + bw_.size(), bw);
        if (ec != std::errc{} || end != bw_.data() + bw_.size() || !std::isfinite(bw) || bw <= 0.0)
            throw UsageError("--bw '" + bw_ + "': expected a bandwidth in Hz above 0, e.g. 125000");
        mod.bandwidth_hz = bw;
        mod.coding_rate_denominator = static_cast<int>(parse_int(cr_, "--cr", 5, 8));
        if (bytes_.empty()) throw UsageError("--bytes is required");
        bytes = parse_int(bytes_, "--bytes", 0, 255);
        mod.preamble_symbols = static_cast<int>(parse_int(preamble_, "--preamble", 6, 65535));
        if (ldro_ == "on") mod.low_data_rate_optimize = true;
        else if (ldro_ == "off") mod.low_data_rate_optimize = false;
        else if (ldro_ != "auto") throw UsageError("--ldro '" + ldro_ + "': expected auto, on or off");
        mod.explicit_header = !implicit_header_;
        mod.crc_on = !no_crc_;
        if (mod.spreading_factor == 6 && mod.explicit_header) throw UsageError("--sf 6 works only with --implicit-header");
    } catch (const UsageError& e) {
        std::cerr << "reckon-gateway airtime: " << e.what() << "\n";
        return 2;
    }
    const double ms = time_on_air_s(mod, static_cast<std::size_t>(bytes)) * 1e3;
    char line[64];
    std::snprintf(line, sizeof line, "%.3f ms\n", ms);
    std::cout << line;
    return 0;
}

}  // namespace reckon::gateway

#pragma once

#include "gateway/commands/command.hpp"

#include <string>

namespace reckon::gateway {

/// `reckon-gateway airtime --sf 7 --bw 125000 --cr 5 --bytes 16`: prints the LoRa time on air of
/// one packet in ms (Semtech's formula, common/wire/lora_airtime). Exit 0 printed, 2 a usage
/// error naming the flag.
class AirtimeCommand final : public Command {
public:
    explicit AirtimeCommand(CLI::App& app);
    CLI::App* subcommand() const override { return sub_; }
    int run() override;

private:
    CLI::App* sub_;
    std::string sf_ = "7", bw_ = "125000", cr_ = "5", bytes_, preamble_ = "8", ldro_ = "auto";
    bool implicit_header_ = false, no_crc_ = false;
};

}  // namespace reckon::gateway

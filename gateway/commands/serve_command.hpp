#pragma once

#include "gateway/commands/command.hpp"

#include <string>

namespace reckon::gateway {

/// `reckon-gateway serve`: receive fixes from the air, store them, serve the dashboard.
class ServeCommand final : public Command {
public:
    explicit ServeCommand(CLI::App& app);
    CLI::App* subcommand() const override { return sub_; }
    int run() override;

private:
    CLI::App* sub_;
    std::string config_, http_, air_, db_, web_, keys_;
    std::string radio_, spi_, gpiochip_;
    int reset_ = 0, dio0_ = 0, sf_ = 0, cr_ = 0, tx_power_ = 0, sync_word_ = 0;
    double frequency_hz_ = 0, bandwidth_hz_ = 0;
    int ws_queue_limit_ = 0;
    int max_connections_ = 0;
    int max_ws_clients_ = 0;
    int ws_idle_timeout_s_ = 0;
};

}  // namespace reckon::gateway

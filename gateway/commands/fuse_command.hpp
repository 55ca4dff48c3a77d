#pragma once

#include "gateway/commands/command.hpp"

#include <string>
#include <vector>

namespace reckon::gateway {

/// `reckon-gateway fuse`: runs one or all orientation estimators over a recorded IMU CSV,
/// writes the quaternions, and optionally scores them against truth columns.
class FuseCommand final : public Command {
public:
    explicit FuseCommand(CLI::App& app);
    CLI::App* subcommand() const override { return sub_; }
    int run() override;

private:
    CLI::App* sub_;
    std::string algorithm_, input_, output_;
    std::vector<std::string> params_;
    double rate_hz_ = 0.0;
    bool no_mag_ = false, score_ = false, list_ = false, diagnostics_ = false;
};

}  // namespace reckon::gateway

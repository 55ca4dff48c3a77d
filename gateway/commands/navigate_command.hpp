#pragma once

#include "gateway/commands/command.hpp"

#include <string>

namespace reckon::gateway {

/// `reckon-gateway navigate`: dead-reckons a recorded IMU CSV with any estimator and either
/// navigation pipeline, and writes the track (one row per input sample).
class NavigateCommand final : public Command {
public:
    explicit NavigateCommand(CLI::App& app);
    CLI::App* subcommand() const override { return sub_; }
    int run() override;

private:
    CLI::App* sub_;
    std::string input_, output_, algorithm_, nav_ = "strapdown", vehicle_ = "board", mounting_, calibration_;
    std::string bias_from_;  ///< --bias-from; empty: the vehicle's default
    bool no_mag_ = false;
};

}  // namespace reckon::gateway

#pragma once

#include "gateway/commands/command.hpp"

#include <string>
#include <vector>

namespace reckon::gateway {

/// `reckon-gateway analyze`: the thesis's comparison (tables 8-21). With --input, every chosen
/// estimator dead-reckons one recording through a pipeline and is scored against a true shape,
/// ranked by displacement error; with --all-experiments, the eleven simulated experiments are
/// run through every estimator and both pipelines and ranked overall. --plots draws each track
/// over its true shape as SVG. With --dataset, every run of a folder laid out as tests/data/indsim
/// is calibrated on its seed's figure-eight, navigated with navigate's defaults and scored, with
/// means per group of seeds (tuning and validation side by side).
class AnalyzeCommand final : public Command {
public:
    explicit AnalyzeCommand(CLI::App& app);
    CLI::App* subcommand() const override { return sub_; }
    int run() override;

private:
    int run_recording();
    int run_study();
    int run_dataset();

    CLI::App* sub_;
    // Numbers are taken as text and parsed here, so that a bad value is a usage error (exit 2)
    // that names its flag.
    std::string input_, shape_, truth_shape_, algorithms_ = "all", nav_, vehicle_ = "board", calibration_;
    std::string format_ = "md", plots_, seed_ = "1", rate_ = "20", mag_calibration_ = "ellipsoid", jobs_, experiments_;
    std::string accel_calibration_ = "none", gyro_calibration_ = "none";
    std::string dataset_;
    std::vector<std::string> seed_groups_;
    std::string mag_env_ = "none";
    std::string bias_from_;
    bool no_mag_ = false, all_experiments_ = false, per_experiment_ = false;
};

}  // namespace reckon::gateway

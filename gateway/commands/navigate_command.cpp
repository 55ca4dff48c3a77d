#include "gateway/commands/navigate_command.hpp"

#include "common/calib/calibration_json.hpp"
#include "common/config/mounting.hpp"
#include "common/data/imu_csv.hpp"
#include "common/fusion/default_estimator.hpp"
#include "common/fusion/estimator_registry.hpp"
#include "common/nav/gyro_bias_prior.hpp"
#include "common/nav/pipelines.hpp"
#include "gateway/analysis/text_file.hpp"
#include "gateway/analysis/partial_file.hpp"
#include "gateway/analysis/track_csv.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <stdexcept>

namespace reckon::gateway {
NavigateCommand::NavigateCommand(CLI::App& app)
    : sub_(app.add_subcommand("navigate", "dead-reckon a recorded IMU CSV into a track")) {
    sub_->add_option("--input", input_, "IMU CSV t,gx,gy,gz,ax,ay,az,mx,my,mz (s, rad/s, m/s^2, uT), or a node's raw log");
    sub_->add_option("--output", output_, "track CSV t,x,y,z,vx,vy,vz,qw,qx,qy,qz,stationary (ENU m from the start)");
    sub_->add_option("--algorithm", algorithm_,
                     "orientation estimator (default: tilt on a board with the magnetometer, else " +
                         std::string(kDefaultEstimator) + "; see fuse --list)");
    sub_->add_option("--nav", nav_, "pipeline: strapdown (default: ZUPT, de-drift, constraints) or thesis (equations 37-39)");
    sub_->add_option("--vehicle", vehicle_, "board (default; ground-vehicle constraint), foot (stance updates), free");
    sub_->add_option("--mounting", mounting_, "sensor-to-vehicle rotation ROLL,PITCH,YAW in degrees (default 0,0,0: x forward, z up)");
    sub_->add_option("--calibration", calibration_, "calibration JSON (reckon-gateway calibrate) applied to every sample");
    sub_->add_flag("--no-mag", no_mag_, "ignore the magnetometer: heading starts at 0");
    sub_->add_option("--bias-from", bias_from_,
                     "gyro bias from the recording's starting rest only (start, as the live node) or from its "
                     "leading and trailing rests, interpolated (rests); default: rests for foot, else start");
}

int NavigateCommand::run() {
    Eigen::Quaterniond mounting = Eigen::Quaterniond::Identity();
    Vehicle vehicle = Vehicle::board;
    GyroBiasSource bias_source = GyroBiasSource::start;
    try {
        if (input_.empty()) throw UsageError("--input is required");
        if (output_.empty()) throw UsageError("--output is required");
        std::error_code ec;
        if (std::filesystem::equivalent(input_, output_, ec)) throw UsageError("--output must not be the --input file");
        const auto v = parse_vehicle(vehicle_);
        if (!v) throw UsageError("--vehicle '" + vehicle_ + "': expected board, foot or free");
        vehicle = *v;
        if (algorithm_.empty()) algorithm_ = std::string(default_estimator_for(vehicle, !no_mag_));
        const EstimatorInfo* info = find_estimator(algorithm_);
        if (!info) {
            std::string known;
            for (const auto& e : estimator_registry()) known += (known.empty() ? "" : ", ") + std::string(e.name);
            throw UsageError("--algorithm: unknown algorithm '" + algorithm_ + "' (known: " + known + ")");
        }
        if (no_mag_ && !info->has_imu_variant()) throw UsageError(algorithm_ + " needs the magnetometer: it has no --no-mag variant");
        bias_source = default_gyro_bias_source(vehicle);
        if (!bias_from_.empty()) {
            const auto b = parse_gyro_bias_source(bias_from_);
            if (!b) throw UsageError("--bias-from '" + bias_from_ + "': expected start or rests");
            bias_source = *b;
        }
        if (nav_ != "strapdown" && nav_ != "thesis") throw UsageError("--nav '" + nav_ + "': expected strapdown or thesis");
        if (!mounting_.empty()) {
            const auto m = parse_mounting_deg(mounting_);
            if (!m) throw UsageError("--mounting '" + mounting_ + "': expected ROLL,PITCH,YAW in degrees, e.g. 0,0,90");
            mounting = *m;
        }
    } catch (const UsageError& e) {
        std::cerr << "reckon-gateway navigate: " << e.what() << "\n";
        return 2;
    }

    Calibration calibration;
    if (!calibration_.empty()) {
        try {
            from_json(nlohmann::json::parse(read_text_file(calibration_)), calibration);
        } catch (const std::exception& e) {
            std::cerr << "reckon-gateway navigate: --calibration " << calibration_ << ": " << e.what() << "\n";
            return 1;
        }
    }
    ImuRecording rec;
    try {
        rec = parse_imu_csv(read_text_file(input_));
    } catch (const CsvError& e) {
        std::cerr << "reckon-gateway navigate: " << input_ << ": " << e.what() << "\n";
        return 1;
    } catch (const std::exception& e) {
        std::cerr << "reckon-gateway navigate: --input " << e.what() << "\n";
        return 1;
    }
    if (rec.samples.empty()) {
        std::cerr << "reckon-gateway navigate: " << input_ << ": no samples\n";
        return 1;
    }
    for (ImuSample& s : rec.samples) {
        s = apply(calibration, s);
        if (no_mag_) s.mag_uT.reset();
    }

    // A calibration with a gyro part leaves a small, known residual bias: the navigator weighs
    // the rests against it instead of trusting them alone. Offline the whole recording is here,
    // so the bias may come from its trailing rest too (--bias-from).
    const std::vector<NavState> track = navigate_offline(nav_, build_estimator(algorithm_, !no_mag_), vehicle,
                                                         std::move(rec.samples), bias_source, mounting,
                                                         gyro_bias_prior_sigma_rads(calibration));

    try {
        PartialFile out(output_, "--output");
        write_track_csv(out.file(), track);
        out.commit();
    } catch (const std::exception& e) {
        const std::string what = e.what();
        std::cerr << "reckon-gateway navigate: " << (what.rfind("--output", 0) == 0 ? "" : "--output " + output_ + ": ")
                  << what << "\n";
        return 1;
    }
    return 0;
}

}  // namespace reckon::gateway

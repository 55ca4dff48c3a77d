#pragma once

#include "common/calib/calibration_procedure.hpp"
#include "node/mpu9250_source.hpp"

#include <filesystem>
#include <iosfwd>
#include <string>

namespace reckon::node {

/// `reckon-node calibrate`: what to calibrate, from which IMU, into which file.
struct LiveCalibrationOptions {
    CalibrationPart part = CalibrationPart::gyro;
    std::string method;                 ///< empty: the part's default
    ImuSetup imu;                       ///< the IMU; an emulated one runs on a fast clock
    double duration_s = 0.0;            ///< recording length (accel: per orientation); 0: the default
    std::filesystem::path output;       ///< the calibration JSON to write (its other parts are kept)
    std::filesystem::path merge;        ///< take the other parts from here instead of from `output`
    bool prompt = true;                 ///< ask before each step (hardware); false for scripts
};

/// Records from the driver, fits with the same code as `reckon-gateway calibrate`, prints the
/// fit and its quality to `out` and writes the file (atomically: a refused or failed run leaves
/// the previous file as it was). Prompts go to `out`, answers (Enter) come from `in`.
/// Returns the exit code: 0 written, 1 refused (the reason and what to redo on `err`) or a
/// device/file failure, 2 a usage error.
int run_live_calibration(const LiveCalibrationOptions& options, std::istream& in, std::ostream& out, std::ostream& err);

}  // namespace reckon::node

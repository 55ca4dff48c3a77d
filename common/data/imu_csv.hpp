#pragma once

#include "common/fusion/imu_sample.hpp"

#include <Eigen/Geometry>

#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace reckon {

/// A malformed IMU CSV; the message names the line (1-based, the header is line 1) and column.
class CsvError : public std::runtime_error {
public:
    CsvError(std::size_t line, std::string column, const std::string& what);
    std::size_t line() const noexcept { return line_; }
    const std::string& column() const noexcept { return column_; }

private:
    std::size_t line_;
    std::string column_;
};

/// A recording in the columns of `reckon-gateway fuse` (see docs/orientation.md):
/// `t,gx,gy,gz,ax,ay,az,mx,my,mz`
/// (s, rad/s, m/s^2, uT), in any order, other columns ignored; optional truth
/// `qw_true,qx_true,qy_true,qz_true` (sensor to ENU), `eval` (0/1) and `x_true,y_true,z_true`.
struct ImuRecording {
    std::vector<ImuSample> samples;
    /// One per sample when the file has truth columns (empty cells: std::nullopt), else empty.
    std::vector<std::optional<Eigen::Quaterniond>> truth;
    /// One per sample when the file has an `eval` column, else empty.
    std::vector<bool> eval;
    /// One per sample when the file has `x_true,y_true` (z_true optional), else empty.
    std::vector<std::optional<Eigen::Vector3d>> position_truth;

    bool has_truth() const noexcept { return !truth.empty(); }
};

/// Parses the whole text of an IMU CSV. Empty magnetometer cells (all three) mean no reading.
/// Refuses, naming line and column: a missing required column, a bad or non-finite number, a
/// row with too few cells, half-empty magnetometer cells, and a time that goes backwards
/// (repeated times are allowed: some loggers repeat a timestamp).
ImuRecording parse_imu_csv(std::string_view text);

}  // namespace reckon

#pragma once

#include "common/fusion/imu_sample.hpp"

#include <Eigen/Geometry>

#include <cstddef>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace reckon {

/// A malformed IMU CSV; the message names the line (1-based, the header is line 1) and column,
/// and quotes at most kCsvQuotedCellBytes of the offending cell, so that it stays a few hundred
/// bytes whatever the file holds.
class CsvError : public std::runtime_error {
public:
    CsvError(std::size_t line, std::string column, const std::string& what);
    std::size_t line() const noexcept { return line_; }
    const std::string& column() const noexcept { return column_; }

private:
    std::size_t line_;
    std::string column_;
};

/// The longest line read, in bytes, '\n' excluded: a row of the 18 known columns is under 400
/// bytes, and a longer line is refused before it is split into cells.
inline constexpr std::size_t kMaxCsvLineBytes = 4096;
/// The most data rows a recording may hold (2.2 h at 1 kHz, 7.8 h at BROAD's 286 Hz, 4.6 days
/// at 20 Hz): it bounds the parsed recording to about 1.3 GB even when every row is a minimal one.
inline constexpr std::size_t kMaxImuCsvRows = 8'000'000;
/// How much of a bad cell an error message quotes (then "…' (N bytes)").
inline constexpr std::size_t kCsvQuotedCellBytes = 32;

/// The largest magnitude accepted on any axis. The MPU-9250 cannot report more than its largest
/// full scale (gyro ±2000 °/s, accelerometer ±16 g, AK8963 ±4912 µT); the 10 % margin lets
/// through recordings of other IMUs of the same class (BROAD, PyShoe and x-io's boards are also
/// ±2000 °/s, ±16 g parts) whose scale-factor errors (a few %) and the calibration applied before
/// they were written carry a saturated reading a little past the nominal full scale. Anything
/// beyond is a unit mix-up (deg/s as rad/s, mg as m/s²), a corrupt file or an attack, and fusing
/// it gives NaN tracks.
inline constexpr double kFullScaleMargin = 1.10;
inline constexpr double kMaxGyro_rads = 2000.0 * std::numbers::pi / 180.0 * kFullScaleMargin;  // 38.4 rad/s
inline constexpr double kMaxAcc_mps2 = 16.0 * 9.80665 * kFullScaleMargin;                      // 172.6 m/s²
inline constexpr double kMaxMag_uT = 4912.0 * kFullScaleMargin;                                 // 5403 µT
/// Times within ±1e10 s: Unix-epoch seconds fit (1.7e9 s), while epoch milliseconds, micro- or
/// nanoseconds written as seconds (1.7e12 s and up) are refused as the unit mistake they are.
inline constexpr double kMaxTime_s = 1e10;
/// Truth positions within ±1e7 m of their origin (the Earth's radius is 6.4e6 m).
inline constexpr double kMaxPosition_m = 1e7;

/// A recording in the columns of `reckon-gateway fuse` (see docs/orientation.md):
/// `t,gx,gy,gz,ax,ay,az,mx,my,mz`
/// (s, rad/s, m/s^2, uT), in any order, other columns ignored; optional truth
/// `qw_true,qx_true,qy_true,qz_true` (sensor to ENU), `eval` (0/1) and `x_true,y_true,z_true`.
struct ImuRecording {
    std::vector<ImuSample> samples;
    /// One per sample when the file has truth columns (empty or `nan` cells: std::nullopt), else empty.
    std::vector<std::optional<Eigen::Quaterniond>> truth;
    /// One per sample when the file has an `eval` column, else empty.
    std::vector<bool> eval;
    /// One per sample when the file has `x_true,y_true` (z_true optional; an empty or `nan` cell
    /// in any of them: std::nullopt), else empty.
    std::vector<std::optional<Eigen::Vector3d>> position_truth;

    bool has_truth() const noexcept { return !truth.empty(); }
};

/// Parses the whole text of an IMU CSV (a file from a disk or a user: hostile until parsed).
/// A UTF-8 byte-order mark before the header is skipped; lines end in "\n" or "\r\n"; blank
/// lines are skipped. Empty magnetometer cells (all three) mean no reading.
/// Refuses with a CsvError naming line and column:
/// - a line longer than kMaxCsvLineBytes (before splitting it) and more than `max_rows` rows;
/// - a missing required column, a row with too few cells, half-empty magnetometer cells;
/// - a cell that is not a finite number, and a reading beyond what the chip can report
///   (kMaxGyro_rads, kMaxAcc_mps2, kMaxMag_uT), a time beyond kMaxTime_s, a truth position beyond
///   kMaxPosition_m, a truth quaternion that is not unit;
/// - a time that goes backwards (repeated times are allowed: some loggers repeat a timestamp).
/// So every sample it returns is finite and within those bounds, in time order. Memory: the text
/// is scanned once before parsing to size the vectors exactly; beyond the result, it allocates
/// one vector of at most kMaxCsvLineBytes + 1 cell views, reused for every row.
ImuRecording parse_imu_csv(std::string_view text, std::size_t max_rows = kMaxImuCsvRows);

}  // namespace reckon

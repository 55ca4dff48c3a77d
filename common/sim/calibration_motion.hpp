#pragma once

#include "common/sim/trajectory.hpp"

#include <Eigen/Geometry>

#include <cstddef>
#include <vector>

namespace reckon::sim {

/// Timing of the accelerometer calibration motion (`calib-accel`).
struct AccelCalibrationParams {
    double hold_s = 5.0;        ///< each still orientation is held this long [s]
    double transition_s = 3.0;  ///< turning from one orientation to the next [s]
    /// After the six faces, the board is also held on the 12 edges and 8 corners of a cube
    /// (26 poses): the six faces fix only an offset and a diagonal scale, the tilted poses
    /// the cross-axis terms too (calibrate_accel_ellipsoid). false: the six faces only.
    bool tilted_poses = true;
};

/// The accelerometer calibration (`calib-accel`): the board is held still with each body axis
/// up in turn, +z, +x, +y, -z, -x, -y (the six-position sequence), then (tilted_poses) with each
/// of the cube's 12 edge and 8 corner directions of the body up, in an order that keeps each
/// turn short, for `hold_s` each, and turned by hand from one to the next in `transition_s`
/// (the smallest rotation that brings the next direction up, with a raised-cosine rate, so the
/// rate starts and ends at zero). It starts level (z up, heading east), as a board put down on
/// a table; it turns about the sensor, so the position stays at the origin. Past the end the
/// board stays in the last orientation.
class AccelCalibrationMotion final : public Trajectory {
public:
    explicit AccelCalibrationMotion(const AccelCalibrationParams& params = {});

    TruePose at(double t_s) const override;
    double duration_s() const noexcept override;

    /// Number of still orientations (26, or 6 without tilted_poses).
    std::size_t holds() const noexcept { return orientations_.size(); }
    /// Body-to-ENU orientation of hold `k`.
    const Eigen::Quaterniond& orientation(std::size_t k) const { return orientations_.at(k); }
    /// The body direction that points up in hold `k`, a unit vector of the body frame (a signed
    /// axis for the first six holds).
    Eigen::Vector3d up_axis_body(std::size_t k) const;
    /// Start and end of hold `k` [s].
    double hold_start_s(std::size_t k) const noexcept;
    double hold_end_s(std::size_t k) const noexcept { return hold_start_s(k) + params_.hold_s; }

private:
    AccelCalibrationParams params_;
    std::vector<Eigen::Quaterniond> orientations_;
    std::vector<Eigen::Vector3d> turn_axes_enu_;  ///< transition k: rotation axis (world frame)
    std::vector<double> turn_angles_rad_;         ///< transition k: rotation angle
};

/// Timing and amplitude of the magnetometer calibration motion (`calib-mag`).
struct MagCalibrationParams {
    double rest_s = 3.0;     ///< still and level before and after [s]
    double tumble_s = 60.0;  ///< the figure-eights [s]
    double ramp_s = 2.0;     ///< the motion builds up and dies down over this [s]
    /// One figure-eight [s]: the board's nose sweeps left and right once (yaw) and up and down
    /// twice (pitch), a 1:2 Lissajous curve on the sphere of directions, as a wrist draws an 8.
    double eight_period_s = 6.0;
    double eight_yaw_amplitude_rad = 1.0;    ///< +-57 deg left and right
    /// +-69 deg up and down: more than the field's dip (44 deg at Funchal, up to about 70 deg in
    /// northern Europe), so that the nose points along the field and against it.
    double eight_pitch_amplitude_rad = 1.2;
    /// Meanwhile the person turns round (the eight's centre goes once round the horizon in this
    /// time) and rolls the board over about its nose, so that each face points every way. The
    /// periods are far from multiples of each other and of the eight's, so that the curve does
    /// not retrace itself: every direction has a reading within 17 deg of it (within 20 deg for
    /// dips from 0 to 80 deg).
    double turn_period_s = 41.0;
    double roll_period_s = 11.0;
    /// The hand traces a horizontal figure-eight of this half-width [m] with the same period.
    double figure_eight_amplitude_m = 0.1;
};

/// The magnetometer calibration (`calib-mag`), as a person does it (thesis, section 4.3.3:
/// "holding the sensor in an eight-figure pattern through every orientation possible"): the
/// board, held in the hand, draws figure-eights: its nose sweeps a figure-eight (yaw and
/// pitch), the person turns round meanwhile and rolls the board over about its nose, and the
/// hand moves along a small figure-eight. The attitude is Rz(yaw) Ry(pitch) Rx(roll), yaw =
/// the slow turn plus the eight's sweep, pitch the eight's, roll a steady roll. The body rate
/// stays under 3 rad/s (170 deg/s, inside the +-250 deg/s range). Still and level before;
/// still (in whatever orientation the motion ended) after it and past the end.
class MagCalibrationMotion final : public Trajectory {
public:
    explicit MagCalibrationMotion(const MagCalibrationParams& params = {});

    TruePose at(double t_s) const override;
    double duration_s() const noexcept override;

private:
    MagCalibrationParams params_;
};

}  // namespace reckon::sim

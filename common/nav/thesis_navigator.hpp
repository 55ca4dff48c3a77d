#pragma once

#include "common/nav/nav_pipeline.hpp"
#include "common/nav/zero_velocity_detector.hpp"

#include <memory>

namespace reckon {

/// The thesis's pipeline exactly (Rodrigues 2021, section 5), so that its numbers can be
/// reproduced: every sample goes to the estimator; the specific force is rotated into the world
/// frame and 9.81 m/s^2 subtracted from its vertical (section 5.0.2); velocity and displacement
/// are integrated with the explicit rectangle rule of eqs. 37-38; and the position is dead
/// reckoned with eq. 39, x_i = dx cos(yaw) + x_{i-1}, y_i = dy sin(yaw) + y_{i-1} (and, in the
/// thesis's code, z_i = dz sin(pitch) + z_{i-1}), where dx, dy, dz are the per-sample
/// displacements of eq. 38. No zero-velocity update: the thesis had none; the stationary flag
/// is reported from the same detector as strapdown's, for comparison only.
class ThesisNavigator final : public NavPipeline {
public:
    static constexpr double kThesisGravity_mps2 = 9.81;

    ThesisNavigator(std::unique_ptr<Estimator> estimator, double sample_rate_hz,
                    const Eigen::Quaterniond& mounting = Eigen::Quaterniond::Identity());

    const NavState& update(const ImuSample& s, double dt_s) noexcept override;
    void restart_track() noexcept override { state_.pos_m.setZero(); }
    const NavState& state() const noexcept override { return state_; }
    const Estimator& estimator() const noexcept override { return *estimator_; }
    std::string_view name() const noexcept override { return "thesis"; }
    std::optional<SegmentCorrection> last_correction() const noexcept override { return std::nullopt; }
    std::optional<bool> mag_verdict() const noexcept override { return mag_verdict_; }

private:
    std::unique_ptr<Estimator> estimator_;
    Eigen::Quaterniond mounting_;
    ZeroVelocityDetector detector_;
    NavState state_{};
    Eigen::Vector3d prev_acc_enu_{0, 0, 0};
    bool first_ = true;
    std::optional<bool> mag_verdict_;  ///< mag_rejected() of the last update's sample, if it had a reading
};

}  // namespace reckon

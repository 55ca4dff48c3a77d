#pragma once

#include "common/fusion/estimator.hpp"
#include "common/nav/nav_state.hpp"

#include <Eigen/Core>

#include <optional>
#include <string_view>

namespace reckon {

/// Set when an update ended a moving segment and de-drift corrected it.
struct SegmentCorrection {
    double start_t_s = 0.0;  ///< time of the last stationary sample before the segment
    double end_t_s = 0.0;    ///< time of the sample that ended it
    Eigen::Vector3d velocity_error_mps{0, 0, 0};  ///< the velocity found at the stop (drift)
};

/// A navigation pipeline, run sample by sample (live on the node, or over a recording):
/// `strapdown` (Navigator) or `thesis` (ThesisNavigator).
class NavPipeline {
public:
    virtual ~NavPipeline() = default;
    virtual const NavState& update(const ImuSample& s, double dt_s) noexcept = 0;
    virtual void restart_track() noexcept = 0;
    virtual const NavState& state() const noexcept = 0;
    virtual const Estimator& estimator() const noexcept = 0;
    virtual std::string_view name() const noexcept = 0;
    /// A retroactive correction of the moving segment that the last update ended, if any.
    virtual std::optional<SegmentCorrection> last_correction() const noexcept = 0;
    /// The magnetometer verdict of the last update (issue 15's mag_rejected, as the pipeline
    /// applies it): empty when that update fused no sample with a reading for an estimator that
    /// uses the magnetometer; true when the reading was rejected (not used as a direction to
    /// north: absent from the estimator's point of view, implausible, or judged disturbed by the
    /// pipeline's MagAidGate or by the estimator itself), false when it was trusted. A pipeline
    /// that withholds the magnetometer by design (strapdown in motion) judges the reading all
    /// the same and says so; it is not "rejected" unless judged disturbed.
    virtual std::optional<bool> mag_verdict() const noexcept = 0;
};

}  // namespace reckon

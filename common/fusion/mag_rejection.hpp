#pragma once

#include "common/fusion/estimator.hpp"
#include "common/fusion/imu_sample.hpp"

#include <cstdint>

namespace reckon {

/// Whether the update of `estimator` that has just fused `s` had a magnetometer reading to judge:
/// the estimator uses the magnetometer, `s` had a reading and the sample was fused.
inline bool mag_judged(const Estimator& estimator, const ImuSample& s) noexcept {
    return estimator.uses_magnetometer() && s.mag_uT && !estimator.flags().input_rejected;
}

/// Whether the update of `estimator` that has just fused `s` rejected a magnetometer reading:
/// the estimator uses the magnetometer, `s` had a reading, the sample was fused (not
/// input_rejected, whose flags are the previous sample's) and flags().mag_ignored is set after
/// the update. mag_ignored covers every reason an estimator has: a reading that is non-finite or
/// of an implausible strength (sensor_checks.hpp, every MARG estimator), almost parallel to
/// gravity (the static solvers, roleq), or judged disturbed (reckon's MagDisturbanceDetector,
/// the only one that judges the field's consistency). A reading used with a reduced gain (reckon
/// after its longest full rejection) counts as used. Call it right after update().
inline bool mag_rejected(const Estimator& estimator, const ImuSample& s) noexcept {
    return mag_judged(estimator, s) && estimator.flags().mag_ignored;
}

/// A running count of mag_rejected() samples and whether the field is judged disturbed now: the
/// newest sample with a magnetometer reading was rejected. Samples without a reading leave the
/// state as it is (the AK8963 is slower than the gyro). Plain data, no allocation.
struct MagRejectionTracker {
    std::uint64_t rejected_samples = 0;  ///< mag_rejected() samples since start
    std::uint64_t mag_samples = 0;       ///< fused samples that had a reading (the denominator)
    bool disturbed = false;              ///< the newest reading was rejected

    /// Observes the update of `estimator` that fused `s`; returns mag_rejected(estimator, s).
    bool observe(const Estimator& estimator, const ImuSample& s) noexcept {
        if (!mag_judged(estimator, s)) return false;
        const bool rejected = estimator.flags().mag_ignored;
        ++mag_samples;
        if (rejected) ++rejected_samples;
        disturbed = rejected;
        return rejected;
    }
};

}  // namespace reckon

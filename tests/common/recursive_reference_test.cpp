// The recursive filters against the Python AHRS library's outputs (tests/data/ahrs). Each
// case says how the reference maps into body->ENU and whether it is a trustworthy target (see
// summary.md there and docs/estimators.md here for why each verdict is what it is).
#include "reference_harness.hpp"

#include "common/math/frames.hpp"

#include <gtest/gtest.h>

namespace reckon::testing {
namespace recursive_reference_test {  // not anonymous: a unity build merges its binary's anonymous namespaces

class RecursiveReference : public ::testing::TestWithParam<ReferenceCase> {};

TEST_P(RecursiveReference, AgreesWithTheReference) { check_reference_case(GetParam()); }

// variant, algorithm, use_mag, frame, consistent, start_from_truth.
const ReferenceCase kCases[] = {
    // The library's 'closed' method is the exact exponential map, as ours.
    {"angularrate", "angular-rate", false, Frame::enu, true, true},
    // Mahony is the one library class that is ENU-consistent with specific force.
    {"mahony_marg", "mahony", true, Frame::enu, true, true},
    {"mahony_imu", "mahony", false, Frame::enu, true, true},
    // Euler-angle blending: heading spikes at every ±180 deg crossing (MARG), yaw frozen at 0 (IMU).
    {"complementary_marg", "complementary", true, Frame::nwu, false, true},
    {"complementary_imu", "complementary", false, Frame::enu, false, true},
    // Inconsistent with specific force in every frame (tilt error ~dip); the IMU variant in
    // 'ENU' converges upside down ('NED' below, on its own).
    {"ekf_marg", "ekf", true, Frame::enu, false, true},
    {"ekf_imu", "ekf", false, Frame::enu, false, true},
    {"ekf_marg_ned", "ekf", true, Frame::nwu, false, true},
    // Fixed NED-style references against specific force, and a correction that vanishes with
    // the gyro rate.
    {"fourati", "fourati", true, Frame::nwu, false, false},
};

INSTANTIATE_TEST_SUITE_P(Ahrs, RecursiveReference, ::testing::ValuesIn(kCases),
                         [](const ::testing::TestParamInfo<ReferenceCase>& info) { return info.param.variant; });

// Without a magnetometer the heading is unobservable: a filter can only carry what its start and
// the gyro give it. The reference's tilt is sound in these cases, so ours must be at least as
// good there, whatever the reference makes of the heading.
void expect_inclination_at_least_as_good(const FidelityNumbers& n) {
    EXPECT_LE(n.ours_split.inclination_deg, n.reference_split.inclination_deg)
        << "ours " << n.ours_split.inclination_deg << " deg inclination RMS, the reference "
        << n.reference_split.inclination_deg;
}

TEST(RecursiveReferenceInclination, complementary_imu) {
    expect_inclination_at_least_as_good(
        measure_reference_case({"complementary_imu", "complementary", false, Frame::enu, false, true}));
}

// AQUA was called with our body->ENU truth as q0, but the class reads q0 as its own
// world->body (north-west-up) quaternion, so it started from a different attitude: nwu_to_enu
// ⊗ conj(q_true[0]) in our terms. We start from that same attitude: the MARG variant then
// agrees from the first sample, and the IMU variant, whose heading is unobservable and keeps
// what the start gave it, can be compared at all.
Eigen::Quaterniond aqua_library_start() { return nwu_to_enu() * reference_inputs().truth.front()->conjugate(); }

TEST(RecursiveReferenceAqua, aqua_marg) {
    check_reference_case({"aqua_marg", "aqua", true, Frame::nwu_conj, true, false}, aqua_library_start());
}
TEST(RecursiveReferenceAqua, aqua_imu) {
    check_reference_case({"aqua_imu", "aqua", false, Frame::nwu_conj, true, false}, aqua_library_start());
}

// From our own start (the first sample's TRIAD), the MARG variant must still meet the reference
// once both have converged.
TEST(RecursiveReferenceAqua, aqua_marg_from_own_start) {
    check_reference_case({"aqua_marg", "aqua", true, Frame::nwu_conj, true, false});
}

// The library's IMU EKF in 'NED' has a_ref = (0, 0, 1), the direction a specific-force
// accelerometer reads, so its tilt is right (z up) and, started from q_true[0], it reads as ENU.
// It is still not a target: its process noise carries an extra factor Δt/2 and its covariance is
// not carried to the corrected estimate, so tilt innovations turn its unobservable heading. That
// happens to cancel part of the gyro's heading drift on this sequence (14.8 deg RMS against the
// gyro's own 18.5 deg), which no correct IMU filter can do: there is no heading information
// without a magnetometer. The fair comparison is the observable part, the inclination.
TEST(RecursiveReferenceEkf, ekf_imu_ned) {
    const FidelityNumbers n = measure_reference_case({"ekf_imu_ned", "ekf", false, Frame::enu, false, true});
    record_fidelity(n);
    expect_inclination_at_least_as_good(n);
}

}  // namespace recursive_reference_test
}  // namespace reckon::testing

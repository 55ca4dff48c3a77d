// The static family (and ROLEQ) against the Python AHRS library's outputs (see docs/estimators.md
// for why each case is consistent or defective, and the numbers measured).
#include "reference_harness.hpp"

#include <gtest/gtest.h>

namespace reckon::testing {
namespace static_reference_test {  // not anonymous: a unity build merges its binary's anonymous namespaces

class StaticReference : public ::testing::TestWithParam<ReferenceCase> {};

TEST_P(StaticReference, AgreesWithTheReference) { check_reference_case(GetParam()); }

const ReferenceCase kCases[] = {
    // Exact two-vector solutions with the measured dip, as ours: consistent in NWU.
    {"tilt_marg", "tilt", true, Frame::nwu, true, false},
    {"famc", "famc", true, Frame::nwu, true, false},
    {"saam", "saam", true, Frame::nwu_conj, true, false},
    // Yaw 0 by construction: the same quaternion whatever the world's horizontal axes are.
    {"tilt_imu", "tilt", false, Frame::enu, true, false},
    // With the magnetometer in mT the unnormalised accelerometer outweighs it ~2400:1, which
    // makes the library's answer the accelerometer-first one, as ours.
    {"davenport", "davenport", true, Frame::nwu, true, false},
    // Defective: QUEST's dip sign contradicts specific force (43.7 deg tilt error), FLAE's
    // symbolic root, OLEQ's unconverged random starts (and NED's swapped sin/cos).
    {"quest", "quest", true, Frame::nwu, false, false},
    {"flae", "flae", true, Frame::nwu, false, false},
    {"oleq", "oleq", true, Frame::enu, false, false},
    {"oleq_ned", "oleq", true, Frame::ned, false, false},
    // ROLEQ: recursive, started from the truth as the library was. Its 'NED' variant swaps sin
    // and cos in the field reference and starts from the ENU q0 (a 180 deg transient).
    {"roleq", "roleq", true, Frame::enu, true, true},
    {"roleq_ned", "roleq", true, Frame::ned, false, true},
};

INSTANTIATE_TEST_SUITE_P(Ahrs, StaticReference, ::testing::ValuesIn(kCases),
                         [](const ::testing::TestParamInfo<ReferenceCase>& info) { return info.param.variant; });

// Where QUEST, FLAE and OLEQ are defective, the algorithm done right is still known: all three
// solve Wahba's problem, whose optimum for this pair (the reference dip taken from the sample,
// our default) is the accelerometer-first attitude that the library's FAMC returns correctly.
// So beyond beating the defective output, ours must meet the consistent FAMC output.
class StaticDefectiveReference : public ::testing::TestWithParam<std::string> {};

TEST_P(StaticDefectiveReference, MeetsTheConsistentOptimum) {
    const FidelityNumbers n = measure_reference_case({"famc", GetParam(), true, Frame::nwu, true, false});
    EXPECT_LT(n.vs_reference_deg, 0.5) << GetParam() << " against the library's FAMC (NWU)";
}

INSTANTIATE_TEST_SUITE_P(Ahrs, StaticDefectiveReference, ::testing::Values("quest", "flae", "oleq"),
                         [](const ::testing::TestParamInfo<std::string>& info) { return info.param; });

}  // namespace static_reference_test
}  // namespace reckon::testing

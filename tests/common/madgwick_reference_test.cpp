#include "reference_harness.hpp"

#include <gtest/gtest.h>

namespace reckon::testing {
namespace madgwick_reference_test {  // not anonymous: a unity build merges its binary's anonymous namespaces

class MadgwickReference : public ::testing::TestWithParam<ReferenceCase> {};

TEST_P(MadgwickReference, AgreesWithTheReference) { check_reference_case(GetParam()); }

// The library's MARG Madgwick ignores q0 and starts from its own e-compass; ours initialises
// from the first sample likewise (both are exact at rest).
const ReferenceCase kCases[] = {
    {"madgwick_marg", "madgwick", true, Frame::nwu, true, false},
    {"madgwick_imu", "madgwick", false, Frame::enu, true, true},
};

INSTANTIATE_TEST_SUITE_P(Ahrs, MadgwickReference, ::testing::ValuesIn(kCases),
                         [](const ::testing::TestParamInfo<ReferenceCase>& info) { return info.param.variant; });

}  // namespace madgwick_reference_test
}  // namespace reckon::testing

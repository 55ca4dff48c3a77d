#pragma once

#include <cmath>
#include <numbers>

namespace reckon::sim {

inline constexpr double kTwoPi = 2.0 * std::numbers::pi;

/// A progress and its first and second derivatives with respect to its parameter.
struct Progress {
    double s, ds, dds;  // s, ds/dtau, d2s/dtau2
};

/// Raised-cosine progress over tau in [0, 1]: s(0) = 0, s(1) = 1, and the rate s' = 1 - cos(2 pi
/// tau) starts and ends at zero, as does s'': no jump in speed or in acceleration. The turns of the
/// simulated paths and of the calibration motions share it.
inline Progress raised_cosine_progress(double tau) {
    return {tau - std::sin(kTwoPi * tau) / kTwoPi, 1.0 - std::cos(kTwoPi * tau), kTwoPi * std::sin(kTwoPi * tau)};
}

}  // namespace reckon::sim

#pragma once

#include <string_view>

namespace reckon {

/// The recursive estimator the node and the navigation tools use when none is named and no
/// better one is known for the vehicle (default_estimator_for in common/nav/pipelines.hpp picks
/// `tilt` for a board with its magnetometer). The node's product is position, so this is the
/// recursive estimator with the lowest position error through our strapdown pipeline (which aids
/// the estimator only at confirmed stops and learns the gyro bias itself): madgwick, over the
/// eleven simulated experiments on four seeds and on the real foot-mounted walks without a
/// magnetometer (docs/orientation.md, "Choosing the default estimator"). For orientation alone,
/// `reckon` is best on the real BROAD trials; `fuse` always names its algorithm.
inline constexpr std::string_view kDefaultEstimator = "madgwick";

}  // namespace reckon

#include "common/nav/rest_batch_mean_variance.hpp"

#include <algorithm>
#include <limits>

namespace reckon {

Eigen::Vector3d rest_batch_mean_variance_rads2(const std::vector<Eigen::Vector3d>& readings) {
    const std::size_t n = readings.size();
    if (n < 2) return Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
    Eigen::Vector3d mean{0, 0, 0};
    for (const Eigen::Vector3d& r : readings) mean += r;
    mean /= static_cast<double>(n);
    Eigen::Vector3d m2{0, 0, 0};
    for (const Eigen::Vector3d& r : readings) m2 += (r - mean).cwiseAbs2();
    const Eigen::Vector3d white = m2 / static_cast<double>(n - 1) / static_cast<double>(n);

    const std::size_t batches = std::min(kRestBatches, n / kRestMinBatchSamples);
    if (batches < 2) return white;
    // Equal batches over the whole rest; the remainder spread one reading at a time over the
    // first ones, so that no reading is left out.
    std::vector<Eigen::Vector3d> batch_means(batches, Eigen::Vector3d::Zero());
    const std::size_t base = n / batches, extra = n % batches;
    std::size_t at = 0;
    for (std::size_t b = 0; b < batches; ++b) {
        const std::size_t len = base + (b < extra ? 1 : 0);
        for (std::size_t k = 0; k < len; ++k) batch_means[b] += readings[at++];
        batch_means[b] /= static_cast<double>(len);
    }
    Eigen::Vector3d batch_mean{0, 0, 0};
    for (const Eigen::Vector3d& m : batch_means) batch_mean += m;
    batch_mean /= static_cast<double>(batches);

    Eigen::Vector3d out;
    for (int axis = 0; axis < 3; ++axis) {
        double ss = 0.0, lag1 = 0.0;
        for (std::size_t b = 0; b < batches; ++b) {
            const double d = batch_means[b][axis] - batch_mean[axis];
            ss += d * d;
            if (b + 1 < batches) lag1 += d * (batch_means[b + 1][axis] - batch_mean[axis]);
        }
        const double scatter = ss / static_cast<double>(batches - 1);
        const auto b_count = static_cast<double>(batches);
        // Two batch means cannot show a correlation: take them for one trend (B_eff = 1).
        double effective = 1.0;
        if (batches >= 3 && ss > 0.0) {
            const double rho = std::clamp(lag1 / ss, 0.0, 1.0);
            effective = std::clamp(b_count * (1.0 - rho) / (1.0 + rho), 1.0, b_count);
        }
        out[axis] = std::max(white[axis], scatter / effective);
    }
    return out;
}

}  // namespace reckon

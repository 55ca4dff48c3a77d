#include "common/nav/gyro_bias_prior.hpp"
#include "common/nav/rest_batch_mean_variance.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace reckon {
namespace rest_batch_mean_variance_test {

// `n` still readings of a gyro reading bias 0 plus AR(1) noise of standard deviation `sigma`
// and lag-1 autocorrelation `rho` (0: white), on every axis.
std::vector<Eigen::Vector3d> still_readings(std::size_t n, double sigma, double rho, unsigned seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> noise(0.0, sigma);
    std::vector<Eigen::Vector3d> out;
    Eigen::Vector3d x(noise(rng), noise(rng), noise(rng));
    for (std::size_t i = 0; i < n; ++i) {
        out.push_back(x);
        x = rho * x + std::sqrt(1.0 - rho * rho) * Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    }
    return out;
}

// The variance of the mean of n AR(1) readings: sigma^2 / n (1 + rho) / (1 - rho) for n much
// longer than the correlation.
double ar1_mean_variance(std::size_t n, double sigma, double rho) {
    return sigma * sigma / static_cast<double>(n) * (1.0 + rho) / (1.0 - rho);
}

TEST(RestBatchMeanVariance, WhiteNoiseGivesTheWhiteFigure) {
    const double sigma = 0.002;
    double log_ratio_sum = 0.0;
    int count = 0;
    for (unsigned seed = 1; seed <= 20; ++seed) {
        const auto v = rest_batch_mean_variance_rads2(still_readings(400, sigma, 0.0, seed));
        for (int axis = 0; axis < 3; ++axis) {
            // Never below the white figure; above it by the batch means' own scatter (9 degrees
            // of freedom: a factor of 2 now and then).
            EXPECT_GE(v[axis], 0.5 * ar1_mean_variance(400, sigma, 0.0));
            EXPECT_LT(v[axis], 4.0 * ar1_mean_variance(400, sigma, 0.0));
            log_ratio_sum += std::log(v[axis] / ar1_mean_variance(400, sigma, 0.0));
            ++count;
        }
    }
    EXPECT_LT(std::exp(log_ratio_sum / count), 1.8);  // on average close to sigma^2 / N
}

TEST(RestBatchMeanVariance, CorrelatedStillReadingsAreKnownByTheirLength) {
    // An IMU's filtered readings (lag-1 autocorrelation 0.9 at the sample rate): the mean's true
    // variance is 19 times the white figure. The white-noise test refutes such a rest and the
    // rule before weighed it by its block wander, the same for 2 s as for 10 s; by batch means
    // it is known within a factor of about 2 of the truth, and a rest five times as long
    // knows the bias about five times better. Each estimate has the scatter of a variance from
    // ten batch means (a factor of 3 either way is not rare); their geometric mean is close.
    const double sigma = 0.002, rho = 0.9;
    double log_ratio_sum = 0.0;
    int count = 0;
    for (unsigned seed = 1; seed <= 10; ++seed) {
        const auto short_rest = still_readings(400, sigma, rho, seed);
        const auto long_rest = still_readings(2000, sigma, rho, seed + 100);
        const Eigen::Vector3d v_short = rest_batch_mean_variance_rads2(short_rest);
        const Eigen::Vector3d v_long = rest_batch_mean_variance_rads2(long_rest);
        for (int axis = 0; axis < 3; ++axis) {
            const double truth = ar1_mean_variance(2000, sigma, rho);
            EXPECT_GT(v_long[axis], truth / 6.0) << seed;
            EXPECT_LT(v_long[axis], truth * 6.0) << seed;
            log_ratio_sum += std::log(v_long[axis] / truth);
            ++count;
        }
        EXPECT_LT(v_long.sum(), 0.5 * v_short.sum()) << seed;

        // What the white-noise test makes of the long rest: refuted, its wander on every axis.
        Eigen::Vector3d mean{0, 0, 0}, m2{0, 0, 0};
        for (const auto& r : long_rest) mean += r / 2000.0;
        for (const auto& r : long_rest) m2 += (r - mean).cwiseAbs2();
        RestBlockMeans blocks;
        for (const auto& r : long_rest) blocks.add(r);
        const Eigen::Vector3d old_rule = rest_mean_variance_rads2(m2 / 1999.0, 2000, blocks.variance(), blocks.blocks());
        EXPECT_GT(old_rule.minCoeff(), 10.0 * ar1_mean_variance(2000, sigma, rho)) << seed;
    }
    EXPECT_GT(std::exp(log_ratio_sum / count), 0.5);
    EXPECT_LT(std::exp(log_ratio_sum / count), 2.0);
}

TEST(RestBatchMeanVariance, ATrendIsKnownOnlyToItsWander) {
    // A foot creeping into its first step: the rate grows from 0 to c over the rest, so its mean
    // is c / 2 off the bias. Its batch means follow one another: the estimate keeps most of
    // their scatter instead of dividing it by the batches.
    const double c = 0.01;
    std::vector<Eigen::Vector3d> creep = still_readings(400, 0.0005, 0.0, 3);
    for (std::size_t i = 0; i < creep.size(); ++i) creep[i].z() += c * static_cast<double>(i) / 400.0;
    const Eigen::Vector3d v = rest_batch_mean_variance_rads2(creep);
    EXPECT_GT(std::sqrt(v.z()), 0.2 * c);      // about half the mean's c / 2 offset: a tenth would be white
    EXPECT_LT(std::sqrt(v.x()), 0.1 * std::sqrt(v.z()));  // the still axes are known as still ones
}

TEST(RestBatchMeanVariance, ShortRestsAndEdges) {
    EXPECT_TRUE(std::isinf(rest_batch_mean_variance_rads2({}).x()));
    EXPECT_TRUE(std::isinf(rest_batch_mean_variance_rads2({Eigen::Vector3d(1, 2, 3)}).x()));
    // Under two batches of kRestMinBatchSamples: the white figure of the readings.
    const auto few = still_readings(15, 0.002, 0.0, 5);
    Eigen::Vector3d mean{0, 0, 0}, m2{0, 0, 0};
    for (const auto& r : few) mean += r / 15.0;
    for (const auto& r : few) m2 += (r - mean).cwiseAbs2();
    const Eigen::Vector3d white = m2 / 14.0 / 15.0;
    EXPECT_LT((rest_batch_mean_variance_rads2(few) - white).cwiseAbs().maxCoeff(), 1e-18);
    // A reading that never changed (quantised, no noise): zero, taken at face value.
    EXPECT_LT(rest_batch_mean_variance_rads2(std::vector<Eigen::Vector3d>(50, Eigen::Vector3d(0.01, 0, 0))).maxCoeff(),
              1e-30);
    // Every reading counts: 23 readings (remainder 3) and 29 (remainder 9) give finite figures.
    for (const std::size_t n : {23u, 29u, 101u}) EXPECT_TRUE(rest_batch_mean_variance_rads2(still_readings(n, 0.002, 0.0, 9)).allFinite());
}

}  // namespace rest_batch_mean_variance_test
}  // namespace reckon

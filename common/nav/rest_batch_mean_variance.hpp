#pragma once

#include <Eigen/Core>

#include <cstddef>
#include <vector>

namespace reckon {

/// Batches a rest's readings are cut into to estimate how well their mean is known: Schmeiser
/// ("Batch size effects in the analysis of simulation output", Operations Research 30(3), 1982)
/// finds 10 to 30 batches enough; the fewest gives the longest batches, the ones most likely to
/// outlast the noise's correlation, which is what the estimate rests on.
inline constexpr std::size_t kRestBatches = 10;

/// Fewest readings per batch (below it a batch mean is hardly a mean).
inline constexpr std::size_t kRestMinBatchSamples = 10;

/// Variance of the mean of a rest's gyro readings (time order) as an estimate of the bias, per
/// axis, whatever the spectrum of what the rest reads besides the bias [rad^2/s^2].
///
/// A still IMU's readings are not white: its internal low-pass filter correlates them over tens
/// of milliseconds (x-io's NGIMU at 400 Hz: lag-1 autocorrelation 0.9), and a standing foot sways
/// and trembles on its strap. sigma^2 / N (the white-noise figure) then claims far too much for a
/// long rest, and a test of the block means against sigma^2 / block refutes every real rest; a
/// refuted rest weighed by its wander alone counts the same whether it lasts 0.3 s or 13 s.
/// Instead, by batch means (the standard estimator of a mean's variance for a stationary
/// correlated series): kRestBatches consecutive batches (fewer, of kRestMinBatchSamples, for a
/// short rest), s_B^2 the variance of their means; a stationary rest's batches longer than its
/// correlation time are nearly independent, and the mean's variance is s_B^2 / B. A rest that is
/// not stationary (a foot creeping into its first step or settling after its last, a slow
/// turn) has serially correlated batch means: their lag-1 autocorrelation rho says how many of
/// the B are independent, B_eff = B (1 - rho) / (1 + rho) (the AR(1) effective sample size), at
/// least 1 (then the mean is known to its wander s_B^2, what a trend leaves); two batches cannot
/// show a correlation and count as one. Never below the white-noise figure. Fewer than two batches: the white-noise figure of the readings' own
/// variance (below 2 readings: infinity).
Eigen::Vector3d rest_batch_mean_variance_rads2(const std::vector<Eigen::Vector3d>& readings);

}  // namespace reckon

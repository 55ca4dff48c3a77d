#include "common/fusion/fuse_run.hpp"

namespace reckon {
namespace {

// The one loop of both runs: `after_update(i)` sees the estimator right after sample i.
template <typename AfterUpdate>
void run_steps(Estimator& estimator, const std::vector<ImuSample>& samples, std::optional<double> fixed_rate_hz,
               std::optional<Eigen::Quaterniond> q0, AfterUpdate&& after_update) {
    if (q0) estimator.reset(*q0);
    for (std::size_t i = 0; i < samples.size(); ++i) {
        const double dt = i == 0 ? 0.0 : fixed_rate_hz ? 1.0 / *fixed_rate_hz : samples[i].t_s - samples[i - 1].t_s;
        estimator.update(samples[i], dt);
        after_update(i);
    }
}

}  // namespace

std::vector<Eigen::Quaterniond> run_estimator(Estimator& estimator, const std::vector<ImuSample>& samples,
                                              std::optional<double> fixed_rate_hz,
                                              std::optional<Eigen::Quaterniond> q0) {
    std::vector<Eigen::Quaterniond> out;
    out.reserve(samples.size());
    run_steps(estimator, samples, fixed_rate_hz, q0, [&](std::size_t) { out.push_back(estimator.orientation()); });
    return out;
}

DiagnosedRun run_estimator_diagnosed(Estimator& estimator, const std::vector<ImuSample>& samples,
                                     std::optional<double> fixed_rate_hz, std::optional<Eigen::Quaterniond> q0) {
    DiagnosedRun run;
    run.orientations.reserve(samples.size());
    run.mag_rejected.reserve(samples.size());
    run_steps(estimator, samples, fixed_rate_hz, q0, [&](std::size_t i) {
        run.orientations.push_back(estimator.orientation());
        run.mag_rejected.push_back(run.totals.observe(estimator, samples[i]) ? 1 : 0);
    });
    return run;
}

}  // namespace reckon

// reckon-bench: nanoseconds per update of every registered estimator (MARG and IMU-only
// variants), on a realistic noisy motion. A separate target, never a timed test: run it by hand
// (build/tests/bench/reckon-bench) and compare with the table in docs/orientation.md ("Speed").
#include "common/fusion/estimator_registry.hpp"
#include "common/math/quaternion.hpp"

#include <benchmark/benchmark.h>

#include <random>
#include <string>
#include <vector>

namespace {

using namespace reckon;

// 4096 samples of a sensor tumbling at up to 1 rad/s with noise, 100 Hz.
const std::vector<ImuSample>& motion() {
    static const std::vector<ImuSample> samples = [] {
        std::vector<ImuSample> v;
        std::mt19937 rng(7);
        std::normal_distribution<double> n(0.0, 1.0);
        Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
        const Eigen::Vector3d field(0.0, 29.453, -28.176);
        for (int i = 0; i < 4096; ++i) {
            const double t = i * 0.01;
            const Eigen::Vector3d w(0.8 * std::sin(0.7 * t), 0.6 * std::cos(0.5 * t), 1.0 * std::sin(0.3 * t));
            q = integrate_body_rate(q, w, 0.01);
            ImuSample s;
            s.t_s = t;
            s.gyro_rads = w + 0.003 * Eigen::Vector3d(n(rng), n(rng), n(rng));
            s.acc_mps2 = q.conjugate() * Eigen::Vector3d(0, 0, 9.81) + 0.03 * Eigen::Vector3d(n(rng), n(rng), n(rng));
            s.mag_uT = q.conjugate() * field + 0.25 * Eigen::Vector3d(n(rng), n(rng), n(rng));
            v.push_back(s);
        }
        return v;
    }();
    return samples;
}

void bench_update(benchmark::State& state, std::string name, bool use_mag) {
    auto est = build_estimator(name, use_mag);
    const auto& samples = motion();
    std::size_t i = 0;
    for (auto _ : state) {
        est->update(samples[i], 0.01);
        benchmark::DoNotOptimize(est->orientation());
        i = (i + 1) & 4095;
    }
    state.SetItemsProcessed(state.iterations());
}

}  // namespace

int main(int argc, char** argv) {
    for (const EstimatorInfo& info : estimator_registry()) {
        const std::string name(info.name);
        if (info.magnetometer != SensorUse::none) {
            benchmark::RegisterBenchmark((name + "/marg").c_str(), bench_update, name, true);
        }
        if (info.has_imu_variant()) benchmark::RegisterBenchmark((name + "/imu").c_str(), bench_update, name, false);
    }
    benchmark::Initialize(&argc, argv);
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}

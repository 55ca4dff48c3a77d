// libFuzzer target for parse_imu_csv (tests/fuzz/README.md): any bytes are either a recording
// whose every value is finite and within the chip's bounds, in time order, with each optional
// column either absent or one entry per sample; or a CsvError of a few hundred bytes at most.
// Anything else thrown, and any sanitizer report, is a failure.
#include "common/data/imu_csv.hpp"

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string_view>

namespace {

using namespace reckon;

void require(bool ok) {
    if (!ok) std::abort();
}

bool within(const Eigen::Vector3d& v, double max_abs) { return v.allFinite() && v.cwiseAbs().maxCoeff() <= max_abs; }

void check(const ImuRecording& rec) {
    require(!rec.samples.empty());
    const std::size_t n = rec.samples.size();
    require(rec.truth.empty() || rec.truth.size() == n);
    require(rec.eval.empty() || rec.eval.size() == n);
    require(rec.position_truth.empty() || rec.position_truth.size() == n);
    for (std::size_t i = 0; i < n; ++i) {
        const ImuSample& s = rec.samples[i];
        require(std::isfinite(s.t_s) && std::abs(s.t_s) <= kMaxTime_s);
        require(i == 0 || s.t_s >= rec.samples[i - 1].t_s);
        require(within(s.gyro_rads, kMaxGyro_rads));
        require(within(s.acc_mps2, kMaxAcc_mps2));
        require(!s.mag_uT || within(*s.mag_uT, kMaxMag_uT));
    }
    for (const auto& q : rec.truth) require(!q || (q->coeffs().allFinite() && std::abs(q->norm() - 1.0) < 1e-9));
    for (const auto& p : rec.position_truth) require(!p || within(*p, kMaxPosition_m));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    try {
        check(parse_imu_csv(text));
    } catch (const CsvError& e) {
        require(std::string_view(e.what()).size() <= 400);
    } catch (...) {
        std::abort();
    }
    // The row limit is reached without a huge input: a small one refuses or parses the same way.
    try {
        const ImuRecording rec = parse_imu_csv(text, 2);
        require(rec.samples.size() <= 2);
        check(rec);
    } catch (const CsvError& e) {
        require(std::string_view(e.what()).size() <= 400);
    } catch (...) {
        std::abort();
    }
    return 0;
}

#include "reference_harness.hpp"

#include "common/fusion/estimator_registry.hpp"
#include "common/fusion/fuse_run.hpp"
#include "common/math/frames.hpp"
#include "tests/support/test_data.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace reckon::testing {
namespace {


double deg(double rad) { return rad * 180.0 / std::numbers::pi; }

// Angle of a^-1 ⊗ b, sign of either ignored, as 2 atan2(|vector part|, |scalar part|): exact at
// small angles, where 2 acos|a.b| cannot resolve less than ~3e-8 rad.
double angle_between_rad(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
    const Eigen::Quaterniond e = a.normalized().conjugate() * b.normalized();
    return 2.0 * std::atan2(e.vec().norm(), std::abs(e.w()));
}

}  // namespace

const char* frame_name(Frame f) noexcept {
    switch (f) {
        case Frame::enu: return "ENU";
        case Frame::nwu: return "NWU";
        case Frame::nwu_conj: return "NWU conj";
        case Frame::ned: return "NED";
        case Frame::ned_conj: return "NED conj";
    }
    return "?";
}

const ImuRecording& reference_inputs() {
    static const ImuRecording rec = [] {
        // The reference names its truth columns qw..qz; ours are qw_true..qz_true.
        std::string text = read_test_data("ahrs/inputs_dev.csv.gz");
        const std::string from = ",qw,qx,qy,qz", to = ",qw_true,qx_true,qy_true,qz_true";
        const auto at = text.find(from);
        if (at != std::string::npos && at < text.find('\n')) text.replace(at, from.size(), to);
        return parse_imu_csv(text);
    }();
    return rec;
}

std::vector<Eigen::Quaterniond> reference_truth() {
    std::vector<Eigen::Quaterniond> t;
    for (const auto& q : reference_inputs().truth) {
        if (!q) throw std::runtime_error("reference input row without truth");
        t.push_back(*q);
    }
    return t;
}

std::vector<Eigen::Quaterniond> read_reference_output(const std::string& variant) {
    // Each case maps its output into every frame; parse each file once per test binary.
    static std::map<std::string, std::vector<Eigen::Quaterniond>> cache;
    if (const auto hit = cache.find(variant); hit != cache.end()) return hit->second;
    const std::string text = read_test_data("ahrs/outputs/dev_" + variant + ".csv.gz");
    std::vector<Eigen::Quaterniond> out;
    std::istringstream in(text);
    std::string line;
    std::getline(in, line);  // header t,qw,qx,qy,qz
    while (std::getline(in, line)) {
        double v[5];
        char comma;
        std::istringstream row(line);
        row >> v[0] >> comma >> v[1] >> comma >> v[2] >> comma >> v[3] >> comma >> v[4];
        if (!row) throw std::runtime_error("dev_" + variant + ".csv: unreadable row '" + line + "'");
        out.emplace_back(v[1], v[2], v[3], v[4]);
    }
    cache.emplace(variant, out);
    return out;
}

Eigen::Quaterniond reference_to_enu(const Eigen::Quaterniond& q, Frame f) {
    switch (f) {
        case Frame::enu: return q;
        case Frame::nwu: return nwu_to_enu() * q;
        case Frame::nwu_conj: return nwu_to_enu() * q.conjugate();
        case Frame::ned: return ned_to_enu() * q;
        case Frame::ned_conj: return ned_to_enu() * q.conjugate();
    }
    return q;
}

std::vector<Eigen::Quaterniond> reference_in(const std::string& variant, Frame f) {
    std::vector<Eigen::Quaterniond> out;
    for (const auto& q : read_reference_output(variant)) out.push_back(reference_to_enu(q.normalized(), f));
    return out;
}

double rms_after_first_tenth_deg(const std::vector<Eigen::Quaterniond>& a, const std::vector<Eigen::Quaterniond>& b) {
    if (a.size() != b.size() || a.size() < 10) throw std::invalid_argument("sequences of different or tiny length");
    const std::size_t skip = a.size() / 10;
    double sum = 0.0;
    for (std::size_t k = skip; k < a.size(); ++k) {
        const double d = angle_between_rad(a[k], b[k]);
        sum += d * d;
    }
    return deg(std::sqrt(sum / static_cast<double>(a.size() - skip)));
}

OrientationRmse split_rmse_after_first_tenth(const std::vector<Eigen::Quaterniond>& est) {
    const auto& truth = reference_inputs().truth;
    const std::size_t skip = est.size() / 10;
    const std::vector<Eigen::Quaterniond> tail(est.begin() + static_cast<std::ptrdiff_t>(skip), est.end());
    const std::vector<std::optional<Eigen::Quaterniond>> truth_tail(truth.begin() + static_cast<std::ptrdiff_t>(skip),
                                                                    truth.end());
    return orientation_rmse(tail, truth_tail);
}

std::vector<Eigen::Quaterniond> run_ours(const ReferenceCase& c, std::optional<Eigen::Quaterniond> q0) {
    const ImuRecording& rec = reference_inputs();
    auto est = build_estimator(c.algorithm, c.use_mag);
    // The reference steps with 1/fs (100 Hz) and updates row k from row k-1 with sample k.
    if (!q0 && c.start_from_truth) q0 = *rec.truth.front();
    return run_estimator(*est, rec.samples, 100.0, q0);
}

FidelityNumbers measure_reference_case(const ReferenceCase& c, std::optional<Eigen::Quaterniond> q0) {
    const std::vector<Eigen::Quaterniond> truth = reference_truth();
    const std::vector<Eigen::Quaterniond> ours = run_ours(c, q0);
    const std::vector<Eigen::Quaterniond> ref = reference_in(c.variant, c.frame);
    if (ref.size() != truth.size()) throw std::runtime_error("dev_" + c.variant + ".csv: wrong number of rows");
    FidelityNumbers n;
    n.vs_reference_deg = rms_after_first_tenth_deg(ours, ref);
    n.ours_vs_truth_deg = rms_after_first_tenth_deg(ours, truth);
    n.reference_vs_truth_deg = rms_after_first_tenth_deg(ref, truth);
    n.reference_best_vs_truth_deg = std::numeric_limits<double>::infinity();
    for (Frame f : kAllFrames) {
        const double r = rms_after_first_tenth_deg(reference_in(c.variant, f), truth);
        if (r < n.reference_best_vs_truth_deg) n.reference_best_vs_truth_deg = r, n.reference_best_frame = f;
    }
    n.ours_split = split_rmse_after_first_tenth(ours);
    n.reference_split = split_rmse_after_first_tenth(ref);
    return n;
}

void record_fidelity(const FidelityNumbers& n) {
    using ::testing::Test;
    Test::RecordProperty("rms_vs_reference_deg", std::to_string(n.vs_reference_deg));
    Test::RecordProperty("rms_vs_truth_deg", std::to_string(n.ours_vs_truth_deg));
    Test::RecordProperty("reference_rms_vs_truth_deg", std::to_string(n.reference_vs_truth_deg));
    Test::RecordProperty("reference_best_frame", frame_name(n.reference_best_frame));
    Test::RecordProperty("reference_best_frame_rms_vs_truth_deg", std::to_string(n.reference_best_vs_truth_deg));
    Test::RecordProperty("inclination_rms_vs_truth_deg", std::to_string(n.ours_split.inclination_deg));
    Test::RecordProperty("heading_rms_vs_truth_deg", std::to_string(n.ours_split.heading_deg));
    Test::RecordProperty("reference_inclination_rms_vs_truth_deg", std::to_string(n.reference_split.inclination_deg));
    Test::RecordProperty("reference_heading_rms_vs_truth_deg", std::to_string(n.reference_split.heading_deg));
}

void check_reference_case(const ReferenceCase& c, std::optional<Eigen::Quaterniond> q0) {
    const FidelityNumbers n = measure_reference_case(c, q0);
    record_fidelity(n);
    if (c.consistent) {
        EXPECT_LT(n.vs_reference_deg, 0.5) << "ours vs truth " << n.ours_vs_truth_deg << " deg, reference vs truth "
                                           << n.reference_vs_truth_deg;
    } else {
        EXPECT_LE(n.ours_vs_truth_deg, n.reference_best_vs_truth_deg)
            << "the reference is defective, but in its best frame (" << frame_name(n.reference_best_frame)
            << ") it is closer to the truth than ours";
    }
}

}  // namespace reckon::testing

// The reckon estimator on two real BROAD trials (Laidig et al., Data 6(7):72, 2021) with its
// defaults, scored with BROAD's metric (total RMSE over eval == 1 rows with a truth). The pins
// are the measured figures plus 0.05 deg, so that any regression fails; an improvement should
// lower them. Published for context (docs/reckon-estimator.md): VQF online 1.38 / 3.21 deg,
// Madgwick (tuned beta) 1.50 / 3.49 deg, Mahony 2.97 / 6.33 deg.
#include "common/data/imu_csv.hpp"
#include "common/eval/orientation_error.hpp"
#include "common/fusion/estimator_registry.hpp"
#include "common/fusion/fuse_run.hpp"
#include "tests/support/test_data.hpp"

#include <gtest/gtest.h>

#include <map>
#include <stdexcept>
#include <string>

namespace reckon {
namespace {

// BROAD's converted files mark occluded marker positions as "nan", which the parser (rightly)
// refuses as a number; an empty cell is its spelling of "no value". Orientation truth is not
// affected (its occluded cells are already empty).
std::string without_nan_cells(const std::string& text) {
    std::string out;
    out.reserve(text.size());
    for (std::size_t i = 0; i < text.size(); ++i) {
        const bool cell_start = i == 0 || text[i - 1] == ',';
        if (cell_start && text.compare(i, 3, "nan") == 0 && (i + 3 == text.size() || text[i + 3] == ',' ||
                                                             text[i + 3] == '\n' || text[i + 3] == '\r')) {
            i += 2;
            continue;
        }
        out += text[i];
    }
    return out;
}

const ImuRecording& trial(const std::string& file) {
    static std::map<std::string, ImuRecording> cache;
    auto it = cache.find(file);
    if (it == cache.end()) {
        it = cache.emplace(file, parse_imu_csv(without_nan_cells(testing::read_test_data("real/" + file)))).first;
    }
    return it->second;
}

OrientationRmse score(const std::string& algorithm, const std::string& file, bool use_mag = true) {
    const ImuRecording& rec = trial(file);
    auto est = build_estimator(algorithm, use_mag);
    return orientation_rmse(run_estimator(*est, rec.samples), rec.truth, rec.eval);
}

struct Pin {
    const char* file;
    double total_deg;  ///< measured with the defaults, before the margin
};

constexpr double kMargin_deg = 0.05;
constexpr Pin kPins[] = {
    {"broad_02_slow_rotation.csv.gz", 1.230},
    {"broad_31_stationary_magnet.csv.gz", 1.645},
};

TEST(BroadRegression, ReckonHoldsItsMeasuredAccuracy) {
    double sum = 0.0;
    for (const Pin& pin : kPins) {
        const OrientationRmse r = score("reckon", pin.file);
        RecordProperty(std::string(pin.file) + "_total_deg", std::to_string(r.total_deg));
        EXPECT_GT(r.samples, 20000u) << pin.file;
        EXPECT_LE(r.total_deg, pin.total_deg + kMargin_deg)
            << pin.file << ": heading " << r.heading_deg << ", inclination " << r.inclination_deg;
        sum += r.total_deg;
    }
    EXPECT_LE(sum / 2.0, 2.2);
}

TEST(BroadRegression, ReckonBeatsEveryOtherEstimatorOnEachTrial) {
    for (const Pin& pin : kPins) {
        const double ours = score("reckon", pin.file).total_deg;
        for (const EstimatorInfo& info : estimator_registry()) {
            if (info.name == "reckon") continue;
            const double theirs = score(std::string(info.name), pin.file, info.magnetometer != SensorUse::none).total_deg;
            EXPECT_LT(ours, theirs) << pin.file << ": " << info.name;
        }
    }
}

}  // namespace
}  // namespace reckon

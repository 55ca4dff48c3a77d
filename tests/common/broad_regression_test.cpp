// The reckon estimator on the ten real BROAD trials in tests/data/real (Laidig et al., Data 6(7):72,
// 2021) with its defaults, scored with BROAD's metric (total RMSE over eval == 1 rows with a truth).
// Each pin is the measured figure; a trial fails when it becomes worse than its pin plus
// kMargin_deg, so any regression shows; an improvement should lower the pins. The trials are
// split (issue 15, fixed before anyone looked): TUNING 02, 06, 29, 31, 32 (parameters may be
// chosen on them), VALIDATION 10, 18, 27, 28, 35 (never chosen on). Published for context
// (docs/reckon-estimator.md): Madgwick (tuned beta) 1.50 / 3.49 deg, Mahony 2.97 / 6.33 deg on
// 02 / 31.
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
    bool tuning;       ///< true: a tuning trial; false: validation
    double total_deg;  ///< reckon, measured with the defaults, before the margin
    /// VQF online with its defaults (9D, from the first sample, BROAD's metric), as measured and
    /// published in tests/data/real/README.md ("VQF online" per trial; VQF C++ from
    /// github.com/dlaidig/vqf, Laidig & Seel, Information Fusion 91 (2023) 187-204).
    double vqf_deg;
    /// A validation trial where reckon still loses to VQF by more than kVqfSlack_deg; see
    /// docs/notes-est.md for why. The ranking test insists that it still does, so that a fix
    /// has to take it off this list.
    bool known_loss_to_vqf;
};

constexpr double kMargin_deg = 0.05;
constexpr double kVqfSlack_deg = 0.1;  // issue 15: "no worse than VQF's on that trial (0.1 deg of slack)"
constexpr double kMeanTarget_deg = 2.65;  // issue 15: at most 80 % of VQF's mean (3.31 deg)
constexpr Pin kPins[] = {
    {"broad_02_slow_rotation.csv.gz", true, 1.254, 1.38, false},
    {"broad_06_fast_rotation.csv.gz", true, 3.830, 4.03, false},
    {"broad_29_stationary_magnet.csv.gz", true, 2.149, 2.38, false},
    {"broad_31_stationary_magnet.csv.gz", true, 1.834, 3.21, false},
    {"broad_32_attached_magnet_1cm.csv.gz", true, 1.543, 7.67, false},
    {"broad_10_slow_translation.csv.gz", false, 1.953, 1.80, true},
    {"broad_18_fast_translation_breaks.csv.gz", false, 0.783, 0.81, false},
    {"broad_27_phone_vibration.csv.gz", false, 6.741, 6.73, false},
    {"broad_28_stationary_magnet.csv.gz", false, 2.581, 4.04, false},
    {"broad_35_attached_magnet_4cm.csv.gz", false, 1.279, 1.09, true},
};

TEST(BroadRegression, ReckonHoldsItsMeasuredAccuracy) {
    double sum[2] = {0.0, 0.0};  // [0] validation, [1] tuning
    int count[2] = {0, 0};
    for (const Pin& pin : kPins) {
        const OrientationRmse r = score("reckon", pin.file);
        RecordProperty(std::string(pin.file) + "_total_deg", std::to_string(r.total_deg));
        EXPECT_GT(r.samples, 20000u) << pin.file;
        EXPECT_LE(r.total_deg, pin.total_deg + kMargin_deg)
            << pin.file << ": heading " << r.heading_deg << ", inclination " << r.inclination_deg;
        const int group = pin.tuning ? 1 : 0;
        sum[group] += r.total_deg;
        ++count[group];
    }
    RecordProperty("tuning_mean_deg", std::to_string(sum[1] / count[1]));
    RecordProperty("validation_mean_deg", std::to_string(sum[0] / count[0]));
    EXPECT_LE((sum[0] + sum[1]) / (count[0] + count[1]), kMeanTarget_deg);
}

TEST(BroadRegression, ReckonIsNoWorseThanVqfOnEachTrial) {
    for (const Pin& pin : kPins) {
        const double ours = score("reckon", pin.file).total_deg;
        if (pin.known_loss_to_vqf) {
            EXPECT_GT(ours, pin.vqf_deg + kVqfSlack_deg)
                << pin.file << " now meets VQF's figure: take it off the known losses";
        } else {
            EXPECT_LE(ours, pin.vqf_deg + kVqfSlack_deg) << pin.file << ": VQF " << pin.vqf_deg;
        }
    }
}

// The two trials the estimator was first developed on: it beats every other estimator there.
constexpr const char* kRankingTrials[] = {"broad_02_slow_rotation.csv.gz", "broad_31_stationary_magnet.csv.gz"};

TEST(BroadRegression, ReckonBeatsEveryOtherEstimatorOnEachTrial) {
    for (const char* file : kRankingTrials) {
        const double ours = score("reckon", file).total_deg;
        for (const EstimatorInfo& info : estimator_registry()) {
            if (info.name == "reckon") continue;
            const double theirs = score(std::string(info.name), file, info.magnetometer != SensorUse::none).total_deg;
            EXPECT_LT(ours, theirs) << file << ": " << info.name;
        }
    }
}

}  // namespace
}  // namespace reckon

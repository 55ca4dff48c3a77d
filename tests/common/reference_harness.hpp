#pragma once

// Our estimators against the Python AHRS library's outputs in tests/data/ahrs (see its
// README: the library has convention slips, so each output is first mapped into body->ENU with
// the frame that explains it). Consistent references: ours must agree within 0.5 deg RMS
// (first 10 % of samples excluded). Defective references: ours must be at least as close to
// the truth as the reference is in the best of the frames below.

#include "common/data/imu_csv.hpp"
#include "common/eval/orientation_error.hpp"

#include <Eigen/Geometry>

#include <optional>
#include <ostream>
#include <string>
#include <vector>

namespace reckon::testing {

/// How a reference output maps into body->ENU.
enum class Frame {
    enu,       ///< already ours
    nwu,       ///< world x = magnetic north, z up: q_enu = q_z(+90) ⊗ q
    nwu_conj,  ///< as nwu, but the class returns world->body
    ned,       ///< world x north, z down
    ned_conj,  ///< as ned, world->body
};

inline constexpr Frame kAllFrames[] = {Frame::enu, Frame::nwu, Frame::nwu_conj, Frame::ned, Frame::ned_conj};

const char* frame_name(Frame f) noexcept;

struct ReferenceCase {
    std::string variant;    ///< reference file dev_<variant>.csv
    std::string algorithm;  ///< our registry name
    bool use_mag;
    Frame frame;
    bool consistent;        ///< false: the reference is defective; judge both against the truth
    bool start_from_truth;  ///< reset(q_true[0]) before the run, as the reference was called
};

inline void PrintTo(const ReferenceCase& c, std::ostream* os) { *os << c.variant; }

/// The shared input sequence (6000 samples at 100 Hz), truth in `truth`.
const ImuRecording& reference_inputs();

/// The truth column of reference_inputs().
std::vector<Eigen::Quaterniond> reference_truth();

/// A reference output, exactly as the library returned it.
std::vector<Eigen::Quaterniond> read_reference_output(const std::string& variant);

Eigen::Quaterniond reference_to_enu(const Eigen::Quaterniond& q, Frame f);

/// A reference output normalised and mapped into body->ENU with `f`.
std::vector<Eigen::Quaterniond> reference_in(const std::string& variant, Frame f);

/// RMS angle between two sequences after the first 10 % of samples [deg]. Exact for small
/// angles (no acos of a value near 1).
double rms_after_first_tenth_deg(const std::vector<Eigen::Quaterniond>& a, const std::vector<Eigen::Quaterniond>& b);

/// Total, heading and inclination RMSE against the truth after the first 10 % of samples.
OrientationRmse split_rmse_after_first_tenth(const std::vector<Eigen::Quaterniond>& est);

/// Our estimator run as the reference was called: 100 Hz steps, started from `q0` when given,
/// else from q_true[0] when the case says so, else from its own initialiser.
std::vector<Eigen::Quaterniond> run_ours(const ReferenceCase& c, std::optional<Eigen::Quaterniond> q0 = std::nullopt);

/// Everything the fidelity table of docs/estimators.md reports for one case [deg].
struct FidelityNumbers {
    double vs_reference_deg = 0.0;        ///< ours against the reference mapped with the case's frame
    double ours_vs_truth_deg = 0.0;
    double reference_vs_truth_deg = 0.0;  ///< the reference mapped with the case's frame
    Frame reference_best_frame = Frame::enu;
    double reference_best_vs_truth_deg = 0.0;  ///< the reference in its best frame of kAllFrames
    OrientationRmse ours_split, reference_split;  ///< vs truth; the reference in the case's frame
};

FidelityNumbers measure_reference_case(const ReferenceCase& c, std::optional<Eigen::Quaterniond> q0 = std::nullopt);

/// Records the numbers as test properties (see --gtest_output=xml).
void record_fidelity(const FidelityNumbers& n);

/// Measures the case, records the numbers and checks it: consistent, ours within 0.5 deg RMS of
/// the reference; defective, ours at least as close to the truth as the reference in its best
/// frame.
void check_reference_case(const ReferenceCase& c, std::optional<Eigen::Quaterniond> q0 = std::nullopt);

}  // namespace reckon::testing

#pragma once

#include "common/eval/experiment_study.hpp"
#include "common/eval/track_error.hpp"

#include <nlohmann/json.hpp>

#include <cstddef>
#include <limits>
#include <ostream>
#include <string>
#include <vector>

namespace reckon::gateway {

/// One row of the thesis's tables: an algorithm's errors on one experiment (tables 8-18), or
/// their means over experiments (tables 19-21).
struct ErrorRow {
    std::string algorithm;
    double displacement_m = 0.0, displacement_pct = 0.0;
    double turn_m = 0.0, turn_pct = 0.0;
    double final_m = 0.0, final_pct = 0.0;
    std::size_t corners = 0;          ///< RDP corners (one experiment; 0 in a mean row)
    std::size_t experiments = 1;      ///< how many experiments a mean row averages
    double worst_displacement_pct = 0.0;  ///< the largest displacement % among them

    // Leg lengths (leg_error): NaN when there is no number (legs unmatched, or none matched in a
    // mean row), never 0.
    static constexpr double kNone = std::numeric_limits<double>::quiet_NaN();
    double leg_error_pct = kNone;         ///< mean |leg error| (a mean row: over the experiments whose legs matched)
    double worst_leg_error_pct = kNone;   ///< the largest |leg error|
    double signed_leg_error_pct = kNone;  ///< mean signed leg error (a shrunk track is negative)
    bool legs_matched = false;            ///< the track's stops paired with the true legs (a mean row: in every experiment)
    std::size_t stops = 0;                ///< stops found on the track (one experiment)
    std::vector<double> legs_true_m, legs_estimated_m;  ///< one experiment: the true legs, the legs between its stops
    /// The RDP corners matched the course's (a mean row: in every experiment). A row that does
    /// not is ranked after every row that does: its turn error scores only the corners it found.
    bool corners_match = true;
    std::size_t true_corners = 0;       ///< RDP corners of the true path (one experiment)
    std::size_t legs_unmatched = 0;     ///< a mean row: experiments whose legs did not match
    std::size_t corner_mismatches = 0;  ///< a mean row: experiments whose corners did not match
    double worst_final_pct = kNone;     ///< a mean row: the largest final % among its experiments
    /// A mean row: what rank_by_displacement (rank_by_turn) ranks it by, the mean over its
    /// experiments of each one's displacement % (turn %), an experiment whose corners did not
    /// match counting its final % instead when that is larger (what it got wrong). NaN in other
    /// rows (ranked by displacement % or turn % itself).
    double ranked_displacement_pct = kNone;
    double ranked_turn_pct = kNone;
    /// Distance of the last estimated point to the truth file's last position, when there is one.
    bool has_truth_final = false;
    double truth_final_m = kNone, truth_final_pct = kNone;
};

/// The row of one scored track; percentages are of `length_m` (the true path's length). No leg
/// or corner information: the legs are unmatched and the corners taken as matching.
ErrorRow error_row(const std::string& algorithm, const TrackError& e, double length_m);
/// The row of one navigated experiment, with its legs and whether its corners match.
ErrorRow error_row(const ExperimentResult& r);

/// Ranked best first by displacement % (the thesis's table 20 order), then turn %, then name.
/// Rows whose corners do not match the course's, and rows with a non-finite number (a diverged
/// estimate), rank after every other row, by what they got wrong: final %, then leg %, then name.
/// A mean row whose corners matched in some of its experiments but not all is ranked with the
/// matching rows by ranked_displacement_pct (each mismatched experiment counting what it got
/// wrong), so that one extra corner in one run of eleven does not rank a good estimator below a
/// bad one that matched everywhere; a mean row that matched in none ranks after, as a
/// mismatched row.
void rank_by_displacement(std::vector<ErrorRow>& rows);
/// Ranked best first by turn % (table 21), then displacement %, then name; the rows that do not
/// match or are not finite after them, as in rank_by_displacement.
void rank_by_turn(std::vector<ErrorRow>& rows);

/// The best of ranked `rows`: the first whose corners match (a mean row: in at least one of its
/// experiments) and whose numbers are finite; nullptr when there is none (a mismatched row is
/// never the best).
const ErrorRow* best_row(const std::vector<ErrorRow>& rows);

/// Per algorithm, the mean of each column over the experiments it appears in (tables 19-21),
/// and its worst displacement % and final %; leg errors are averaged over the experiments whose
/// legs matched (legs_unmatched counts the others), corner mismatches counted.
/// `per_experiment[i]` holds the rows of experiment i. In the order an algorithm first appears;
/// rank them afterwards.
std::vector<ErrorRow> mean_rows(const std::vector<std::vector<ErrorRow>>& per_experiment);

/// The mean of each column over `rows` (the thesis's "Average" line), named "average".
ErrorRow average_row(const std::vector<ErrorRow>& rows);

/// Which columns a table shows.
enum class TableKind {
    experiment,  ///< tables 8-18: rank, algorithm, displacement, turn, final, corners
    overall,     ///< tables 19-20: rank, algorithm, mean displacement, turn, final, worst displacement
    by_turn,     ///< table 21: rank, algorithm, mean turn and displacement
};

/// A GitHub-flavoured Markdown table of ranked `rows`, then the average line; rows whose corners
/// do not match are marked with a dagger and explained in a footnote under the table, and the
/// best row (best_row) is named.
void write_markdown_table(std::ostream& out, const std::vector<ErrorRow>& rows, TableKind kind);

/// One algorithm across experiments: a Markdown table with a row per experiment (its name and
/// path length first), then the mean line. `rows[i]` is the row of `experiments[i]`.
void write_markdown_by_experiment(std::ostream& out, const std::vector<std::string>& experiments,
                                  const std::vector<double>& lengths_m, const std::vector<ErrorRow>& rows);

/// The CSV header of write_csv_rows and the rows themselves (`rank` is the 1-based position in
/// `rows`; `experiment` is "mean" for rows averaged over experiments, then `length_m`,
/// `corners`, `true_corners` and `stops` are empty). The first twelve columns are the original
/// contract; the leg and corner columns follow: leg errors empty when the legs did not match,
/// `corners_match` and `legs_matched` true or false.
inline constexpr const char* kCsvHeader =
    "nav,experiment,rank,algorithm,length_m,displacement_m,displacement_pct,turn_m,turn_pct,final_m,final_pct,corners,"
    "leg_error_pct,worst_leg_error_pct,corners_match,signed_leg_error_pct,legs_matched,true_corners,stops";
void write_csv_rows(std::ostream& out, const std::string& nav, const std::string& experiment, double length_m,
                    const std::vector<ErrorRow>& rows, bool mean);
/// One row's cells in kCsvHeader's order (no line end), for tables that add columns of their own.
std::string csv_cells(const std::string& nav, const std::string& experiment, std::size_t rank, double length_m,
                      const ErrorRow& r, bool mean);
/// A number as the CSV writes it (six significant digits; nan, inf); empty for NaN when `empty_nan`.
std::string csv_number(double v, bool empty_nan = false);

/// Markdown cells for the leg columns: "0.85", "unmatched (3 stops, 5 needed)" (the mean
/// column; the others "–") or, in a mean row, "0.85 (2 unmatched)".
std::string markdown_leg(const ErrorRow& r, double ErrorRow::*column, bool mean);
/// The corners cell: "5", or "2 of 5 †" when they do not match (a mean row: "9/11 †").
std::string markdown_corners(const ErrorRow& r, bool mean);
/// The footnote under a table with a marked row (empty when no row is marked).
std::string markdown_corner_footnote(const std::vector<ErrorRow>& rows, bool mean);

/// A JSON array of ranked rows: {"rank", "algorithm", "displacement_m", ...}; a non-finite number
/// is null.
nlohmann::json json_rows(const std::vector<ErrorRow>& rows, bool mean);

}  // namespace reckon::gateway

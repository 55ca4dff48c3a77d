#include "gateway/analysis/error_table.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>

namespace reckon::gateway {
namespace {

bool finite_row(const ErrorRow& r) {
    return std::isfinite(r.displacement_m) && std::isfinite(r.displacement_pct) && std::isfinite(r.turn_m) &&
           std::isfinite(r.turn_pct) && std::isfinite(r.final_m) && std::isfinite(r.final_pct);
}

/// NaN when either is NaN (std::max would drop it), else the larger.
double max_keeping_nan(double a, double b) {
    return std::isnan(a) || std::isnan(b) ? std::numeric_limits<double>::quiet_NaN() : std::max(a, b);
}

/// How many of the row's experiments missed the course's corners (one experiment: 0 or 1).
std::size_t mismatched_experiments(const ErrorRow& r) {
    return std::max<std::size_t>(r.corner_mismatches, r.corners_match ? 0 : 1);
}

/// A row that can be ranked on its own measures: finite, its corners the course's (a mean row:
/// in at least one of its experiments).
bool comparable(const ErrorRow& r) {
    return finite_row(r) && mismatched_experiments(r) < std::max<std::size_t>(r.experiments, 1);
}

/// What a comparable row is ranked by for measure `m` (displacement % or turn %): the measure
/// itself, or for a mean row with mismatched experiments the mean with those counting what they
/// got wrong (ranked_displacement_pct, ranked_turn_pct; a row built without them: the larger of
/// the measure and the final %).
double ranking_measure(const ErrorRow& r, double ErrorRow::*m) {
    if (mismatched_experiments(r) == 0) return r.*m;
    const double ranked = m == &ErrorRow::displacement_pct ? r.ranked_displacement_pct
                          : m == &ErrorRow::turn_pct       ? r.ranked_turn_pct
                                                           : ErrorRow::kNone;
    return std::isnan(ranked) ? max_keeping_nan(r.*m, r.final_pct) : ranked;
}

/// Orders comparable rows first by (a, b, name), then the others by (final %, leg %, name): a
/// track that missed corners is ranked by what it got wrong, not by the few corners it found.
/// NaN compares as +infinity so the order stays strict.
bool before(const ErrorRow& x, const ErrorRow& y, double ErrorRow::*a, double ErrorRow::*b) {
    const bool cx = comparable(x), cy = comparable(y);
    if (cx != cy) return cx;
    auto key = [](double v) { return std::isnan(v) ? std::numeric_limits<double>::infinity() : v; };
    double xa = 0.0, ya = 0.0, xb = 0.0, yb = 0.0;
    if (cx) {
        xa = ranking_measure(x, a), ya = ranking_measure(y, a), xb = ranking_measure(x, b), yb = ranking_measure(y, b);
    } else {
        xa = x.final_pct, ya = y.final_pct, xb = x.leg_error_pct, yb = y.leg_error_pct;
    }
    if (key(xa) != key(ya)) return key(xa) < key(ya);
    if (key(xb) != key(yb)) return key(xb) < key(yb);
    return x.algorithm < y.algorithm;
}

/// Running mean of the finite values given (NaN when none was).
struct FiniteMean {
    double sum = 0.0;
    std::size_t n = 0;
    void add(double v) {
        if (std::isfinite(v)) sum += v, ++n;
    }
    double value() const { return n ? sum / static_cast<double>(n) : std::numeric_limits<double>::quiet_NaN(); }
};

std::string fixed(double v, int decimals) {
    if (!std::isfinite(v)) return "n/a";
    char b[48];
    std::snprintf(b, sizeof b, "%.*f", decimals, v);
    return b;
}

std::string shortest(double v) {
    if (std::isnan(v)) return "nan";
    if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
    char b[48];
    std::snprintf(b, sizeof b, "%.6g", v);
    return b;
}

nlohmann::json number_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

}  // namespace

ErrorRow error_row(const std::string& algorithm, const TrackError& e, double length_m) {
    const double pct = length_m > 0.0 ? 100.0 / length_m : std::numeric_limits<double>::quiet_NaN();
    ErrorRow r;
    r.algorithm = algorithm;
    r.displacement_m = e.displacement_m;
    r.displacement_pct = e.displacement_m * pct;
    r.turn_m = e.turn_m;
    r.turn_pct = e.turn_m * pct;
    r.final_m = e.final_m;
    r.final_pct = e.final_m * pct;
    r.corners = e.corners.size();
    r.experiments = 1;
    r.worst_displacement_pct = r.displacement_pct;
    r.worst_final_pct = r.final_pct;
    return r;
}

ErrorRow error_row(const ExperimentResult& x) {
    ErrorRow r = error_row(x.algorithm, x.error, x.length_m);
    r.true_corners = x.true_corners;
    r.corners_match = x.corners_match();
    r.legs_matched = x.legs.matched;
    r.stops = x.legs.stops.size();
    r.legs_true_m = x.legs.true_m;
    r.legs_estimated_m = x.legs.estimated_m;
    if (x.legs.matched) {
        r.leg_error_pct = x.legs.mean_pct;
        r.worst_leg_error_pct = x.legs.worst_pct;
        r.signed_leg_error_pct = x.legs.signed_mean_pct;
    }
    return r;
}

const ErrorRow* best_row(const std::vector<ErrorRow>& rows) {
    for (const ErrorRow& r : rows) {
        if (comparable(r)) return &r;
    }
    return nullptr;
}

void rank_by_displacement(std::vector<ErrorRow>& rows) {
    std::sort(rows.begin(), rows.end(), [](const ErrorRow& x, const ErrorRow& y) {
        return before(x, y, &ErrorRow::displacement_pct, &ErrorRow::turn_pct);
    });
}

void rank_by_turn(std::vector<ErrorRow>& rows) {
    std::sort(rows.begin(), rows.end(), [](const ErrorRow& x, const ErrorRow& y) {
        return before(x, y, &ErrorRow::turn_pct, &ErrorRow::displacement_pct);
    });
}

std::vector<ErrorRow> mean_rows(const std::vector<std::vector<ErrorRow>>& per_experiment) {
    std::vector<ErrorRow> means;
    std::map<std::string, std::size_t> index;
    std::vector<FiniteMean> leg, signed_leg, truth_m, truth_pct;
    // Per algorithm, the sums of what each experiment is ranked by (ranked_displacement_pct,
    // ranked_turn_pct): its own measure, or what it got wrong if its corners did not match.
    std::vector<double> ranked_displacement, ranked_turn;
    for (const auto& rows : per_experiment) {
        for (const ErrorRow& r : rows) {
            auto [it, fresh] = index.try_emplace(r.algorithm, means.size());
            if (fresh) {
                ErrorRow m;
                m.algorithm = r.algorithm;
                m.experiments = 0;
                m.worst_displacement_pct = -std::numeric_limits<double>::infinity();
                m.worst_final_pct = -std::numeric_limits<double>::infinity();
                m.worst_leg_error_pct = -std::numeric_limits<double>::infinity();
                means.push_back(m);
                leg.emplace_back();
                signed_leg.emplace_back();
                truth_m.emplace_back();
                truth_pct.emplace_back();
                ranked_displacement.push_back(0.0);
                ranked_turn.push_back(0.0);
            }
            const std::size_t k = it->second;
            ErrorRow& m = means[k];
            m.worst_final_pct = max_keeping_nan(m.worst_final_pct, r.final_pct);
            if (r.legs_matched) {
                leg[k].add(r.leg_error_pct);
                signed_leg[k].add(r.signed_leg_error_pct);
                m.worst_leg_error_pct = max_keeping_nan(m.worst_leg_error_pct, r.worst_leg_error_pct);
            } else {
                ++m.legs_unmatched;
            }
            if (!r.corners_match) ++m.corner_mismatches;
            ranked_displacement[k] += r.corners_match ? r.displacement_pct : max_keeping_nan(r.displacement_pct, r.final_pct);
            ranked_turn[k] += r.corners_match ? r.turn_pct : max_keeping_nan(r.turn_pct, r.final_pct);
            if (r.has_truth_final) {
                m.has_truth_final = true;
                truth_m[k].add(r.truth_final_m);
                truth_pct[k].add(r.truth_final_pct);
            }
            m.displacement_m += r.displacement_m;
            m.displacement_pct += r.displacement_pct;
            m.turn_m += r.turn_m;
            m.turn_pct += r.turn_pct;
            m.final_m += r.final_m;
            m.final_pct += r.final_pct;
            // NaN is the worst of all (std::max would drop it).
            if (std::isnan(r.displacement_pct) || std::isnan(m.worst_displacement_pct)) {
                m.worst_displacement_pct = std::numeric_limits<double>::quiet_NaN();
            } else {
                m.worst_displacement_pct = std::max(m.worst_displacement_pct, r.displacement_pct);
            }
            ++m.experiments;
        }
    }
    for (ErrorRow& m : means) {
        const double n = static_cast<double>(m.experiments);
        m.displacement_m /= n;
        m.displacement_pct /= n;
        m.turn_m /= n;
        m.turn_pct /= n;
        m.final_m /= n;
        m.final_pct /= n;
        m.corners = 0;
    }
    for (std::size_t k = 0; k < means.size(); ++k) {
        ErrorRow& m = means[k];
        m.legs_matched = m.legs_unmatched == 0;
        m.corners_match = m.corner_mismatches == 0;
        m.leg_error_pct = leg[k].value();
        m.signed_leg_error_pct = signed_leg[k].value();
        if (m.legs_unmatched == m.experiments) m.worst_leg_error_pct = ErrorRow::kNone;
        m.truth_final_m = truth_m[k].value();
        m.truth_final_pct = truth_pct[k].value();
        m.ranked_displacement_pct = ranked_displacement[k] / static_cast<double>(m.experiments);
        m.ranked_turn_pct = ranked_turn[k] / static_cast<double>(m.experiments);
    }
    return means;
}

ErrorRow average_row(const std::vector<ErrorRow>& rows) {
    ErrorRow a;
    a.algorithm = "average";
    if (rows.empty()) return a;
    double corners = 0.0;
    a.worst_displacement_pct = -std::numeric_limits<double>::infinity();
    a.worst_final_pct = -std::numeric_limits<double>::infinity();
    a.worst_leg_error_pct = -std::numeric_limits<double>::infinity();
    FiniteMean leg, signed_leg, truth_m, truth_pct;
    bool any_leg = false;
    a.legs_matched = a.corners_match = true;
    for (const ErrorRow& r : rows) {
        a.worst_final_pct = max_keeping_nan(a.worst_final_pct, r.worst_final_pct);
        if (!std::isnan(r.leg_error_pct)) {
            any_leg = true;
            leg.add(r.leg_error_pct);
            signed_leg.add(r.signed_leg_error_pct);
            a.worst_leg_error_pct = max_keeping_nan(a.worst_leg_error_pct, r.worst_leg_error_pct);
        }
        a.legs_matched = a.legs_matched && r.legs_matched;
        a.corners_match = a.corners_match && r.corners_match;
        a.legs_unmatched += r.legs_unmatched + (r.experiments == 1 && !r.legs_matched ? 1 : 0);
        a.corner_mismatches += r.corner_mismatches + (r.experiments == 1 && !r.corners_match ? 1 : 0);
        if (r.has_truth_final) {
            a.has_truth_final = true;
            truth_m.add(r.truth_final_m);
            truth_pct.add(r.truth_final_pct);
        }
        a.displacement_m += r.displacement_m;
        a.displacement_pct += r.displacement_pct;
        a.turn_m += r.turn_m;
        a.turn_pct += r.turn_pct;
        a.final_m += r.final_m;
        a.final_pct += r.final_pct;
        a.worst_displacement_pct = std::isnan(r.worst_displacement_pct) || std::isnan(a.worst_displacement_pct)
                                       ? std::numeric_limits<double>::quiet_NaN()
                                       : std::max(a.worst_displacement_pct, r.worst_displacement_pct);
        corners += static_cast<double>(r.corners);
    }
    const double n = static_cast<double>(rows.size());
    a.displacement_m /= n;
    a.displacement_pct /= n;
    a.turn_m /= n;
    a.turn_pct /= n;
    a.final_m /= n;
    a.final_pct /= n;
    a.corners = static_cast<std::size_t>(std::lround(corners / n));
    a.experiments = rows.front().experiments;
    a.leg_error_pct = leg.value();
    a.signed_leg_error_pct = signed_leg.value();
    if (!any_leg) a.worst_leg_error_pct = ErrorRow::kNone;
    a.truth_final_m = truth_m.value();
    a.truth_final_pct = truth_pct.value();
    return a;
}

std::string markdown_leg(const ErrorRow& r, double ErrorRow::*column, bool mean) {
    const double v = r.*column;
    if (!mean) {
        if (!r.legs_matched) {
            // Said once, in the mean column; the others show there is no number.
            if (column != &ErrorRow::leg_error_pct) return "\u2013";
            return "unmatched (" + std::to_string(r.stops) + " stops, " + std::to_string(r.legs_true_m.size() + 1) + " needed)";
        }
        return fixed(v, 2);
    }
    if (r.legs_unmatched >= r.experiments && std::isnan(v)) return "unmatched";
    if (r.legs_unmatched == 0) return fixed(v, 2);
    return fixed(v, 2) + " (" + std::to_string(r.legs_unmatched) + " unmatched)";
}

std::string markdown_corners(const ErrorRow& r, bool mean) {
    if (mean) {
        const std::string matched = std::to_string(r.experiments - r.corner_mismatches) + "/" + std::to_string(r.experiments);
        return r.corners_match ? matched : matched + " \u2020";
    }
    if (r.corners_match) return std::to_string(r.corners);
    return std::to_string(r.corners) + " of " + std::to_string(r.true_corners) + " \u2020";
}

std::string markdown_corner_footnote(const std::vector<ErrorRow>& rows, bool mean) {
    const bool marked = std::any_of(rows.begin(), rows.end(), [](const ErrorRow& r) { return !r.corners_match; });
    if (!marked) return {};
    if (mean) {
        return "\n\u2020 the RDP corners of the track did not match the course's in some experiments "
               "(matched/experiments): the turn error then scores only the corners found, so each such experiment "
               "counts what it got wrong (its final error, when larger) in place of its displacement or turn error "
               "in the row's rank; a row that matched in no experiment is ranked after every other row, by final "
               "error, then leg error, and is never the best.\n";
    }
    return "\n\u2020 the RDP corners of the track do not match the course's (found of true): the turn error then "
           "scores only the corners found, so the row is ranked after every row that matches, by what it got wrong "
           "(final error, then leg error), and is never the best.\n";
}

namespace {

void write_best(std::ostream& out, const std::vector<ErrorRow>& rows) {
    if (rows.size() < 2) return;
    const ErrorRow* best = best_row(rows);
    if (best && mismatched_experiments(*best) > 0) {
        out << "\nBest: " << best->algorithm << " (corners missed in " << mismatched_experiments(*best) << " of "
            << best->experiments << " experiments).\n";
    } else if (best) {
        out << "\nBest: " << best->algorithm << ".\n";
    } else {
        out << "\nBest: none (no row matches the course's corners with finite errors).\n";
    }
}

}  // namespace

void write_markdown_table(std::ostream& out, const std::vector<ErrorRow>& rows, TableKind kind) {
    switch (kind) {
        case TableKind::experiment:
            out << "| rank | algorithm | displacement [m] | displacement [%] | turn [m] | turn [%] | final [m] | final [%] | corners | leg [%] | worst leg [%] | signed leg [%] |\n"
                << "|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
            break;
        case TableKind::overall:
            out << "| rank | algorithm | displacement [m] | displacement [%] | turn [m] | turn [%] | final [m] | final [%] | worst displacement [%] | leg [%] | worst leg [%] | worst final [%] | corners matched |\n"
                << "|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
            break;
        case TableKind::by_turn:
            out << "| rank | algorithm | turn [m] | turn [%] | displacement [m] | displacement [%] | corners matched |\n"
                << "|---:|---|---:|---:|---:|---:|---:|\n";
            break;
    }
    const bool mean = kind != TableKind::experiment;
    auto line = [&](const std::string& rank, const ErrorRow& r, bool average) {
        out << "| " << rank << " | " << r.algorithm << " | ";
        switch (kind) {
            case TableKind::experiment:
                out << fixed(r.displacement_m, 3) << " | " << fixed(r.displacement_pct, 2) << " | " << fixed(r.turn_m, 3) << " | "
                    << fixed(r.turn_pct, 2) << " | " << fixed(r.final_m, 3) << " | " << fixed(r.final_pct, 2) << " | "
                    << (average ? std::to_string(r.corners) : markdown_corners(r, false)) << " | ";
                if (average) {
                    out << fixed(r.leg_error_pct, 2) << " | " << fixed(r.worst_leg_error_pct, 2) << " | "
                        << fixed(r.signed_leg_error_pct, 2) << " |\n";
                } else {
                    out << markdown_leg(r, &ErrorRow::leg_error_pct, false) << " | "
                        << markdown_leg(r, &ErrorRow::worst_leg_error_pct, false) << " | "
                        << markdown_leg(r, &ErrorRow::signed_leg_error_pct, false) << " |\n";
                }
                break;
            case TableKind::overall:
                out << fixed(r.displacement_m, 3) << " | " << fixed(r.displacement_pct, 2) << " | " << fixed(r.turn_m, 3) << " | "
                    << fixed(r.turn_pct, 2) << " | " << fixed(r.final_m, 3) << " | " << fixed(r.final_pct, 2) << " | "
                    << fixed(r.worst_displacement_pct, 2) << " | "
                    << (average ? fixed(r.leg_error_pct, 2) : markdown_leg(r, &ErrorRow::leg_error_pct, true)) << " | "
                    << fixed(r.worst_leg_error_pct, 2) << " | " << fixed(r.worst_final_pct, 2) << " | "
                    << (average ? std::string() : markdown_corners(r, true)) << " |\n";
                break;
            case TableKind::by_turn:
                out << fixed(r.turn_m, 3) << " | " << fixed(r.turn_pct, 2) << " | " << fixed(r.displacement_m, 3) << " | "
                    << fixed(r.displacement_pct, 2) << " | " << (average ? std::string() : markdown_corners(r, true)) << " |\n";
                break;
        }
    };
    for (std::size_t i = 0; i < rows.size(); ++i) line(std::to_string(i + 1), rows[i], false);
    if (rows.size() > 1) line("", average_row(rows), true);
    out << markdown_corner_footnote(rows, mean);
    write_best(out, rows);
}

void write_markdown_by_experiment(std::ostream& out, const std::vector<std::string>& experiments,
                                  const std::vector<double>& lengths_m, const std::vector<ErrorRow>& rows) {
    out << "| experiment | length [m] | displacement [m] | displacement [%] | turn [m] | turn [%] | final [m] | final [%] | corners | leg [%] | worst leg [%] | signed leg [%] |\n"
        << "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
    auto line = [&](const std::string& name, const std::string& length, const ErrorRow& r, bool average) {
        out << "| " << name << " | " << length << " | " << fixed(r.displacement_m, 3) << " | " << fixed(r.displacement_pct, 2)
            << " | " << fixed(r.turn_m, 3) << " | " << fixed(r.turn_pct, 2) << " | " << fixed(r.final_m, 3) << " | "
            << fixed(r.final_pct, 2) << " | " << (average ? std::to_string(r.corners) : markdown_corners(r, false)) << " | ";
        if (average) {
            const std::string unmatched = r.legs_unmatched ? " (" + std::to_string(r.legs_unmatched) + " unmatched)" : "";
            out << fixed(r.leg_error_pct, 2) << unmatched << " | " << fixed(r.worst_leg_error_pct, 2) << " | "
                << fixed(r.signed_leg_error_pct, 2) << " |\n";
        } else {
            out << markdown_leg(r, &ErrorRow::leg_error_pct, false) << " | " << markdown_leg(r, &ErrorRow::worst_leg_error_pct, false)
                << " | " << markdown_leg(r, &ErrorRow::signed_leg_error_pct, false) << " |\n";
        }
    };
    double length = 0.0;
    for (std::size_t i = 0; i < rows.size() && i < experiments.size() && i < lengths_m.size(); ++i) {
        line(experiments[i], fixed(lengths_m[i], 1), rows[i], false);
        length += lengths_m[i];
    }
    if (rows.size() > 1) line("mean", fixed(length / static_cast<double>(rows.size()), 1), average_row(rows), true);
    out << markdown_corner_footnote(rows, false);
}

std::string csv_number(double v, bool empty_nan) { return empty_nan && std::isnan(v) ? std::string() : shortest(v); }

std::string csv_cells(const std::string& nav, const std::string& experiment, std::size_t rank, double length_m,
                      const ErrorRow& r, bool mean) {
    // Unmatched legs have no number: an empty cell, never 0 (a matched but diverged one is nan).
    auto leg = [&](double v) { return r.legs_matched || (mean && !std::isnan(v)) ? shortest(v) : std::string(); };
    std::string line = nav + ',' + experiment + ',' + std::to_string(rank) + ',' + r.algorithm + ',' +
                       (mean ? "" : shortest(length_m)) + ',' + shortest(r.displacement_m) + ',' + shortest(r.displacement_pct) +
                       ',' + shortest(r.turn_m) + ',' + shortest(r.turn_pct) + ',' + shortest(r.final_m) + ',' +
                       shortest(r.final_pct) + ',' + (mean ? "" : std::to_string(r.corners));
    line += ',' + leg(r.leg_error_pct) + ',' + leg(r.worst_leg_error_pct) + ',' + (r.corners_match ? "true" : "false") + ',' +
            leg(r.signed_leg_error_pct) + ',' + (r.legs_matched ? "true" : "false") + ',' +
            (mean ? "" : std::to_string(r.true_corners)) + ',' + (mean ? "" : std::to_string(r.stops));
    return line;
}

void write_csv_rows(std::ostream& out, const std::string& nav, const std::string& experiment, double length_m,
                    const std::vector<ErrorRow>& rows, bool mean) {
    for (std::size_t i = 0; i < rows.size(); ++i) out << csv_cells(nav, experiment, i + 1, length_m, rows[i], mean) << '\n';
}

nlohmann::json json_rows(const std::vector<ErrorRow>& rows, bool mean) {
    nlohmann::json a = nlohmann::json::array();
    for (std::size_t i = 0; i < rows.size(); ++i) {
        const ErrorRow& r = rows[i];
        nlohmann::json j = {{"rank", i + 1},
                            {"algorithm", r.algorithm},
                            {"displacement_m", number_or_null(r.displacement_m)},
                            {"displacement_pct", number_or_null(r.displacement_pct)},
                            {"turn_m", number_or_null(r.turn_m)},
                            {"turn_pct", number_or_null(r.turn_pct)},
                            {"final_m", number_or_null(r.final_m)},
                            {"final_pct", number_or_null(r.final_pct)},
                            {"leg_error_pct", number_or_null(r.leg_error_pct)},
                            {"worst_leg_error_pct", number_or_null(r.worst_leg_error_pct)},
                            {"signed_leg_error_pct", number_or_null(r.signed_leg_error_pct)},
                            {"legs_matched", r.legs_matched},
                            {"corners_match", r.corners_match}};
        if (mean) {
            j["experiments"] = r.experiments;
            j["worst_displacement_pct"] = number_or_null(r.worst_displacement_pct);
            j["worst_final_pct"] = number_or_null(r.worst_final_pct);
            j["legs_unmatched"] = r.legs_unmatched;
            j["corner_mismatches"] = r.corner_mismatches;
            j["ranked_displacement_pct"] = number_or_null(ranking_measure(r, &ErrorRow::displacement_pct));
            j["ranked_turn_pct"] = number_or_null(ranking_measure(r, &ErrorRow::turn_pct));
        } else {
            j["corners"] = r.corners;
            j["true_corners"] = r.true_corners;
            j["stops"] = r.stops;
            nlohmann::json legs = {{"true_m", nlohmann::json::array()}, {"estimated_m", nlohmann::json::array()}};
            for (const double l : r.legs_true_m) legs["true_m"].push_back(number_or_null(l));
            for (const double l : r.legs_estimated_m) legs["estimated_m"].push_back(number_or_null(l));
            j["legs"] = std::move(legs);
        }
        if (r.has_truth_final) {
            j["truth_final_m"] = number_or_null(r.truth_final_m);
            j["truth_final_pct"] = number_or_null(r.truth_final_pct);
        }
        a.push_back(std::move(j));
    }
    return a;
}

}  // namespace reckon::gateway

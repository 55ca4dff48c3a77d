// `reckon-gateway analyze` run in-process through its CLI11 definition, on a square-4 recording
// simulated here (common/sim), and on broken inputs for every error path.
#include "gateway/commands/analyze_command.hpp"
#include "gateway/commands/navigate_command.hpp"

#include "common/eval/experiment_study.hpp"
#include "common/fusion/estimator_registry.hpp"
#include "common/sim/experiments.hpp"
#include "common/sim/simulated_imu.hpp"
#include "gateway/analysis/error_table.hpp"
#include "gateway/analysis/text_file.hpp"
#include "gateway/analysis/track_plot.hpp"
#include "gateway/analysis/truth_shape.hpp"
#include "test_db.hpp"

#include <nlohmann/json.hpp>

#include "command_runner.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <sstream>

namespace reckon::gateway {
namespace analyze_command_test {  // not anonymous: a unity build merges its binary's anonymous namespaces

using testing::Outcome;

Outcome analyze(std::vector<std::string> args) { return testing::run_command<AnalyzeCommand>("analyze", std::move(args)); }

/// One pass of `experiment` from a calibrated simulated unit, as `simulate` or the node writes
/// it: the node's raw log has its own clock (`t0_s`), six decimals of time and empty magnetometer
/// cells between readings.
std::string simulated_csv(const std::string& experiment, double t0_s = 0.0, bool node_log = false) {
    const auto e = sim::make_experiment(experiment);
    sim::SimulatedImu imu(e->trajectory, sim::ImuErrorModel{}, 20.0, 7);
    std::ostringstream s;
    s.precision(9);
    s << "t,gx,gy,gz,ax,ay,az,mx,my,mz\n";
    const auto n = static_cast<int>(std::floor(e->trajectory->duration_s() * 20.0)) + 1;
    for (int k = 0; k < n; ++k) {
        const ImuSample x = imu.next();
        char t[32];
        std::snprintf(t, sizeof t, node_log ? "%.6f" : "%.9g", t0_s + x.t_s);
        s << t << "," << x.gyro_rads.x() << "," << x.gyro_rads.y() << "," << x.gyro_rads.z() << "," << x.acc_mps2.x() << ","
          << x.acc_mps2.y() << "," << x.acc_mps2.z() << ",";
        if (x.mag_uT && !(node_log && k % 2 == 1)) s << x.mag_uT->x() << "," << x.mag_uT->y() << "," << x.mag_uT->z() << "\n";
        else s << ",,\n";
    }
    return s.str();
}

const std::string& square4_csv() {
    static const std::string text = simulated_csv("square-4");
    return text;
}

std::vector<std::string> split(const std::string& line, char sep) {
    std::vector<std::string> cells;
    std::string cell;
    std::istringstream in(line);
    while (std::getline(in, cell, sep)) cells.push_back(cell);
    if (!line.empty() && line.back() == sep) cells.emplace_back();
    return cells;
}

std::vector<std::string> lines_of(const std::string& text) {
    std::vector<std::string> lines;
    std::istringstream in(text);
    for (std::string l; std::getline(in, l);) lines.push_back(l);
    return lines;
}

double number(const std::string& cell) {
    std::size_t used = 0;
    const double v = std::stod(cell, &used);
    EXPECT_EQ(used, cell.size()) << cell;
    return v;
}

std::set<std::string> all_estimators() {
    std::set<std::string> names;
    for (const auto& info : estimator_registry()) names.emplace(info.name);
    return names;
}

/// Checks that `svg` is well-formed XML as far as a plot needs: every element closed in order,
/// attributes quoted, only the five predefined entities, one root <svg>.
::testing::AssertionResult well_formed_svg(const std::string& svg) {
    std::vector<std::string> stack;
    std::size_t i = 0, roots = 0;
    if (svg.rfind("<?xml", 0) == 0) i = svg.find("?>") + 2;
    while (i < svg.size()) {
        if (svg[i] != '<') {
            if (svg[i] == '&') {
                const auto end = svg.find(';', i);
                const std::string ent = svg.substr(i, end - i + 1);
                if (ent != "&amp;" && ent != "&lt;" && ent != "&gt;" && ent != "&quot;" && ent != "&apos;") {
                    return ::testing::AssertionFailure() << "bad entity at " << i;
                }
            }
            if (stack.empty() && !std::isspace(static_cast<unsigned char>(svg[i]))) {
                return ::testing::AssertionFailure() << "text outside the root at " << i;
            }
            ++i;
            continue;
        }
        const auto end = svg.find('>', i);
        if (end == std::string::npos) return ::testing::AssertionFailure() << "unclosed tag at " << i;
        std::string tag = svg.substr(i + 1, end - i - 1);
        i = end + 1;
        if (!tag.empty() && tag[0] == '/') {
            if (stack.empty() || stack.back() != tag.substr(1)) return ::testing::AssertionFailure() << "mismatched </" << tag << ">";
            stack.pop_back();
            continue;
        }
        const bool self_closing = !tag.empty() && tag.back() == '/';
        if (self_closing) tag.pop_back();
        const std::string name = tag.substr(0, tag.find_first_of(" \n\t"));
        if (name.empty()) return ::testing::AssertionFailure() << "empty tag";
        if (std::count(tag.begin(), tag.end(), '"') % 2 != 0) return ::testing::AssertionFailure() << "unbalanced quotes in <" << name;
        if (tag.find("nan") != std::string::npos || tag.find("inf") != std::string::npos) {
            return ::testing::AssertionFailure() << "non-finite number in <" << name;
        }
        if (stack.empty()) {
            if (name != "svg" || ++roots > 1) return ::testing::AssertionFailure() << "root is <" << name << ">";
        }
        if (!self_closing) stack.push_back(name);
    }
    if (!stack.empty()) return ::testing::AssertionFailure() << "<" << stack.back() << "> never closed";
    if (roots != 1) return ::testing::AssertionFailure() << "no <svg> root";
    return ::testing::AssertionSuccess();
}

class AnalyzeCommandTest : public ::testing::Test {
protected:
    std::string write(const std::string& name, const std::string& text) {
        const auto p = dir.path() / name;
        std::ofstream(p) << text;
        return p.string();
    }
    testing::TempDir dir;
};

// The end-to-end test of issue 4: every estimator is run, scored and ranked.
TEST_F(AnalyzeCommandTest, Square4RanksEveryEstimatorInEveryFormat) {
    const std::string in = write("square-4.csv", square4_csv());
    const std::string plots = (dir.path() / "plots").string();

    const Outcome md = analyze({"--input", in, "--shape", "square-4", "--plots", plots});
    ASSERT_EQ(md.status, 0) << md.err;
    EXPECT_EQ(md.err, "");
    std::vector<double> md_pct;
    std::set<std::string> md_names;
    bool average = false;
    for (const std::string& l : lines_of(md.out)) {
        const auto cells = split(l, '|');
        if (cells.size() < 10 || l.rfind("| rank", 0) == 0 || l.rfind("|---", 0) == 0) continue;
        // "| rank | algorithm | disp m | disp % | turn m | turn % | final m | final % | corners |"
        if (cells[1] == "  " && cells[2] == " average ") {
            average = true;
            continue;
        }
        EXPECT_EQ(number(cells[1].substr(1, cells[1].size() - 2)), static_cast<double>(md_pct.size() + 1));
        md_names.insert(cells[2].substr(1, cells[2].size() - 2));
        for (int c = 3; c <= 8; ++c) {
            const double v = number(cells[c].substr(1, cells[c].size() - 2));
            EXPECT_TRUE(std::isfinite(v) && v >= 0.0) << l;
        }
        md_pct.push_back(number(cells[4].substr(1, cells[4].size() - 2)));
    }
    EXPECT_EQ(md_names, all_estimators());
    EXPECT_EQ(md_pct.size(), 16u);
    EXPECT_TRUE(std::is_sorted(md_pct.begin(), md_pct.end()));
    EXPECT_TRUE(average);

    // CSV: one row per estimator, the same ranking, percentages consistent with metres.
    const Outcome csv = analyze({"--input", in, "--shape", "square-4", "--format", "csv"});
    ASSERT_EQ(csv.status, 0) << csv.err;
    const auto rows = lines_of(csv.out);
    ASSERT_EQ(rows.size(), 17u);
    EXPECT_EQ(rows[0], kCsvHeader);
    std::vector<double> csv_pct;
    std::set<std::string> csv_names;
    for (std::size_t i = 1; i < rows.size(); ++i) {
        const auto cells = split(rows[i], ',');
        ASSERT_EQ(cells.size(), 19u) << rows[i];
        EXPECT_EQ(cells[0], "strapdown");
        EXPECT_EQ(cells[1], "square-4");
        EXPECT_EQ(number(cells[2]), static_cast<double>(i));
        csv_names.insert(cells[3]);
        EXPECT_EQ(number(cells[4]), 16.0);
        for (int c = 5; c <= 11; ++c) EXPECT_TRUE(std::isfinite(number(cells[c]))) << rows[i];
        EXPECT_NEAR(number(cells[6]), number(cells[5]) / 16.0 * 100.0, 1e-4 * (1.0 + number(cells[6])));
        EXPECT_GE(number(cells[11]), 2.0);  // RDP keeps at least both ends
        // The leg and corner columns: a number only where the legs matched, never a 0 for "none".
        EXPECT_TRUE(cells[14] == "true" || cells[14] == "false") << rows[i];
        EXPECT_EQ(cells[14] == "true", cells[11] == cells[17]) << rows[i];  // corners_match: found == true corners
        EXPECT_EQ(number(cells[17]), 5.0);
        ASSERT_TRUE(cells[16] == "true" || cells[16] == "false") << rows[i];
        if (cells[16] == "true") {
            EXPECT_EQ(number(cells[18]), 5.0);  // four legs, five stops
            EXPECT_GE(number(cells[12]), 0.0);
            EXPECT_GE(number(cells[13]), number(cells[12]));
            EXPECT_LE(std::abs(number(cells[15])), number(cells[12]) + 1e-9);
        } else {
            EXPECT_EQ(cells[12], "");
            EXPECT_EQ(cells[13], "");
            EXPECT_EQ(cells[15], "");
        }
        csv_pct.push_back(number(cells[6]));
    }
    EXPECT_EQ(csv_names, all_estimators());
    EXPECT_TRUE(std::is_sorted(csv_pct.begin(), csv_pct.end()));
    for (std::size_t i = 0; i < md_pct.size(); ++i) EXPECT_NEAR(md_pct[i], csv_pct[i], 0.006);

    // JSON: the same rows.
    const Outcome json = analyze({"--input", in, "--shape", "square-4", "--format", "json"});
    ASSERT_EQ(json.status, 0) << json.err;
    const auto j = nlohmann::json::parse(json.out);
    EXPECT_EQ(j.at("shape"), "square-4");
    EXPECT_EQ(j.at("nav"), "strapdown");
    EXPECT_EQ(j.at("length_m"), 16.0);
    ASSERT_EQ(j.at("results").size(), 16u);
    for (std::size_t i = 0; i < 16; ++i) {
        const auto& r = j.at("results")[i];
        EXPECT_EQ(r.at("rank"), i + 1);
        EXPECT_NEAR(r.at("displacement_pct").get<double>(), csv_pct[i], 1e-4 * (1.0 + csv_pct[i]));
        EXPECT_TRUE(r.at("turn_m").is_number());
    }
    EXPECT_TRUE(j.at("average").at("displacement_pct").is_number());

    // Plots: one well-formed SVG per estimator, with the track, the truth and the corners.
    for (const std::string& name : all_estimators()) {
        const auto svg_path = std::filesystem::path(plots) / ("square-4-strapdown-" + name + ".svg");
        ASSERT_TRUE(std::filesystem::exists(svg_path)) << svg_path;
        const std::string svg = read_text_file(svg_path);
        EXPECT_TRUE(well_formed_svg(svg)) << svg_path;
        EXPECT_NE(svg.find("<title>" + name + ", square-4, strapdown pipeline</title>"), std::string::npos);
        EXPECT_GE(std::count(svg.begin(), svg.end(), '\n'), 20);
        EXPECT_NE(svg.find("<polyline"), std::string::npos);
        EXPECT_NE(svg.find("RDP corners"), std::string::npos);
        EXPECT_LT(svg.size(), 200000u);
    }
    EXPECT_EQ(std::distance(std::filesystem::directory_iterator(plots), std::filesystem::directory_iterator{}), 16);
}

TEST_F(AnalyzeCommandTest, TruthShapeFileScoresLikeTheNamedShape) {
    const std::string in = write("run.csv", square4_csv());
    const std::string shape = write("square.json", "{\"vertices\": [[0, 0], [4, 0], [4, 4], [0, 4], [0, 0]], \"length_m\": 16}");
    const Outcome named = analyze({"--input", in, "--shape", "square-4", "--algorithms", "madgwick,reckon", "--format", "csv"});
    const Outcome file = analyze({"--input", in, "--truth-shape", shape, "--algorithms", "madgwick,reckon", "--format", "csv"});
    ASSERT_EQ(named.status, 0) << named.err;
    ASSERT_EQ(file.status, 0) << file.err;
    const auto a = lines_of(named.out), b = lines_of(file.out);
    ASSERT_EQ(a.size(), 3u);
    ASSERT_EQ(b.size(), 3u);
    for (std::size_t i = 1; i < 3; ++i) {
        auto ca = split(a[i], ','), cb = split(b[i], ',');
        EXPECT_EQ(ca[1], "square-4");
        EXPECT_EQ(cb[1], "square");  // labelled by the file's name
        ca.erase(ca.begin() + 1);
        cb.erase(cb.begin() + 1);
        EXPECT_EQ(ca, cb);
    }
}

TEST_F(AnalyzeCommandTest, LegErrorsComeFromTheShapesLegsInEveryFormat) {
    const std::string in = write("run.csv", square4_csv());
    // The independent simulator's shape: vertices, true corners and legs. Its legs are the
    // edges, so it scores as the named shape does.
    const std::string edges = write("edges.json",
                                    R"({"vertices": [[0, 0], [4, 0], [4, 4], [0, 4], [0, 0]], "length_m": 16,)"
                                    R"( "true_corners": [[0, 0], [4, 0], [4, 4], [0, 4]],)"
                                    R"( "legs": [{"from": [0, 0], "to": [4, 0], "length_m": 4}, {"from": [4, 0], "to": [4, 4], "length_m": 4},)"
                                    R"( {"from": [4, 4], "to": [0, 4], "length_m": 4}, {"from": [0, 4], "to": [0, 0], "length_m": 4}]})");
    // The same path declared as two legs of 8 m: the track's five stops cannot pair with them.
    const std::string two = write("two.json",
                                  R"({"vertices": [[0, 0], [4, 0], [4, 4], [0, 4], [0, 0]], "length_m": 16,)"
                                  R"( "legs": [{"length_m": 8}, {"length_m": 8}]})");
    const Outcome named = analyze({"--input", in, "--shape", "square-4", "--algorithms", "tilt", "--format", "json"});
    const Outcome file = analyze({"--input", in, "--truth-shape", edges, "--algorithms", "tilt", "--format", "json"});
    const Outcome unmatched = analyze({"--input", in, "--truth-shape", two, "--algorithms", "tilt", "--format", "json"});
    ASSERT_EQ(named.status, 0) << named.err;
    ASSERT_EQ(file.status, 0) << file.err;
    ASSERT_EQ(unmatched.status, 0) << unmatched.err;
    const auto a = nlohmann::json::parse(named.out)["results"][0];
    const auto b = nlohmann::json::parse(file.out)["results"][0];
    const auto u = nlohmann::json::parse(unmatched.out)["results"][0];
    ASSERT_TRUE(a.at("legs_matched").get<bool>()) << a;
    EXPECT_EQ(a.at("stops"), 5);
    EXPECT_EQ(a.at("legs").at("true_m"), nlohmann::json({4.0, 4.0, 4.0, 4.0}));
    ASSERT_EQ(a.at("legs").at("estimated_m").size(), 4u);
    // The mean and worst are those of the legs it lists.
    double sum = 0.0, worst = 0.0;
    for (const auto& l : a["legs"]["estimated_m"]) {
        const double pct = std::abs(l.get<double>() - 4.0) / 4.0 * 100.0;
        sum += pct;
        worst = std::max(worst, pct);
    }
    EXPECT_NEAR(a.at("leg_error_pct").get<double>(), sum / 4.0, 1e-9);
    EXPECT_NEAR(a.at("worst_leg_error_pct").get<double>(), worst, 1e-9);
    EXPECT_EQ(a.at("leg_error_pct"), b.at("leg_error_pct"));
    EXPECT_EQ(a.at("worst_leg_error_pct"), b.at("worst_leg_error_pct"));
    EXPECT_FALSE(u.at("legs_matched").get<bool>());
    EXPECT_TRUE(u.at("leg_error_pct").is_null());  // unmatched is no number, never 0
    EXPECT_TRUE(u.at("worst_leg_error_pct").is_null());
    EXPECT_EQ(u.at("final_pct"), a.at("final_pct"));  // the other measures are the path's

    const Outcome csv = analyze({"--input", in, "--truth-shape", two, "--algorithms", "tilt", "--format", "csv"});
    ASSERT_EQ(csv.status, 0) << csv.err;
    const auto cells = split(lines_of(csv.out).at(1), ',');
    ASSERT_EQ(cells.size(), 19u);
    EXPECT_EQ(cells[12], "");
    EXPECT_EQ(cells[16], "false");
    const Outcome md = analyze({"--input", in, "--truth-shape", two, "--algorithms", "tilt"});
    ASSERT_EQ(md.status, 0) << md.err;
    EXPECT_NE(md.out.find("| leg [%] | worst leg [%] | signed leg [%] |"), std::string::npos) << md.out;
    EXPECT_NE(md.out.find("unmatched (5 stops, 3 needed)"), std::string::npos) << md.out;
}

TEST_F(AnalyzeCommandTest, APointCourseHasNoCornersToMissAndNoLegs) {
    const std::string in = write("run.csv", square4_csv());
    const std::string point = write("point.json", R"({"vertices": [[0, 0]], "length_m": 16})");
    const Outcome r = analyze({"--input", in, "--truth-shape", point, "--algorithms", "tilt,madgwick", "--format", "json"});
    ASSERT_EQ(r.status, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    for (const auto& row : j.at("results")) {
        EXPECT_TRUE(row.at("corners_match").get<bool>()) << row;
        EXPECT_FALSE(row.at("legs_matched").get<bool>()) << row;
        EXPECT_TRUE(row.at("leg_error_pct").is_null()) << row;
    }
    // The average is no track: it has no stops or legs of its own.
    EXPECT_FALSE(j.at("average").contains("stops"));
    EXPECT_FALSE(j.at("average").contains("legs"));
}

// The case of issue 14: the thesis pipeline with tilt finds 2 of square-28's 5 corners and
// scores a turn error of 0; it must be marked and ranked after every row whose corners match.
TEST_F(AnalyzeCommandTest, MismatchedCornersAreMarkedAndRankedAfterTheRowsThatMatch) {
    const Outcome csv = analyze({"--all-experiments", "--experiments", "square-28", "--nav", "thesis", "--format", "csv"});
    ASSERT_EQ(csv.status, 0) << csv.err;
    bool seen_mismatch = false, tilt_mismatched = false;
    for (const std::string& line : lines_of(csv.out)) {
        const auto c = split(line, ',');
        if (c.size() != 19u || c[1] != "square-28") continue;
        if (c[14] == "false") seen_mismatch = true;
        if (c[14] == "true") {
            EXPECT_FALSE(seen_mismatch) << "a matching row ranked after a mismatched one: " << line;
        }
        if (c[3] == "tilt") tilt_mismatched = c[14] == "false";
        EXPECT_EQ(c[14] == "true", c[11] == c[17]) << line;
    }
    EXPECT_TRUE(tilt_mismatched) << "the issue's case (thesis + tilt on square-28) no longer misses corners: pick another";

    const Outcome md = analyze({"--all-experiments", "--experiments", "square-28", "--nav", "thesis", "--algorithms", "tilt,roleq",
                                "--per-experiment"});
    ASSERT_EQ(md.status, 0) << md.err;
    EXPECT_NE(md.out.find(" of 5 \u2020 |"), std::string::npos) << md.out;
    EXPECT_NE(md.out.find("\n\u2020 the RDP corners"), std::string::npos) << md.out;
    EXPECT_EQ(md.out.find("Best: tilt"), std::string::npos) << md.out;
}

TEST_F(AnalyzeCommandTest, AcceptsTheNodesRawLogAndBothPipelines) {
    // The node's own clock, microsecond times, and a magnetometer reading every other sample.
    const std::string in = write("node-1-track-3.csv", simulated_csv("line-4", 5234.25, true));
    for (const char* nav : {"strapdown", "thesis"}) {
        const Outcome r = analyze({"--input", in, "--shape", "line-4", "--nav", nav, "--format", "json"});
        ASSERT_EQ(r.status, 0) << r.err;
        const auto j = nlohmann::json::parse(r.out);
        EXPECT_EQ(j.at("nav"), nav);
        EXPECT_NEAR(j.at("rate_hz").get<double>(), 20.0, 1e-3);
        ASSERT_EQ(j.at("results").size(), 16u);
        for (const auto& row : j.at("results")) EXPECT_TRUE(row.at("displacement_m").is_number()) << row;
    }
    // Without the magnetometer the estimators that need it are left out, and say so.
    const Outcome imu = analyze({"--input", in, "--shape", "line-4", "--no-mag", "--vehicle", "free", "--format", "csv"});
    ASSERT_EQ(imu.status, 0) << imu.err;
    EXPECT_NE(imu.err.find("left out"), std::string::npos);
    EXPECT_NE(imu.err.find("davenport"), std::string::npos);
    std::size_t with_imu_variant = 0;
    for (const auto& info : estimator_registry()) with_imu_variant += info.has_imu_variant() ? 1 : 0;
    EXPECT_EQ(lines_of(imu.out).size(), with_imu_variant + 1);
}

TEST_F(AnalyzeCommandTest, BiasFromChoosesTheRestsTheGyroBiasComesFromAsNavigateDoes) {
    // --bias-from reaches the pipeline, with navigate's defaults: rests for the foot, the
    // starting rest for the board (the accuracy of each is pinned in tests/common).
    const std::string in = write("run.csv", square4_csv());
    const auto rows = [&](std::vector<std::string> extra) {
        std::vector<std::string> args = {"--input", in, "--shape", "square-4", "--algorithms", "madgwick,mahony",
                                         "--no-mag", "--format", "csv", "--jobs", "1"};
        args.insert(args.end(), extra.begin(), extra.end());
        const Outcome r = analyze(args);
        EXPECT_EQ(r.status, 0) << r.err;
        return r.out;
    };
    const std::string foot_default = rows({"--vehicle", "foot"});
    EXPECT_EQ(foot_default, rows({"--vehicle", "foot", "--bias-from", "rests"}));
    EXPECT_NE(foot_default, rows({"--vehicle", "foot", "--bias-from", "start"}));
    const std::string board_default = rows({});
    EXPECT_EQ(board_default, rows({"--bias-from", "start"}));
    EXPECT_NE(board_default, rows({"--bias-from", "rests"}));

    // The same path as navigate's: the final error analyze reports for the foot with the rests
    // is the distance of navigate's last point from the square's end.
    const Outcome nav = testing::run_command<NavigateCommand>(
        "navigate", {"--input", in, "--vehicle", "foot", "--no-mag", "--algorithm", "madgwick", "--output", write("t.csv", "")});
    ASSERT_EQ(nav.status, 0) << nav.err;
    std::ifstream track(dir.path() / "t.csv");
    std::string line, last;
    std::getline(track, line);  // header
    while (std::getline(track, line)) last = line;
    const auto cells = split(last, ',');
    ASSERT_GE(cells.size(), 4u);
    const Eigen::Vector2d end = sim::make_experiment("square-4")->vertices_m.back();
    const double nav_final_m = std::sqrt(std::pow(number(cells[1]) - end.x(), 2) + std::pow(number(cells[2]) - end.y(), 2) +
                                         std::pow(number(cells[3]), 2));
    const auto j = nlohmann::json::parse(analyze({"--input", in, "--shape", "square-4", "--algorithms", "madgwick", "--no-mag",
                                                  "--vehicle", "foot", "--format", "json"})
                                             .out);
    EXPECT_NEAR(j.at("results").at(0).at("final_m").get<double>(), nav_final_m, 1e-6);
}

TEST_F(AnalyzeCommandTest, CalibrationIsApplied) {
    const std::string in = write("run.csv", square4_csv());
    // A gyro "bias" of 0.05 rad/s (3 deg/s) turns the track: the score must get worse.
    const std::string cal = write("cal.json",
                                  R"({"format": "reckon-calibration", "version": 1, "gyro": {"bias_rads": [0, 0, 0.05],)"
                                  R"( "method": "still-mean", "samples": 100, "quality": {}}})");
    const Outcome plain = analyze({"--input", in, "--shape", "square-4", "--algorithms", "madgwick", "--format", "json"});
    const Outcome biased =
        analyze({"--input", in, "--shape", "square-4", "--algorithms", "madgwick", "--calibration", cal, "--format", "json"});
    ASSERT_EQ(plain.status, 0) << plain.err;
    ASSERT_EQ(biased.status, 0) << biased.err;
    const double a = nlohmann::json::parse(plain.out)["results"][0]["final_m"];
    const double b = nlohmann::json::parse(biased.out)["results"][0]["final_m"];
    EXPECT_NE(a, b);  // applied: the track changes (the online bias estimate may absorb much of it)
}

TEST_F(AnalyzeCommandTest, UsageErrorsExitTwoAndNameTheFlag) {
    const std::string in = write("run.csv", square4_csv());
    struct Case {
        std::vector<std::string> args;
        std::string message;
    };
    const std::vector<Case> cases = {
        {{"--shape", "square-4"}, "--input is required"},
        {{"--input", in}, "--shape NAME or --truth-shape FILE is required"},
        {{"--input", in, "--shape", "pentagon-4"}, "--shape: unknown shape 'pentagon-4'"},
        {{"--input", in, "--shape", "calib-mag"}, "--shape: unknown shape 'calib-mag'"},
        {{"--input", in, "--shape", "square-4", "--algorithms", "madgwick,kalman"}, "--algorithms: unknown algorithm 'kalman'"},
        {{"--input", in, "--shape", "square-4", "--algorithms", "madgwick,madgwick"}, "listed twice"},
        {{"--input", in, "--shape", "square-4", "--algorithms", ""}, "--algorithms: unknown algorithm ''"},
        {{"--input", in, "--shape", "square-4", "--nav", "kalman"}, "--nav 'kalman': expected strapdown or thesis"},
        {{"--input", in, "--shape", "square-4", "--vehicle", "car"}, "--vehicle 'car'"},
        {{"--input", in, "--shape", "square-4", "--format", "xml"}, "--format 'xml'"},
        {{"--input", in, "--shape", "square-4", "--jobs", "0"}, "--jobs must be 1..256"},
        {{"--input", in, "--shape", "square-4", "--no-mag", "--algorithms", "davenport"}, "davenport needs the magnetometer"},
        {{"--input", in, "--shape", "square-4", "--seed", "3"}, "--seed only applies to --all-experiments"},
        {{"--all-experiments", "--input", in}, "--input does not apply to --all-experiments"},
        {{"--all-experiments", "--nav", "fast"}, "--nav 'fast'"},
        {{"--all-experiments", "--seed", "-1"}, "--seed must be a whole number"},
        {{"--all-experiments", "--rate", "10"}, "--rate must be 20..1000 Hz"},
        {{"--all-experiments", "--mag-calibration", "sphere"}, "--mag-calibration 'sphere'"},
        {{"--all-experiments", "--accel-calibration", "minmax"}, "--accel-calibration 'minmax'"},
        {{"--all-experiments", "--gyro-calibration", "kalman"}, "--gyro-calibration 'kalman'"},
        {{"--input", in, "--shape", "square-4", "--gyro-calibration", "still-mean"}, "--gyro-calibration only applies to --all-experiments"},
        {{"--input", in, "--shape", "square-4", "--per-experiment"}, "--per-experiment only applies to --all-experiments and --dataset"},
        {{"--all-experiments", "--experiments", "line-4,hexagon"}, "--experiments: unknown experiment 'hexagon'"},
        {{"--all-experiments", "--experiments", "hexagon,hexagon"}, "--experiments: unknown experiment 'hexagon'"},
        {{"--all-experiments", "--experiments", "line-4,square-4,line-4"}, "--experiments: 'line-4' is listed twice"},
        {{"--dataset", in, "--experiments", "line-4,line-4"}, "--experiments: 'line-4' is listed twice"},
        {{"--dataset", in, "--experiments", "line-4,"}, "--experiments: '' is not the name of a run"},
        {{"--input", in, "--shape", "square-4", "--algorithms", "kalman,kalman"}, "--algorithms: unknown algorithm 'kalman'"},
        {{"--all-experiments", "--mag-env", "steel"}, "--mag-env 'steel': expected none, floor, scooter"},
        {{"--input", in, "--shape", "square-4", "--bias-from", "end"}, "--bias-from 'end': expected start or rests"},
        {{"--all-experiments", "--bias-from", "both"}, "--bias-from 'both': expected start or rests"},
        {{"--dataset", in, "--bias-from", "Rests"}, "--bias-from 'Rests': expected start or rests"},
        {{"--input", in, "--shape", "square-4", "--mag-env", "floor"}, "--mag-env only applies to --all-experiments"},
    };
    for (const Case& c : cases) {
        const Outcome r = analyze(c.args);
        EXPECT_EQ(r.status, 2) << c.message << "\n" << r.err;
        EXPECT_NE(r.err.find(c.message), std::string::npos) << r.err;
        EXPECT_EQ(r.out, "") << c.message;
    }
}

TEST_F(AnalyzeCommandTest, InputErrorsExitOneAndNameTheFile) {
    const std::string good = write("run.csv", square4_csv());
    const std::string missing = (dir.path() / "absent.csv").string();
    const std::string bad_cell = write("bad.csv", "t,gx,gy,gz,ax,ay,az,mx,my,mz\n0,0,0,0,0,0,9.8,1,2,3\n0.05,0,0,zero,0,0,9.8,1,2,3\n");
    const std::string no_column = write("nocol.csv", "t,gx,gy,ax,ay,az\n0,0,0,0,0,9.8\n");
    const std::string one_row = write("one.csv", "t,gx,gy,gz,ax,ay,az,mx,my,mz\n0,0,0,0,0,0,9.8,1,2,3\n");
    const std::string not_json = write("s1.json", "{\"vertices\": [[0, 0], [4, 0]");
    const std::string no_vertices = write("s2.json", "{\"length_m\": 4}");
    const std::string bad_vertex = write("s3.json", "{\"vertices\": [[0, 0], [4]], \"length_m\": 4}");
    const std::string bad_length = write("s4.json", "{\"vertices\": [[0, 0], [4, 0]], \"length_m\": 40}");
    const std::string extra_key = write("s5.json", "{\"vertices\": [[0, 0], [4, 0]], \"length_m\": 4, \"closed\": true}");
    const std::string bad_cal = write("cal.json", "{\"format\": \"reckon-calibration\", \"version\": 9}");
    const std::string a_file = write("plots-file", "not a directory");
    struct Case {
        std::vector<std::string> args;
        std::vector<std::string> message;  // every part must appear
    };
    const std::vector<Case> cases = {
        {{"--input", missing, "--shape", "line-4"}, {"absent.csv"}},
        {{"--input", bad_cell, "--shape", "line-4"}, {"bad.csv", "line 3", "gz"}},
        {{"--input", no_column, "--shape", "line-4"}, {"nocol.csv", "gz"}},
        {{"--input", one_row, "--shape", "line-4"}, {"one.csv", "fewer than two samples"}},
        {{"--input", good, "--truth-shape", not_json}, {"--truth-shape", "s1.json", "not valid JSON"}},
        {{"--input", good, "--truth-shape", no_vertices}, {"s2.json", "missing key 'vertices'"}},
        {{"--input", good, "--truth-shape", bad_vertex}, {"s3.json", "vertices[1]"}},
        {{"--input", good, "--truth-shape", bad_length}, {"s4.json", "length_m", "40", "4 m"}},
        {{"--input", good, "--truth-shape", extra_key}, {"s5.json", "unknown key 'closed'"}},
        {{"--input", good, "--shape", "square-4", "--calibration", bad_cal}, {"--calibration", "cal.json", "version"}},
        {{"--input", good, "--shape", "square-4", "--plots", a_file}, {"--plots", "plots-file"}},
    };
    for (const Case& c : cases) {
        const Outcome r = analyze(c.args);
        EXPECT_EQ(r.status, 1) << c.message.front() << "\n" << r.err;
        for (const auto& m : c.message) EXPECT_NE(r.err.find(m), std::string::npos) << m << " not in: " << r.err;
        EXPECT_EQ(r.out, "");
    }
}

TEST_F(AnalyzeCommandTest, StudyRanksOverallAsTheMeanOfTheExperiments) {
    const std::string plots = (dir.path() / "study").string();
    const Outcome csv = analyze({"--all-experiments", "--experiments", "line-4,square-4", "--algorithms", "madgwick,reckon",
                                 "--format", "csv", "--plots", plots});
    ASSERT_EQ(csv.status, 0) << csv.err;
    // rows[nav][experiment][algorithm] -> displacement %, turn %
    std::map<std::string, std::map<std::string, std::map<std::string, std::pair<double, double>>>> rows;
    const auto lines = lines_of(csv.out);
    ASSERT_EQ(lines.size(), 1u + 2 * (2 * 2 + 2));
    for (std::size_t i = 1; i < lines.size(); ++i) {
        const auto c = split(lines[i], ',');
        ASSERT_EQ(c.size(), 19u) << lines[i];
        rows[c[0]][c[1]][c[3]] = {number(c[6]), number(c[8])};
        if (c[1] == "mean") {
            EXPECT_EQ(c[4], "");
            EXPECT_EQ(c[11], "");
        }
    }
    ASSERT_EQ(rows.size(), 2u);  // both pipelines by default
    for (auto& [nav, by_experiment] : rows) {
        ASSERT_EQ(by_experiment.size(), 3u) << nav;
        for (const char* a : {"madgwick", "reckon"}) {
            const double mean_d = 0.5 * (by_experiment["line-4"][a].first + by_experiment["square-4"][a].first);
            const double mean_t = 0.5 * (by_experiment["line-4"][a].second + by_experiment["square-4"][a].second);
            EXPECT_NEAR(by_experiment["mean"][a].first, mean_d, 1e-4 * (1 + mean_d)) << nav << " " << a;
            EXPECT_NEAR(by_experiment["mean"][a].second, mean_t, 1e-4 * (1 + mean_t)) << nav << " " << a;
        }
    }
    EXPECT_EQ(std::distance(std::filesystem::directory_iterator(plots), std::filesystem::directory_iterator{}), 8);
    EXPECT_TRUE(std::filesystem::exists(std::filesystem::path(plots) / "square-4-thesis-reckon.svg"));

    // Markdown: the overall tables of both pipelines and the default estimator's per experiment.
    const std::string def = default_study_algorithm();
    const Outcome md = analyze({"--all-experiments", "--experiments", "line-4,square-4", "--algorithms",
                                def == "madgwick" ? def : "madgwick," + def, "--nav", "strapdown", "--per-experiment", "--jobs", "1"});
    ASSERT_EQ(md.status, 0) << md.err;
    EXPECT_NE(md.out.find("## strapdown pipeline"), std::string::npos);
    EXPECT_EQ(md.out.find("## thesis pipeline"), std::string::npos);
    EXPECT_NE(md.out.find("(tables 19-20)"), std::string::npos);
    EXPECT_NE(md.out.find("(table 21)"), std::string::npos);
    EXPECT_NE(md.out.find("### " + def + " (the default estimator) per experiment"), std::string::npos);
    EXPECT_NE(md.out.find("### square-4 (16 m)"), std::string::npos);

    // JSON: the same study, structured.
    const Outcome json = analyze({"--all-experiments", "--experiments", "line-4", "--algorithms", "reckon", "--nav", "thesis",
                                  "--format", "json", "--seed", "2"});
    ASSERT_EQ(json.status, 0) << json.err;
    const auto j = nlohmann::json::parse(json.out);
    EXPECT_EQ(j.at("seed"), 2);
    ASSERT_EQ(j.at("pipelines").size(), 1u);
    EXPECT_EQ(j["pipelines"][0].at("nav"), "thesis");
    EXPECT_EQ(j["pipelines"][0].at("experiments")[0].at("experiment"), "line-4");
    EXPECT_EQ(j["pipelines"][0].at("overall")[0].at("algorithm"), "reckon");
    EXPECT_EQ(j["pipelines"][0].at("overall")[0].at("experiments"), 1);
    EXPECT_EQ(j.at("accel_calibration"), "none");
}

TEST_F(AnalyzeCommandTest, StudyMagEnvSimulatesTheDisturbedFloor) {
    auto final_pct = [&](const char* env) {
        const Outcome r = analyze({"--all-experiments", "--experiments", "square-16", "--algorithms", "tilt", "--nav",
                                   "strapdown", "--format", "json", "--mag-env", env});
        EXPECT_EQ(r.status, 0) << r.err;
        const auto j = nlohmann::json::parse(r.out);
        return j["pipelines"][0]["experiments"][0]["results"][0]["final_pct"].get<double>();
    };
    const double none = final_pct("none"), floor = final_pct("floor");
    EXPECT_NE(none, floor);  // the steel moves the heading, and with it the track
    const Outcome md = analyze({"--all-experiments", "--experiments", "square-4", "--algorithms", "tilt", "--nav",
                                "strapdown", "--mag-env", "scooter"});
    ASSERT_EQ(md.status, 0) << md.err;
    EXPECT_NE(md.out.find("magnetic surroundings scooter"), std::string::npos);
}

TEST_F(AnalyzeCommandTest, StudyWithEverySensorCalibratedDoesBetterOnTheLongLine) {
    // line-28's long push is where the accelerometer's cross-axis error and the gyro bias of a
    // short starting rest show; calibrating both on the simulated poses cuts the final error.
    const auto final_pct = [&](std::vector<std::string> extra) {
        std::vector<std::string> args = {"--all-experiments", "--experiments", "line-28", "--algorithms", "madgwick",
                                         "--nav", "strapdown", "--format", "json", "--seed", "3"};
        args.insert(args.end(), extra.begin(), extra.end());
        const Outcome r = analyze(args);
        EXPECT_EQ(r.status, 0) << r.err;
        const auto j = nlohmann::json::parse(r.out);
        return j["pipelines"][0]["experiments"][0]["results"][0].at("final_pct").get<double>();
    };
    const double mag_only = final_pct({});
    const double all = final_pct({"--accel-calibration", "ellipsoid", "--gyro-calibration", "still-mean"});
    EXPECT_LT(all, 0.6 * mag_only) << "mag only " << mag_only << " %, all calibrated " << all << " %";
}

TEST_F(AnalyzeCommandTest, StudyWithTheDancesAccelerometerFitTakesTheUnitsScaleOutOfTheLongLine) {
    // Seed 2's unit reads x 2.4 % large: line-28 comes out that much long with the magnetometer
    // alone. --accel-calibration dance fits the accelerometer on the same simulated figure-eight.
    const auto run = [&](std::vector<std::string> extra) {
        std::vector<std::string> args = {"--all-experiments", "--experiments", "line-28", "--algorithms", "tilt",
                                         "--format", "json", "--seed", "2"};
        args.insert(args.end(), extra.begin(), extra.end());
        const Outcome r = analyze(args);
        EXPECT_EQ(r.status, 0) << r.err;
        return nlohmann::json::parse(r.out);
    };
    const auto mag_only = run({}), dance = run({"--accel-calibration", "dance"});
    EXPECT_EQ(dance.at("accel_calibration"), "dance");
    const auto final_pct = [](const nlohmann::json& j) {
        return j["pipelines"][0]["experiments"][0]["results"][0].at("final_pct").get<double>();
    };
    EXPECT_GT(final_pct(mag_only), 1.5);
    EXPECT_LT(final_pct(dance), 0.3 * final_pct(mag_only)) << "mag only " << final_pct(mag_only) << " %, dance "
                                                          << final_pct(dance) << " %";
}

TEST(ErrorTable, RanksNonFiniteRowsLastAndAverages) {
    std::vector<ErrorRow> rows(3);
    rows[0].algorithm = "b";
    rows[0].displacement_pct = 2.0;
    rows[1].algorithm = "nan";
    rows[1].displacement_pct = std::nan("");
    rows[2].algorithm = "a";
    rows[2].displacement_pct = 2.0;
    rows[2].turn_pct = -1.0;
    rank_by_displacement(rows);
    EXPECT_EQ(rows[0].algorithm, "a");  // tie on displacement: the lower turn error first
    EXPECT_EQ(rows[1].algorithm, "b");
    EXPECT_EQ(rows[2].algorithm, "nan");

    std::vector<std::vector<ErrorRow>> per(2, std::vector<ErrorRow>(1));
    per[0][0].algorithm = per[1][0].algorithm = "x";
    per[0][0].displacement_pct = per[0][0].worst_displacement_pct = 1.0;
    per[1][0].displacement_pct = per[1][0].worst_displacement_pct = 3.0;
    per[0][0].turn_m = 4.0;
    const auto means = mean_rows(per);
    ASSERT_EQ(means.size(), 1u);
    EXPECT_DOUBLE_EQ(means[0].displacement_pct, 2.0);
    EXPECT_DOUBLE_EQ(means[0].worst_displacement_pct, 3.0);
    EXPECT_DOUBLE_EQ(means[0].turn_m, 2.0);
    EXPECT_EQ(means[0].experiments, 2u);
}

ErrorRow row(const std::string& name, double displacement, double final_pct, double leg, bool corners_match) {
    ErrorRow r;
    r.algorithm = name;
    r.displacement_pct = displacement;
    r.final_pct = final_pct;
    r.leg_error_pct = leg;
    r.legs_matched = !std::isnan(leg);
    r.corners_match = corners_match;
    r.corners = corners_match ? 5 : 2;
    r.true_corners = 5;
    return r;
}

TEST(ErrorTable, MismatchedCornersRankAfterMatchingRowsByFinalThenLeg) {
    std::vector<ErrorRow> rows = {row("good", 3.0, 5.0, 2.0, true), row("zero-turn", 0.5, 34.0, 1.0, false),
                                  row("better", 1.0, 2.0, 1.0, true), row("mismatch-small-final", 9.0, 10.0, 8.0, false),
                                  row("mismatch-tie-legs", 9.0, 10.0, 3.0, false), row("mismatch-no-legs", 0.1, 10.0, std::nan(""), false)};
    for (auto rank : {rank_by_displacement, rank_by_turn}) {
        std::vector<ErrorRow> r = rows;
        rank(r);
        ASSERT_EQ(r.size(), 6u);
        EXPECT_EQ(r[0].algorithm, "better");
        EXPECT_EQ(r[1].algorithm, "good");
        // The mismatched ones, by final error, then leg error (no leg number last).
        EXPECT_EQ(r[2].algorithm, "mismatch-tie-legs");
        EXPECT_EQ(r[3].algorithm, "mismatch-small-final");
        EXPECT_EQ(r[4].algorithm, "mismatch-no-legs");
        EXPECT_EQ(r[5].algorithm, "zero-turn");
        ASSERT_NE(best_row(r), nullptr);
        EXPECT_EQ(best_row(r)->algorithm, "better");
    }
    // Never the best, even alone.
    std::vector<ErrorRow> only_mismatched = {row("a", 0.1, 30.0, 1.0, false), row("b", 0.2, 40.0, 1.0, false)};
    rank_by_displacement(only_mismatched);
    EXPECT_EQ(best_row(only_mismatched), nullptr);
    std::ostringstream md;
    write_markdown_table(md, only_mismatched, TableKind::experiment);
    EXPECT_NE(md.str().find("| 2 of 5 \u2020 |"), std::string::npos) << md.str();
    EXPECT_NE(md.str().find("Best: none"), std::string::npos) << md.str();
    EXPECT_NE(md.str().find("\u2020 the RDP corners"), std::string::npos) << md.str();
}

TEST(ErrorTable, MeanRowsCountMismatchesAndAverageOnlyMatchedLegs) {
    // x: corners matched on both experiments, legs on one; y: corners missed on one.
    std::vector<std::vector<ErrorRow>> per = {{row("x", 1.0, 1.0, 2.0, true), row("y", 0.1, 0.5, 1.0, true)},
                                              {row("x", 1.0, 3.0, std::nan(""), true), row("y", 0.1, 20.0, 1.0, false)}};
    per[0][0].worst_leg_error_pct = 4.0;
    std::vector<ErrorRow> means = mean_rows(per);
    ASSERT_EQ(means.size(), 2u);
    const ErrorRow& x = means[0];
    EXPECT_EQ(x.algorithm, "x");
    EXPECT_DOUBLE_EQ(x.leg_error_pct, 2.0);  // over the experiment whose legs matched
    EXPECT_DOUBLE_EQ(x.worst_leg_error_pct, 4.0);
    EXPECT_EQ(x.legs_unmatched, 1u);
    EXPECT_FALSE(x.legs_matched);
    EXPECT_TRUE(x.corners_match);
    EXPECT_DOUBLE_EQ(x.worst_final_pct, 3.0);
    EXPECT_EQ(means[1].corner_mismatches, 1u);
    EXPECT_FALSE(means[1].corners_match);
    // y has the lower displacement and turn errors, but missed corners: x is the best mean.
    rank_by_displacement(means);
    EXPECT_EQ(means[0].algorithm, "x");
    EXPECT_EQ(best_row(means)->algorithm, "x");
    std::ostringstream md;
    write_markdown_table(md, means, TableKind::overall);
    EXPECT_NE(md.str().find("| 1/2 \u2020 |"), std::string::npos) << md.str();
    EXPECT_NE(md.str().find("2.00 (1 unmatched)"), std::string::npos) << md.str();
    EXPECT_NE(md.str().find("Best: x."), std::string::npos) << md.str();
    const auto j = json_rows(means, true);
    EXPECT_EQ(j[1].at("corner_mismatches"), 1);
    EXPECT_EQ(j[0].at("legs_unmatched"), 1);
    EXPECT_FALSE(j[1].at("corners_match").get<bool>());
}

TEST(ErrorTable, MeanRowWithOneMismatchedRunRanksByWhatItsRunsGotWrong) {
    // indsim validation: "good" misses by one extra RDP corner in 1 of 11 runs, "bad" (19 %
    // displacement, a track turned about its start) matches everywhere, "never" misses every run
    // with tiny errors. The mean row of "good" is still marked, but ranks first.
    std::vector<std::vector<ErrorRow>> per;
    for (int i = 0; i < 11; ++i) {
        per.push_back({row("bad", 19.0, 60.0, 9.0, true), row("good", 0.24, 0.5, 1.0, i != 3),
                       row("never", 0.01, 0.02, 0.1, false)});
        for (ErrorRow& r : per.back()) r.turn_pct = 0.8 * r.displacement_pct;
    }
    std::vector<ErrorRow> means = mean_rows(per);
    ASSERT_EQ(means.size(), 3u);
    for (auto rank : {rank_by_displacement, rank_by_turn}) {
        std::vector<ErrorRow> r = means;
        rank(r);
        EXPECT_EQ(r[0].algorithm, "good");
        EXPECT_EQ(r[1].algorithm, "bad");
        EXPECT_EQ(r[2].algorithm, "never") << "matched in no run: after every other, never the best";
        ASSERT_NE(best_row(r), nullptr);
        EXPECT_EQ(best_row(r)->algorithm, "good");
    }
    rank_by_displacement(means);
    const ErrorRow& good = means[0];
    EXPECT_FALSE(good.corners_match);
    EXPECT_EQ(good.corner_mismatches, 1u);
    // The mismatched run counts its final error (0.5 %) in place of its displacement (0.24 %).
    EXPECT_NEAR(good.ranked_displacement_pct, (10 * 0.24 + 0.5) / 11.0, 1e-12);
    EXPECT_NEAR(good.displacement_pct, 0.24, 1e-12);
    std::ostringstream md;
    write_markdown_table(md, means, TableKind::overall);
    EXPECT_NE(md.str().find("| 10/11 \u2020 |"), std::string::npos) << md.str();
    EXPECT_NE(md.str().find("Best: good (corners missed in 1 of 11 experiments)."), std::string::npos) << md.str();
    const auto j = json_rows(means, true);
    EXPECT_EQ(j[0].at("corner_mismatches"), 1);
    EXPECT_NEAR(j[0].at("ranked_displacement_pct").get<double>(), good.ranked_displacement_pct, 1e-12);
    EXPECT_NEAR(j[1].at("ranked_displacement_pct").get<double>(), 19.0, 1e-12);

    // A mismatched run that got much wrong still weighs: "good" with a 300 % final error in that
    // run (27.5 % over the eleven) ranks below "bad".
    per[3][1].final_pct = 300.0;
    std::vector<ErrorRow> worse = mean_rows(per);
    rank_by_displacement(worse);
    EXPECT_EQ(worse[0].algorithm, "bad");
    EXPECT_EQ(worse[1].algorithm, "good");
}

TEST(TrackPlot, EqualAspectAndSurvivesDivergedTracks) {
    TrackPlot plot;
    plot.title = "a <b> & \"c\"";
    plot.truth.vertices = {{0, 0}, {16, 0}};
    plot.track = {{0, 0}, {8, 0.5}, {std::nan(""), 0}, {16, 0.2}, {1e300, -1e300}};
    plot.corners = {0, 1, 3, 4, 99};
    const std::string svg = render_track_svg(plot);
    EXPECT_TRUE(well_formed_svg(svg));
    EXPECT_NE(svg.find("a &lt;b&gt; &amp; &quot;c&quot;"), std::string::npos);
    // Two finite runs either side of the NaN; the point at 1e300 is not drawn.
    EXPECT_EQ(std::count(svg.begin(), svg.end(), '\n') > 10, true);
    std::size_t polylines = 0;
    for (std::size_t p = svg.find("<polyline"); p != std::string::npos; p = svg.find("<polyline", p + 1)) ++polylines;
    EXPECT_EQ(polylines, 2u);  // the truth and the first run (the second is a single point)

    // Equal aspect: a 16 m x 16 m square is drawn square.
    TrackPlot square;
    square.truth.vertices = {{0, 0}, {16, 0}, {16, 16}, {0, 16}, {0, 0}};
    square.track = {{0, 0}, {16, 0}, {16, 16}};
    const std::string s = render_track_svg(square);
    EXPECT_TRUE(well_formed_svg(s));
    const auto frame = s.find("fill=\"none\" stroke=\"#888\"");
    ASSERT_NE(frame, std::string::npos);
    const auto rect = s.rfind("<rect", frame);
    const std::string tag = s.substr(rect, frame - rect);
    auto attr = [&](const std::string& name) {
        const auto p = tag.find(" " + name + "=\"") + name.size() + 3;
        return std::stod(tag.substr(p, tag.find('"', p) - p));
    };
    EXPECT_DOUBLE_EQ(attr("width"), attr("height"));
}

TEST(TruthShape, ParsesWhatSimulateWrites) {
    const TruthShape s = parse_truth_shape("{\"vertices\": [[0, 0], [4, 0], [2, 3.4641016151377544], [0, 0]], \"length_m\": 12}");
    ASSERT_EQ(s.path.vertices.size(), 4u);
    EXPECT_DOUBLE_EQ(s.length_m, 12.0);
    EXPECT_THROW(parse_truth_shape("[1, 2]"), TruthShapeError);
    EXPECT_THROW(parse_truth_shape("{\"vertices\": [], \"length_m\": 1}"), TruthShapeError);
    EXPECT_THROW(parse_truth_shape("{\"vertices\": [[0, 0]], \"length_m\": 0}"), TruthShapeError);
    EXPECT_THROW(parse_truth_shape("{\"vertices\": [[0, \"1\"]], \"length_m\": 1}"), TruthShapeError);
    EXPECT_NO_THROW(parse_truth_shape("{\"vertices\": [[0, 0]], \"length_m\": 5}"));  // a point, its length given
}

TEST(TruthShape, ReadsTheIndependentSimulatorsLegs) {
    const TruthShape s = parse_truth_shape(read_text_file(std::string(RECKON_SOURCE_DIR) + "/tests/data/indsim/seed1-squares.shape.json"));
    EXPECT_EQ(s.path.vertices.size(), 12u);
    ASSERT_EQ(s.legs_m.size(), 11u);
    EXPECT_NEAR(s.legs_m[7], 24.0, 1e-9);
    EXPECT_TRUE(parse_truth_shape("{\"vertices\": [[0, 0], [4, 0]], \"length_m\": 4}").legs_m.empty());
    const std::string head = "{\"vertices\": [[0, 0], [4, 0]], \"length_m\": 4, ";
    for (const char* bad : {"\"legs\": []}", "\"legs\": [{\"length_m\": 0}]}", "\"legs\": [{\"length_m\": 3}]}",
                            "\"legs\": [{\"length_m\": 4, \"via\": 1}]}", "\"legs\": [{\"from\": [0], \"length_m\": 4}]}",
                            "\"legs\": [4]}", "\"true_corners\": [[0, \"x\"]]}", "\"true_corners\": 3}"}) {
        EXPECT_THROW(parse_truth_shape(head + bad), TruthShapeError) << bad;
    }
    // A number beyond a double is the shape's error, not the JSON library's (found by truth_shape_fuzz).
    EXPECT_THROW(parse_truth_shape(R"({"vertices": [[1e999, 0]], "length_m": 1})"), TruthShapeError);
    // Vertices whose path length overflows would make every leg infinite.
    EXPECT_THROW(parse_truth_shape(R"({"vertices": [[1e308, 0], [-1e308, 0]], "length_m": 1})"), TruthShapeError);
    // A hostile key is not echoed whole.
    try {
        parse_truth_shape("{\"" + std::string(5000, 'k') + "\": 1}");
        ADD_FAILURE() << "an unknown key was accepted";
    } catch (const TruthShapeError& e) {
        EXPECT_LT(std::string(e.what()).size(), 200u);
    }
}

}  // namespace analyze_command_test
}  // namespace reckon::gateway

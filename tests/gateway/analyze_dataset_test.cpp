// `reckon-gateway analyze --dataset`: a dataset folder written here with our simulator (runs,
// shapes with legs, truths, each seed's figure-eight), one run of tests/data/indsim, and every
// kind of bad input.
#include "gateway/commands/analyze_command.hpp"

#include "common/calib/calibration_json.hpp"
#include "common/calib/calibration_procedure.hpp"
#include "common/data/imu_csv.hpp"
#include "common/sim/experiments.hpp"
#include "common/sim/imu_error_model.hpp"
#include "common/sim/simulated_imu.hpp"
#include "gateway/analysis/dataset.hpp"
#include "gateway/analysis/error_table.hpp"
#include "test_db.hpp"

#include "command_runner.hpp"

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

namespace reckon::gateway {
namespace analyze_dataset_test {  // not anonymous: a unity build merges its binary's anonymous namespaces

using testing::Outcome;

Outcome analyze(std::vector<std::string> args) { return testing::run_command<AnalyzeCommand>("analyze", std::move(args)); }

std::vector<std::string> lines_of(const std::string& text) {
    std::vector<std::string> lines;
    std::istringstream in(text);
    for (std::string l; std::getline(in, l);) lines.push_back(l);
    return lines;
}

std::vector<std::string> split(const std::string& line) {
    std::vector<std::string> cells;
    std::string cell;
    std::istringstream in(line);
    while (std::getline(in, cell, ',')) cells.push_back(cell);
    if (!line.empty() && line.back() == ',') cells.emplace_back();
    return cells;
}

/// One simulated pass of `experiment` by the datasheet unit `seed`: the IMU CSV and the truth CSV.
std::pair<std::string, std::string> simulated(const std::string& experiment, std::uint64_t seed) {
    const auto e = sim::make_experiment(experiment);
    sim::SimulatedImu imu(e->trajectory, sim::ImuErrorModel::datasheet(), 20.0, seed);
    std::ostringstream csv, truth;
    csv.precision(10);
    truth.precision(10);
    csv << "t,gx,gy,gz,ax,ay,az,mx,my,mz\n";
    truth << "t,x,y,z,qw,qx,qy,qz\n";
    const auto n = static_cast<int>(std::floor(e->trajectory->duration_s() * 20.0)) + 1;
    for (int k = 0; k < n; ++k) {
        const ImuSample x = imu.next();
        csv << x.t_s << "," << x.gyro_rads.x() << "," << x.gyro_rads.y() << "," << x.gyro_rads.z() << "," << x.acc_mps2.x() << ","
            << x.acc_mps2.y() << "," << x.acc_mps2.z() << ",";
        if (x.mag_uT) csv << x.mag_uT->x() << "," << x.mag_uT->y() << "," << x.mag_uT->z() << "\n";
        else csv << ",,\n";
        const sim::TruePose& p = imu.truth();
        truth << x.t_s << "," << p.pos_m.x() << "," << p.pos_m.y() << "," << p.pos_m.z() << "," << p.q_body_to_enu.w() << ","
              << p.q_body_to_enu.x() << "," << p.q_body_to_enu.y() << "," << p.q_body_to_enu.z() << "\n";
    }
    return {csv.str(), truth.str()};
}

/// The shape JSON of a ground experiment, with its legs (every edge: our courses stop at each vertex).
std::string shape_json(const std::string& experiment) {
    const auto e = sim::make_experiment(experiment);
    nlohmann::json j = {{"vertices", nlohmann::json::array()}, {"length_m", e->length_m}, {"legs", nlohmann::json::array()}};
    for (std::size_t i = 0; i < e->vertices_m.size(); ++i) {
        j["vertices"].push_back({e->vertices_m[i].x(), e->vertices_m[i].y()});
        if (i > 0) {
            const auto& a = e->vertices_m[i - 1];
            const auto& b = e->vertices_m[i];
            j["legs"].push_back({{"from", {a.x(), a.y()}}, {"to", {b.x(), b.y()}}, {"length_m", (b - a).norm()}});
        }
    }
    return j.dump();
}

class AnalyzeDatasetTest : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        for (const std::uint64_t seed : {1u, 2u}) {
            for (const char* e : {"line-4", "square-4", "calib-mag"}) texts()[{seed, e}] = simulated(e, seed);
        }
    }
    static std::map<std::pair<std::uint64_t, std::string>, std::pair<std::string, std::string>>& texts() {
        static std::map<std::pair<std::uint64_t, std::string>, std::pair<std::string, std::string>> t;
        return t;
    }
    std::string write(const std::string& name, const std::string& text) {
        const auto p = dir.path() / name;
        std::ofstream(p) << text;
        return p.string();
    }
    /// Seeds 1 and 2, line-4 and square-4 with shapes, a truth for all but seed 2's square-4,
    /// each seed's figure-eight; and a run without a shape, which is left out.
    void write_dataset() {
        for (const std::uint64_t seed : {1u, 2u}) {
            const std::string s = "seed" + std::to_string(seed) + "-";
            write(s + "figure8.csv", texts()[{seed, "calib-mag"}].first);
            for (const char* e : {"line-4", "square-4"}) {
                write(s + e + ".csv", texts()[{seed, e}].first);
                write(s + e + ".shape.json", shape_json(e));
                if (!(seed == 2 && std::string(e) == "square-4")) write(s + e + ".truth.csv", texts()[{seed, e}].second);
            }
        }
        write("seed1-calib-accel.csv", texts()[{1, "line-4"}].first);
        write("notes.txt", "not a run");
    }
    testing::TempDir dir;
};

TEST_F(AnalyzeDatasetTest, ScoresEveryRunWithMeansPerGroupInEveryFormat) {
    write_dataset();
    const std::string d = dir.path().string();
    const Outcome csv = analyze({"--dataset", d, "--seeds", "tuning=1", "--seeds", "2", "--format", "csv", "--per-experiment"});
    ASSERT_EQ(csv.status, 0) << csv.err;
    const auto lines = lines_of(csv.out);
    ASSERT_FALSE(lines.empty());
    EXPECT_EQ(lines[0], std::string(kCsvHeader) + ",group,seed,truth_final_m,truth_final_pct,worst_final_pct");
    // group -> experiment -> seed -> cells
    std::map<std::string, std::map<std::string, std::map<std::string, std::vector<std::string>>>> rows;
    for (std::size_t i = 1; i < lines.size(); ++i) {
        const auto c = split(lines[i]);
        ASSERT_EQ(c.size(), 24u) << lines[i];
        EXPECT_EQ(c[0], "strapdown");  // navigate's defaults
        EXPECT_EQ(c[3], "tilt");
        rows[c[19]][c[1]][c[20]] = c;
    }
    ASSERT_EQ(rows.size(), 2u);
    ASSERT_TRUE(rows.count("tuning"));
    ASSERT_TRUE(rows.count("seeds 2"));
    for (auto& [group, by_experiment] : rows) {
        ASSERT_EQ(by_experiment.size(), 3u) << group;  // line-4, square-4, mean
        for (const char* e : {"line-4", "square-4"}) {
            ASSERT_EQ(by_experiment[e].size(), 2u) << group << " " << e;  // the run and its per-experiment mean
            const auto& run = by_experiment[e].begin()->first.empty() ? std::next(by_experiment[e].begin())->second
                                                                        : by_experiment[e].begin()->second;
            EXPECT_EQ(run[14], "true") << group << " " << e;  // corners match on our simulator
            EXPECT_EQ(run[16], "true") << group << " " << e;  // and so do the legs
            EXPECT_GE(std::stod(run[12]), 0.0);
            EXPECT_LT(std::stod(run[13]), 4.0) << "leg error far beyond what our simulator gives: " << group << " " << e;
        }
        // Truth final: present where a truth file is, empty where not.
        const auto& mean = by_experiment["mean"][""];
        EXPECT_NE(mean[21], "");
        EXPECT_NE(mean[23], "");  // worst final
        EXPECT_EQ(mean[14], "true");
    }
    EXPECT_NE(rows["tuning"]["square-4"]["1"][21], "");
    EXPECT_EQ(rows["seeds 2"]["square-4"]["2"][21], "");
    EXPECT_NE(rows["seeds 2"]["line-4"]["2"][21], "");
    // The mean is the mean of the runs; the worst final the larger.
    for (const char* g : {"tuning", "seeds 2"}) {
        const std::string seed = g == std::string("tuning") ? "1" : "2";
        const double line_final = std::stod(rows[g]["line-4"][seed][10]), square_final = std::stod(rows[g]["square-4"][seed][10]);
        EXPECT_NEAR(std::stod(rows[g]["mean"][""][10]), 0.5 * (line_final + square_final), 1e-4);
        EXPECT_NEAR(std::stod(rows[g]["mean"][""][23]), std::max(line_final, square_final), 1e-4);
        const double line_leg = std::stod(rows[g]["line-4"][seed][12]), square_leg = std::stod(rows[g]["square-4"][seed][12]);
        EXPECT_NEAR(std::stod(rows[g]["mean"][""][12]), 0.5 * (line_leg + square_leg), 1e-4);
    }
    // A truth that ends where the course ends: the two finals agree.
    EXPECT_NEAR(std::stod(rows["tuning"]["line-4"]["1"][21]), std::stod(rows["tuning"]["line-4"]["1"][9]), 0.01);

    const Outcome json = analyze({"--dataset", d, "--seeds", "1,2", "--format", "json"});
    ASSERT_EQ(json.status, 0) << json.err;
    const auto j = nlohmann::json::parse(json.out);
    ASSERT_EQ(j.at("groups").size(), 1u);
    const auto& g = j["groups"][0];
    EXPECT_EQ(g.at("label"), "seeds 1+2");
    EXPECT_EQ(g.at("runs").size(), 4u);
    EXPECT_EQ(g.at("means")[0].at("runs"), 4);
    EXPECT_EQ(g.at("means")[0].at("results")[0].at("experiments"), 4);
    EXPECT_EQ(g.at("experiments").size(), 2u);
    EXPECT_TRUE(g["runs"][0]["pipelines"][0]["results"][0].at("leg_error_pct").is_number());

    const Outcome md = analyze({"--dataset", d, "--seeds", "tuning=1", "--seeds", "validation=2", "--per-experiment"});
    ASSERT_EQ(md.status, 0) << md.err;
    EXPECT_NE(md.out.find("## Side by side"), std::string::npos);
    EXPECT_NE(md.out.find("| tuning | 1 | 2 | strapdown | 1 | tilt |"), std::string::npos) << md.out;
    EXPECT_NE(md.out.find("| validation | 2 | 2 | strapdown | 1 | tilt |"), std::string::npos) << md.out;
    EXPECT_NE(md.out.find("tuning: final [%] | leg [%] | worst leg [%] | validation: final [%]"), std::string::npos) << md.out;
    EXPECT_NE(md.out.find("## Runs: validation"), std::string::npos);
}

// The harness does what `calibrate --mag` then `analyze --input --calibration` does.
TEST_F(AnalyzeDatasetTest, ARunScoresAsCalibrateThenAnalyzeDo) {
    write_dataset();
    const auto& eight = texts()[{1, "calib-mag"}].first;
    ImuRecording rec = parse_imu_csv(eight);
    Calibration cal;
    calibrate_part(CalibrationPart::mag, "ellipsoid", rec.samples, "seed1-figure8.csv", cal);
    nlohmann::json cj;
    to_json(cj, cal);
    const std::string cal_file = write("cal.json", cj.dump());
    const Outcome by_hand = analyze({"--input", (dir.path() / "seed1-square-4.csv").string(), "--truth-shape",
                                     (dir.path() / "seed1-square-4.shape.json").string(), "--calibration", cal_file,
                                     "--algorithms", "tilt", "--format", "csv"});
    const Outcome harness = analyze({"--dataset", dir.path().string(), "--seeds", "1", "--experiments", "square-4", "--format", "csv"});
    ASSERT_EQ(by_hand.status, 0) << by_hand.err;
    ASSERT_EQ(harness.status, 0) << harness.err;
    auto a = split(lines_of(by_hand.out).at(1));
    auto b = split(lines_of(harness.out).at(1));
    ASSERT_EQ(b.size(), a.size() + 5);
    b.resize(a.size());
    a[1] = b[1] = "";  // labelled by the file's name by hand, by the experiment here
    EXPECT_EQ(a, b);
}

TEST_F(AnalyzeDatasetTest, OneRunOfTheIndependentSimulator) {
    const std::string indsim = std::string(RECKON_SOURCE_DIR) + "/tests/data/indsim";
    const Outcome r = analyze({"--dataset", indsim, "--seeds", "1", "--experiments", "line-4", "--format", "json"});
    ASSERT_EQ(r.status, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    const auto& runs = j["groups"][0]["runs"];
    ASSERT_EQ(runs.size(), 1u);
    EXPECT_EQ(runs[0].at("experiment"), "line-4");
    EXPECT_TRUE(runs[0].at("truth").get<bool>());
    const auto& row = runs[0]["pipelines"][0]["results"][0];
    EXPECT_EQ(row.at("algorithm"), "tilt");
    EXPECT_TRUE(row.at("legs_matched").get<bool>()) << row;
    EXPECT_EQ(row.at("stops"), 2);
    EXPECT_EQ(row.at("legs").at("true_m"), nlohmann::json({4.0}));
    EXPECT_TRUE(row.at("corners_match").get<bool>());
    EXPECT_TRUE(row.at("truth_final_pct").is_number());
    // The one leg's error is its estimated length against 4 m.
    const double est = row["legs"]["estimated_m"][0].get<double>();
    EXPECT_NEAR(row.at("leg_error_pct").get<double>(), std::abs(est - 4.0) / 4.0 * 100.0, 1e-9);
}

TEST_F(AnalyzeDatasetTest, TheFigureEightAlsoCalibratesTheAccelerometerWhenAsked) {
    // indsim seed 2's unit reads along-track acceleration about 1.8 % short (docs/notes-dance.md):
    // the magnetometer alone leaves line-28's leg short by that much, the dance's accelerometer
    // fit on the same figure-eight takes it out.
    const std::string indsim = std::string(RECKON_SOURCE_DIR) + "/tests/data/indsim";
    auto leg = [&](std::vector<std::string> extra) {
        std::vector<std::string> args = {"--dataset", indsim, "--seeds", "2", "--experiments", "line-28", "--format", "json"};
        args.insert(args.end(), extra.begin(), extra.end());
        const Outcome r = analyze(args);
        EXPECT_EQ(r.status, 0) << r.err;
        const auto j = nlohmann::json::parse(r.out);
        return j["groups"][0]["runs"][0]["pipelines"][0]["results"][0].at("leg_error_pct").get<double>();
    };
    const double mag_only = leg({});
    const double with_dance = leg({"--accel-calibration", "dance"});
    EXPECT_GT(mag_only, 1.0);
    EXPECT_LT(with_dance, 0.6);
    EXPECT_LT(with_dance, mag_only / 2.0);
}

TEST_F(AnalyzeDatasetTest, BadInputExitsWithAClearMessage) {
    write_dataset();
    const std::string d = dir.path().string();
    struct Case {
        std::vector<std::string> args;
        int status;
        std::vector<std::string> message;
    };
    testing::TempDir empty, no_eight, bad_shape, bad_truth, twice;
    auto put = [](const testing::TempDir& t, const std::string& name, const std::string& text) { std::ofstream(t.path() / name) << text; };
    put(no_eight, "seed3-line-4.csv", texts()[{1, "line-4"}].first);
    put(no_eight, "seed3-line-4.shape.json", shape_json("line-4"));
    put(bad_shape, "seed1-figure8.csv", texts()[{1, "calib-mag"}].first);
    put(bad_shape, "seed1-line-4.csv", texts()[{1, "line-4"}].first);
    put(bad_shape, "seed1-line-4.shape.json", "{\"vertices\": [[0, 0], [4, 0]]");
    put(bad_truth, "seed1-figure8.csv", texts()[{1, "calib-mag"}].first);
    put(bad_truth, "seed1-line-4.csv", texts()[{1, "line-4"}].first);
    put(bad_truth, "seed1-line-4.shape.json", shape_json("line-4"));
    put(bad_truth, "seed1-line-4.truth.csv", "t,x,y,z,qw,qx,qy,qz\n0,0,0,0,1,0,0,0\n0.05,nan,0,0,1,0,0,0\n");
    put(twice, "seed1-line-4.csv", "x");
    put(twice, "seed1-line-4.csv.gz", "x");
    const std::vector<Case> cases = {
        {{"--dataset", (dir.path() / "absent").string()}, 1, {"--dataset", "absent", "not a directory"}},
        {{"--dataset", empty.path().string()}, 1, {"no runs found"}},
        {{"--dataset", d, "--seeds", "7"}, 1, {"no runs for seed 7"}},
        {{"--dataset", d, "--experiments", "line-16"}, 1, {"--experiments line-16", "seed1-line-16.csv[.gz]"}},
        {{"--dataset", no_eight.path().string()}, 1, {"seed 3 has no figure-eight", "seed3-figure8.csv[.gz]"}},
        {{"--dataset", bad_shape.path().string()}, 1, {"seed1-line-4.shape.json", "not valid JSON"}},
        {{"--dataset", bad_truth.path().string()}, 1, {"seed1-line-4.truth.csv", "not a finite number"}},
        {{"--dataset", twice.path().string()}, 1, {"both seed1-line-4.csv", "seed1-line-4.csv.gz"}},
        {{"--dataset", d, "--seeds", "1,x"}, 2, {"--seeds '1,x'", "'x' is not a whole-number seed"}},
        {{"--dataset", d, "--seeds", "1,1"}, 2, {"listed twice"}},
        {{"--dataset", d, "--seeds", "=1"}, 2, {"a label before '='"}},
        {{"--dataset", d, "--input", "x.csv"}, 2, {"--input does not apply to --dataset"}},
        {{"--dataset", d, "--accel-calibration", "ellipsoid"}, 2, {"--accel-calibration 'ellipsoid' with --dataset", "none or dance"}},
        {{"--dataset", d, "--accel-calibration", "dance", "--no-mag"}, 2, {"drop --no-mag"}},
        {{"--dataset", d, "--all-experiments"}, 2, {"choose one"}},
        {{"--dataset", d, "--nav", "fast"}, 2, {"--nav 'fast'"}},
        {{"--dataset", d, "--experiments", "figure8"}, 2, {"'figure8' is not the name of a run"}},
        {{"--all-experiments", "--seeds", "1"}, 2, {"--seeds only applies to --dataset"}},
        {{"--input", "x.csv", "--shape", "line-4", "--seeds", "1"}, 2, {"--seeds only applies to --dataset"}},
    };
    for (const Case& c : cases) {
        const Outcome r = analyze(c.args);
        EXPECT_EQ(r.status, c.status) << c.message.front() << "\n" << r.err;
        for (const auto& m : c.message) EXPECT_NE(r.err.find(m), std::string::npos) << m << " not in: " << r.err;
        EXPECT_EQ(r.out, "") << c.message.front();
    }
}

TEST(Dataset, LastTruthPosition) {
    EXPECT_EQ(last_truth_position("t,x,y,z,qw,qx,qy,qz\n0,0,0,0,1,0,0,0\n1,2.5,-3,0.25,1,0,0,0\n\n"), Eigen::Vector3d(2.5, -3, 0.25));
    EXPECT_EQ(last_truth_position("t,x,y,z,qw,qx,qy,qz\r\n1,1,2,3,1,0,0,0"), Eigen::Vector3d(1, 2, 3));
    for (const char* bad : {"", "t,x,y\n1,2,3\n", "t,x,y,z,qw,qx,qy,qz\n", "t,x,y,z,qw,qx,qy,qz\n1,2\n", "t,x,y,z,qw,qx,qy,qz\n1,2,inf,3,1,0,0,0\n"}) {
        EXPECT_THROW(last_truth_position(bad), DatasetError) << bad;
    }
}

}  // namespace analyze_dataset_test
}  // namespace reckon::gateway

// `reckon-gateway simulate` run in-process through its CLI11 definition.
#include "gateway/commands/simulate_command.hpp"

#include "common/data/imu_csv.hpp"
#include "common/sim/experiments.hpp"
#include "gateway/analysis/text_file.hpp"
#include "test_db.hpp"

#include "command_runner.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <iostream>
#include <sstream>

namespace reckon::gateway {
namespace simulate_command_test {  // not anonymous: a unity build merges its binary's anonymous namespaces

using testing::Outcome;

Outcome simulate(std::vector<std::string> args) { return testing::run_command<SimulateCommand>("simulate", std::move(args)); }

std::vector<std::string> lines_of(const std::string& text) {
    std::vector<std::string> lines;
    std::istringstream in(text);
    for (std::string l; std::getline(in, l);) lines.push_back(l);
    return lines;
}

std::vector<double> cells_of(const std::string& line) {
    std::vector<double> v;
    std::istringstream in(line);
    for (std::string c; std::getline(in, c, ',');) v.push_back(c.empty() ? NAN : std::stod(c));
    return v;
}

class SimulateCommandTest : public ::testing::Test {
protected:
    std::string path(const std::string& name) const { return (dir.path() / name).string(); }
    testing::TempDir dir;
};

TEST_F(SimulateCommandTest, WritesRunTruthAndShape) {
    const Outcome r = simulate({"--experiment", "square-4", "--output", path("run.csv"), "--truth", path("truth.csv"),
                                "--truth-shape", path("shape.json")});
    ASSERT_EQ(r.status, 0) << r.err;
    const double duration = sim::make_experiment("square-4")->trajectory->duration_s();
    const auto rows = static_cast<std::size_t>(std::floor(duration * 20.0 + 1e-9)) + 1;  // 20 Hz default

    const auto run = lines_of(read_text_file(path("run.csv")));
    ASSERT_EQ(run.size(), rows + 1);
    EXPECT_EQ(run[0], "t,gx,gy,gz,ax,ay,az,mx,my,mz");
    const ImuRecording rec = parse_imu_csv(read_text_file(path("run.csv")));  // what `fuse` reads
    ASSERT_EQ(rec.samples.size(), rows);
    EXPECT_EQ(rec.samples[1].t_s, 0.05);
    for (const auto& s : rec.samples) EXPECT_TRUE(s.mag_uT);  // 100 Hz magnetometer, 20 Hz samples

    const auto truth = lines_of(read_text_file(path("truth.csv")));
    ASSERT_EQ(truth.size(), rows + 1);
    EXPECT_EQ(truth[0], "t,x,y,z,qw,qx,qy,qz");
    const auto first = cells_of(truth[1]), last = cells_of(truth.back());
    ASSERT_EQ(first.size(), 8u);
    EXPECT_EQ(first[0], 0.0);
    EXPECT_NEAR(std::hypot(last[1], last[2]), 0.0, 1e-6);  // a lap closes
    EXPECT_NEAR(std::hypot(std::hypot(last[4], last[5]), std::hypot(last[6], last[7])), 1.0, 1e-6);
    double max_x = 0;
    for (std::size_t i = 1; i < truth.size(); ++i) max_x = std::max(max_x, cells_of(truth[i])[1]);
    EXPECT_NEAR(max_x, 4.0, 1e-6);

    const auto shape = nlohmann::json::parse(read_text_file(path("shape.json")));
    EXPECT_EQ(shape.size(), 2u);
    EXPECT_EQ(shape["length_m"].get<double>(), 16.0);
    EXPECT_EQ(shape["vertices"], nlohmann::json::parse("[[0, 0], [4, 0], [4, 4], [0, 4], [0, 0]]"));
    for (const char* f : {"run.csv.partial", "truth.csv.partial", "shape.json.partial"}) {
        EXPECT_FALSE(std::filesystem::exists(path(f))) << f;
    }
    EXPECT_NE(r.out.find("square-4"), std::string::npos);
}

TEST_F(SimulateCommandTest, GridExperimentsAndCalibrationMotionsHaveTheirShapes) {
    for (const auto& [name, length] : {std::pair{"spiral", 148.0}, std::pair{"squares", 148.0}, std::pair{"calib-mag", 0.0}}) {
        const Outcome r = simulate({"--experiment", name, "--output", path("run.csv"), "--truth-shape", path("shape.json")});
        ASSERT_EQ(r.status, 0) << r.err;
        const auto shape = nlohmann::json::parse(read_text_file(path("shape.json")));
        EXPECT_EQ(shape["length_m"].get<double>(), length) << name;
        EXPECT_EQ(shape["vertices"][0], nlohmann::json::parse("[0, 0]")) << name;
    }
}

TEST_F(SimulateCommandTest, SeedRateErrorsAndMagnetometerRate) {
    auto make = [&](const std::string& file, std::vector<std::string> extra) {
        std::vector<std::string> args{"--experiment", "calib-accel", "--output", path(file)};
        args.insert(args.end(), extra.begin(), extra.end());
        const Outcome r = simulate(args);
        EXPECT_EQ(r.status, 0) << r.err;
        return read_text_file(path(file));
    };
    EXPECT_EQ(make("a.csv", {"--seed", "5"}), make("b.csv", {"--seed", "5"}));
    EXPECT_NE(make("a.csv", {"--seed", "5"}), make("b.csv", {"--seed", "6"}));
    EXPECT_NE(make("a.csv", {"--errors", "datasheet"}), make("b.csv", {"--errors", "calibrated"}));
    EXPECT_EQ(make("a.csv", {}), make("b.csv", {"--errors", "datasheet", "--seed", "1", "--rate", "20"}));  // defaults

    // The ideal sensor at rest, level: exactly gravity up and the earth's field.
    const auto ideal = lines_of(make("i.csv", {"--errors", "ideal"}));
    const auto c = cells_of(ideal[1]);
    ASSERT_EQ(c.size(), 10u);
    EXPECT_EQ(c[1], 0.0);
    EXPECT_EQ(c[6], 9.80665);
    EXPECT_NEAR(c[8], 29.453, 1e-9);

    // 100 Hz samples with the AK8963's 8 Hz mode: 8 rows in 100 carry a reading.
    const auto rows = lines_of(make("m.csv", {"--rate", "100", "--mag-rate", "8"}));
    int with_mag = 0, without = 0;
    for (std::size_t i = 1; i <= 1000; ++i) {
        const bool empty = rows[i].size() >= 3 && rows[i].compare(rows[i].size() - 3, 3, ",,,") == 0;
        (empty ? without : with_mag)++;
    }
    EXPECT_EQ(with_mag, 80);
    EXPECT_EQ(without, 920);
    const ImuRecording rec = parse_imu_csv(read_text_file(path("m.csv")));
    EXPECT_FALSE(rec.samples[1].mag_uT);

    // Ranges: +-2000 deg/s counts are 16.4 LSB per deg/s.
    const auto coarse = lines_of(make("g.csv", {"--gyro-range", "2000", "--accel-range", "16", "--errors", "calibrated"}));
    for (std::size_t i = 1; i < 50; ++i) {
        const double counts = cells_of(coarse[i])[1] / (3.14159265358979323846 / 180.0 / 16.4);
        EXPECT_NEAR(counts, std::round(counts), 1e-4);
    }
}

TEST_F(SimulateCommandTest, UsageErrorsExitTwoAndNameTheFlag) {
    const std::string out = path("run.csv");
    struct Case {
        std::vector<std::string> args;
        std::string expect;
    };
    const Case cases[] = {
        {{"--output", out}, "--experiment is required"},
        {{"--experiment", "circle-4", "--output", out}, "unknown experiment 'circle-4'"},
        {{"--experiment", "circle-4", "--output", out}, "spiral, squares, calib-accel, calib-mag"},
        {{"--experiment", "square-4"}, "--output is required"},
        {{"--experiment", "square-4", "--output", out, "--rate", "10"}, "--rate must be 20..1000"},
        {{"--experiment", "square-4", "--output", out, "--rate", "fast"}, "--rate"},
        {{"--experiment", "square-4", "--output", out, "--rate", "2000"}, "--rate"},
        {{"--experiment", "square-4", "--output", out, "--seed", "-1"}, "--seed"},
        {{"--experiment", "square-4", "--output", out, "--seed", "1.5"}, "--seed"},
        {{"--experiment", "square-4", "--output", out, "--errors", "raw"}, "--errors: unknown error model 'raw'"},
        {{"--experiment", "square-4", "--output", out, "--gyro-range", "300"}, "--gyro-range"},
        {{"--experiment", "square-4", "--output", out, "--accel-range", "3"}, "--accel-range"},
        {{"--experiment", "square-4", "--output", out, "--mag-rate", "50"}, "--mag-rate"},
        {{"--experiment", "square-4", "--output", out, "--mag-env", "steel"}, "--mag-env: unknown environment 'steel'"},
        {{"--experiment", "square-4", "--output", out, "--truth", out}, "--truth must not be the --output file"},
        {{"--experiment", "square-4", "--output", out, "--truth-shape", out}, "--truth-shape must not be the --output"},
    };
    for (const Case& c : cases) {
        const Outcome r = simulate(c.args);
        EXPECT_EQ(r.status, 2) << c.expect << ": " << r.err;
        EXPECT_NE(r.err.find(c.expect), std::string::npos) << r.err;
    }
    EXPECT_FALSE(std::filesystem::exists(out));
}

TEST_F(SimulateCommandTest, MagEnvChangesTheMagnetometerOnlyAndNoneChangesNothing) {
    auto run = [&](const std::string& name, std::vector<std::string> extra) {
        std::vector<std::string> args = {"--experiment", "square-16", "--output", path(name + ".csv"), "--truth",
                                         path(name + ".truth.csv")};
        args.insert(args.end(), extra.begin(), extra.end());
        const Outcome r = simulate(args);
        EXPECT_EQ(r.status, 0) << r.err;
        return r;
    };
    run("default", {});
    run("none", {"--mag-env", "none"});
    const Outcome floor = run("floor", {"--mag-env", "floor"});
    run("scooter", {"--mag-env", "scooter"});
    EXPECT_NE(floor.out.find("mag-env floor"), std::string::npos) << floor.out;
    EXPECT_EQ(read_text_file(path("none.csv")), read_text_file(path("default.csv")));
    const auto plain = lines_of(read_text_file(path("default.csv")));
    for (const char* env : {"floor", "scooter"}) {
        EXPECT_EQ(read_text_file(path(std::string(env) + ".truth.csv")), read_text_file(path("default.truth.csv")));
        const auto lines = lines_of(read_text_file(path(std::string(env) + ".csv")));
        ASSERT_EQ(lines.size(), plain.size());
        double largest_uT = 0.0;
        for (std::size_t i = 1; i < lines.size(); ++i) {
            const auto a = cells_of(plain[i]), b = cells_of(lines[i]);
            ASSERT_EQ(a.size(), 10u);
            ASSERT_EQ(b.size(), 10u);
            for (int k = 0; k < 7; ++k) EXPECT_EQ(a[k], b[k]) << env << " line " << i;  // t, gyro, accelerometer
            largest_uT = std::max(largest_uT, std::hypot(b[7] - a[7], b[8] - a[8], b[9] - a[9]));
        }
        EXPECT_GT(largest_uT, 2.0) << env;  // several uT near the objects
        EXPECT_LT(largest_uT, 40.0) << env;
    }
}

TEST_F(SimulateCommandTest, UnwritableOutputExitsOneAndKeepsOldFiles) {
    { std::ofstream(path("run.csv")) << "previous run\n"; }
    const Outcome r = simulate({"--experiment", "square-4", "--output", path("run.csv"), "--truth",
                                path("no-such-dir/truth.csv")});
    EXPECT_EQ(r.status, 1);
    EXPECT_NE(r.err.find("--truth"), std::string::npos) << r.err;
    EXPECT_EQ(read_text_file(path("run.csv")), "previous run\n");
    EXPECT_FALSE(std::filesystem::exists(path("run.csv.partial")));
}

TEST_F(SimulateCommandTest, ListShowsEveryExperimentWithItsLength) {
    const Outcome r = simulate({"--list"});
    ASSERT_EQ(r.status, 0);
    for (const auto& name : sim::all_experiment_names()) EXPECT_NE(r.out.find(name), std::string::npos) << name;
    EXPECT_NE(r.out.find("148.0"), std::string::npos);
}

}  // namespace simulate_command_test
}  // namespace reckon::gateway

// `reckon-gateway navigate` run in-process through its CLI11 definition, on a simulated run.
#include "gateway/commands/navigate_command.hpp"

#include "common/calib/calibration_json.hpp"
#include "common/data/imu_csv.hpp"
#include "common/math/quaternion.hpp"
#include "gateway/analysis/text_file.hpp"
#include "gateway/commands/simulate_command.hpp"
#include "test_db.hpp"

#include "command_runner.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <charconv>
#include <fstream>
#include <iostream>
#include <numbers>
#include <sstream>

namespace reckon::gateway {
namespace {

using testing::Outcome;
using testing::run_command;

Outcome navigate(std::vector<std::string> args) { return run_command<NavigateCommand>("navigate", std::move(args)); }

struct TrackRow {
    double t, x, y, z, vx, vy, vz, qw, qx, qy, qz;
    int stationary;
};

std::vector<TrackRow> read_track(const std::string& file) {
    std::istringstream in(read_text_file(file));
    std::string line;
    std::getline(in, line);
    EXPECT_EQ(line, "t,x,y,z,vx,vy,vz,qw,qx,qy,qz,stationary");
    std::vector<TrackRow> rows;
    while (std::getline(in, line)) {
        TrackRow r{};
        double* cells[] = {&r.t, &r.x, &r.y, &r.z, &r.vx, &r.vy, &r.vz, &r.qw, &r.qx, &r.qy, &r.qz};
        const char* p = line.data();
        const char* end = line.data() + line.size();
        for (double* c : cells) {
            const auto res = std::from_chars(p, end, *c);
            EXPECT_EQ(res.ec, std::errc{}) << line;
            p = res.ptr + 1;
        }
        r.stationary = std::atoi(p);
        rows.push_back(r);
    }
    return rows;
}

class NavigateCommandTest : public ::testing::Test {
protected:
    void SetUp() override {
        run_csv = (dir.path() / "run.csv").string();
        const Outcome sim = run_command<SimulateCommand>("simulate", {"--experiment", "square-4", "--seed", "3",
                                                                      "--errors", "calibrated", "--output", run_csv});
        ASSERT_EQ(sim.status, 0) << sim.err;
    }
    std::string path(const std::string& name) const { return (dir.path() / name).string(); }
    std::string write(const std::string& name, const std::string& text) {
        std::ofstream(path(name)) << text;
        return path(name);
    }
    testing::TempDir dir;
    std::string run_csv;
};

TEST_F(NavigateCommandTest, WritesOneRowPerSampleAndClosesTheSquare) {
    const Outcome r = navigate({"--input", run_csv, "--output", path("track.csv")});
    ASSERT_EQ(r.status, 0) << r.err;
    const ImuRecording rec = parse_imu_csv(read_text_file(run_csv));
    const std::vector<TrackRow> track = read_track(path("track.csv"));
    ASSERT_EQ(track.size(), rec.samples.size());
    EXPECT_EQ(track.front().t, rec.samples.front().t_s);
    EXPECT_EQ(track.back().t, rec.samples.back().t_s);
    EXPECT_EQ(track.front().x, 0.0);
    // A 4 m square pushed round and back to its start, stopping at the corners.
    EXPECT_LT(std::hypot(track.back().x, track.back().y), 0.3);
    double far = 0.0;
    for (const TrackRow& row : track) far = std::max(far, std::hypot(row.x, row.y));
    EXPECT_NEAR(far, 4.0 * std::sqrt(2.0), 0.4);
    const auto stops = std::count_if(track.begin(), track.end(), [](const TrackRow& row) { return row.stationary == 1; });
    EXPECT_GT(stops, 0);
    EXPECT_LT(stops, static_cast<long>(track.size()));
    for (const TrackRow& row : track) {
        EXPECT_NEAR(row.qw * row.qw + row.qx * row.qx + row.qy * row.qy + row.qz * row.qz, 1.0, 1e-9);
    }
}

TEST_F(NavigateCommandTest, MountingUndoesARotatedSensor) {
    // The same run from a sensor mounted turned 90 deg about z and upside down about x: told
    // the mounting, navigate must find the same track.
    const Eigen::Quaterniond sensor_to_vehicle = from_euler_zyx({std::numbers::pi, 0.0, std::numbers::pi / 2});
    ImuRecording rec = parse_imu_csv(read_text_file(run_csv));
    std::ostringstream csv;
    csv << "t,gx,gy,gz,ax,ay,az,mx,my,mz\n";
    csv.precision(17);
    for (const ImuSample& s : rec.samples) {
        const Eigen::Vector3d g = sensor_to_vehicle.conjugate() * s.gyro_rads;
        const Eigen::Vector3d a = sensor_to_vehicle.conjugate() * s.acc_mps2;
        csv << s.t_s << "," << g.x() << "," << g.y() << "," << g.z() << "," << a.x() << "," << a.y() << "," << a.z();
        if (s.mag_uT) {
            const Eigen::Vector3d m = sensor_to_vehicle.conjugate() * *s.mag_uT;
            csv << "," << m.x() << "," << m.y() << "," << m.z() << "\n";
        } else {
            csv << ",,,\n";
        }
    }
    const std::string rotated = write("rotated.csv", csv.str());
    ASSERT_EQ(navigate({"--input", run_csv, "--output", path("a.csv")}).status, 0);
    const Outcome r = navigate({"--input", rotated, "--mounting", "180,0,90", "--output", path("b.csv")});
    ASSERT_EQ(r.status, 0) << r.err;
    const auto a = read_track(path("a.csv"));
    const auto b = read_track(path("b.csv"));
    ASSERT_EQ(a.size(), b.size());
    double worst = 0.0;
    for (std::size_t i = 0; i < a.size(); ++i) worst = std::max(worst, std::hypot(a[i].x - b[i].x, a[i].y - b[i].y));
    EXPECT_LT(worst, 0.05);
    // Without the mounting the upside-down sensor does not give the same track.
    ASSERT_EQ(navigate({"--input", rotated, "--output", path("c.csv")}).status, 0);
    const auto c = read_track(path("c.csv"));
    double off = 0.0;
    for (std::size_t i = 0; i < a.size(); ++i) off = std::max(off, std::hypot(a[i].x - c[i].x, a[i].y - c[i].y));
    EXPECT_GT(off, 1.0);
}

TEST_F(NavigateCommandTest, EveryPipelineVehicleAndNoMagRuns) {
    for (const char* nav : {"strapdown", "thesis"}) {
        for (const char* vehicle : {"board", "foot", "free"}) {
            const Outcome r = navigate({"--input", run_csv, "--nav", nav, "--vehicle", vehicle, "--algorithm",
                                        "mahony", "--no-mag", "--output", path("t.csv")});
            ASSERT_EQ(r.status, 0) << nav << " " << vehicle << ": " << r.err;
            const auto track = read_track(path("t.csv"));
            ASSERT_FALSE(track.empty());
            for (const TrackRow& row : track) ASSERT_TRUE(std::isfinite(row.x) && std::isfinite(row.y));
        }
    }
}

TEST_F(NavigateCommandTest, BiasFromChoosesTheRestsTheGyroBiasComesFrom) {
    // Which rests give the gyro bias reaches the pipeline: the foot's default is the leading and
    // trailing rests, the board's the starting rest alone (the accuracy of each is pinned in
    // tests/common/real_walks_test.cpp and gyro_bias_from_rests_test.cpp).
    const auto track = [&](std::vector<std::string> extra) {
        std::vector<std::string> args = {"--input", run_csv, "--no-mag", "--output", path("t.csv")};
        args.insert(args.end(), extra.begin(), extra.end());
        const Outcome r = navigate(args);
        EXPECT_EQ(r.status, 0) << r.err;
        return read_track(path("t.csv"));
    };
    const auto same = [](const std::vector<TrackRow>& a, const std::vector<TrackRow>& b) {
        if (a.size() != b.size()) return false;
        for (std::size_t i = 0; i < a.size(); ++i) {
            if (a[i].x != b[i].x || a[i].y != b[i].y || a[i].qz != b[i].qz) return false;
        }
        return true;
    };
    const auto foot_default = track({"--vehicle", "foot"});
    EXPECT_TRUE(same(foot_default, track({"--vehicle", "foot", "--bias-from", "rests"})));
    EXPECT_FALSE(same(foot_default, track({"--vehicle", "foot", "--bias-from", "start"})));
    const auto board_default = track({});
    EXPECT_TRUE(same(board_default, track({"--bias-from", "start"})));
    EXPECT_FALSE(same(board_default, track({"--bias-from", "rests"})));
}

TEST_F(NavigateCommandTest, NoMagStartsWithHeadingZero) {
    const Outcome r = navigate({"--input", run_csv, "--no-mag", "--output", path("t.csv")});
    ASSERT_EQ(r.status, 0) << r.err;
    const auto track = read_track(path("t.csv"));
    const Eigen::Quaterniond q0(track.front().qw, track.front().qx, track.front().qy, track.front().qz);
    EXPECT_NEAR(to_euler_zyx(q0).yaw_rad, 0.0, 1e-6);
}

TEST_F(NavigateCommandTest, AppliesACalibrationFile) {
    // A calibration that claims a 15 uT hard iron along x turns the magnetic heading (a gyro
    // bias would not do: the pipeline learns that at the first rest by itself).
    Calibration calibration;
    calibration.mag = MagCalibration{};
    calibration.mag->hard_iron_uT = Eigen::Vector3d(15, 0, 0);
    calibration.mag->fit.method = "ellipsoid";
    calibration.mag->fit.samples = 100;
    nlohmann::json j;
    to_json(j, calibration);
    const std::string cal = write("cal.json", j.dump());
    ASSERT_EQ(navigate({"--input", run_csv, "--output", path("a.csv")}).status, 0);
    const Outcome r = navigate({"--input", run_csv, "--calibration", cal, "--output", path("b.csv")});
    ASSERT_EQ(r.status, 0) << r.err;
    const auto a = read_track(path("a.csv"));
    const auto b = read_track(path("b.csv"));
    EXPECT_GT(std::hypot(a.back().x - b.back().x, a.back().y - b.back().y), 0.5);
}

TEST_F(NavigateCommandTest, UsageErrorsExitTwoNamingTheFlag) {
    const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
        {{"--output", path("t.csv")}, "--input"},
        {{"--input", run_csv}, "--output"},
        {{"--input", run_csv, "--output", path("t.csv"), "--algorithm", "kalmanish"}, "kalmanish"},
        {{"--input", run_csv, "--output", path("t.csv"), "--nav", "inertial"}, "--nav"},
        {{"--input", run_csv, "--output", path("t.csv"), "--vehicle", "car"}, "--vehicle"},
        {{"--input", run_csv, "--output", path("t.csv"), "--mounting", "0,90"}, "--mounting"},
        {{"--input", run_csv, "--output", path("t.csv"), "--mounting", "0,x,90"}, "--mounting"},
        {{"--input", run_csv, "--output", path("t.csv"), "--algorithm", "famc", "--no-mag"}, "magnetometer"},
        {{"--input", run_csv, "--output", run_csv}, "--output"},
        {{"--input", run_csv, "--output", path("t.csv"), "--bias-from", "end"}, "--bias-from"},
    };
    for (const auto& [args, needle] : cases) {
        const Outcome r = navigate(args);
        EXPECT_EQ(r.status, 2) << needle;
        EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
    }
    EXPECT_FALSE(std::filesystem::exists(path("t.csv")));
}

TEST_F(NavigateCommandTest, InputErrorsExitOneAndKeepAnEarlierOutput) {
    const std::string out = write("t.csv", "precious\n");
    Outcome r = navigate({"--input", path("missing.csv"), "--output", out});
    EXPECT_EQ(r.status, 1);
    EXPECT_NE(r.err.find("missing.csv"), std::string::npos) << r.err;
    r = navigate({"--input", write("bad.csv", "t,gx,gy,gz,ax,ay,az,mx,my,mz\n0,0,0,0,0,0,9.8,1,2,3\n0.05,0,zero,0,0,0,9.8,1,2,3\n"),
                  "--output", out});
    EXPECT_EQ(r.status, 1);
    EXPECT_NE(r.err.find("line 3"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("gy"), std::string::npos) << r.err;
    r = navigate({"--input", write("backwards.csv", "t,gx,gy,gz,ax,ay,az,mx,my,mz\n1,0,0,0,0,0,9.8,,,\n0.5,0,0,0,0,0,9.8,,,\n"),
                  "--output", out});
    EXPECT_EQ(r.status, 1);
    EXPECT_NE(r.err.find("line 3"), std::string::npos) << r.err;
    r = navigate({"--input", run_csv, "--calibration", write("cal.json", R"({"format": "reckon-calibration", "version": 9})"),
                  "--output", out});
    EXPECT_EQ(r.status, 1);
    EXPECT_NE(r.err.find("--calibration"), std::string::npos) << r.err;
    r = navigate({"--input", write("empty.csv", "t,gx,gy,gz,ax,ay,az,mx,my,mz\n"), "--output", out});
    EXPECT_EQ(r.status, 1);
    EXPECT_NE(r.err.find("no data rows"), std::string::npos) << r.err;
    EXPECT_EQ(read_text_file(out), "precious\n");
    EXPECT_FALSE(std::filesystem::exists(out + ".partial"));
}

}  // namespace
}  // namespace reckon::gateway

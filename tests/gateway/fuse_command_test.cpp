// `reckon-gateway fuse` run in-process through its CLI11 definition, on small CSVs made here.
#include "gateway/commands/fuse_command.hpp"

#include "common/data/imu_csv.hpp"
#include "common/math/quaternion.hpp"
#include "gateway/analysis/text_file.hpp"
#include "test_db.hpp"

#include "command_runner.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <iostream>
#include <sstream>

namespace reckon::gateway {
namespace {

using testing::Outcome;

Outcome fuse(std::vector<std::string> args) { return testing::run_command<FuseCommand>("fuse", std::move(args)); }

// A level sensor turning about z at 10 deg/s for 20 s, 50 Hz, with truth and every other
// magnetometer cell empty (a slower magnetometer).
std::string turning_csv(bool with_truth) {
    std::ostringstream s;
    s << "t,gx,gy,gz,ax,ay,az,mx,my,mz" << (with_truth ? ",qw_true,qx_true,qy_true,qz_true,eval" : "") << ",extra\n";
    const Eigen::Vector3d field(0.0, 29.453, -28.176);
    const double rate = 10.0 * 3.14159265358979 / 180.0;
    for (int i = 0; i < 1000; ++i) {
        const double t = i * 0.02;
        const Eigen::Quaterniond q = rotation_about_z(rate * t);
        const Eigen::Vector3d m = q.conjugate() * field;
        s << t << ",0,0," << rate << ",0,0,9.81,";
        if (i % 2 == 0) s << m.x() << "," << m.y() << "," << m.z();
        else s << ",,";
        if (with_truth) s << "," << q.w() << "," << q.x() << "," << q.y() << "," << q.z() << "," << (i >= 100 ? 1 : 0);
        s << ",ignored\n";
    }
    return s.str();
}

class FuseCommandTest : public ::testing::Test {
protected:
    std::string write(const std::string& name, const std::string& text) {
        const auto p = dir.path() / name;
        std::ofstream(p) << text;
        return p.string();
    }
    testing::TempDir dir;
};

TEST_F(FuseCommandTest, OneAlgorithmWritesOneRowPerInputRow) {
    const std::string in = write("in.csv", turning_csv(false));
    const std::string out = (dir.path() / "q.csv").string();
    const Outcome r = fuse({"--algorithm", "madgwick", "--input", in, "--output", out});
    ASSERT_EQ(r.status, 0) << r.err;
    const std::string text = read_text_file(out);
    EXPECT_EQ(text.substr(0, text.find('\n')), "t,qw,qx,qy,qz");
    EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1001);
    EXPECT_FALSE(std::filesystem::exists(out + ".partial"));
}

TEST_F(FuseCommandTest, AllAddsTheAlgorithmColumnAndScoreRanks) {
    const std::string in = write("in.csv", turning_csv(true));
    const std::string out = (dir.path() / "q.csv").string();
    const Outcome r = fuse({"--algorithm", "all", "--input", in, "--output", out, "--score"});
    ASSERT_EQ(r.status, 0) << r.err;
    const std::string text = read_text_file(out);
    EXPECT_EQ(text.substr(0, text.find('\n')), "t,qw,qx,qy,qz,algorithm");
    EXPECT_NE(text.find(",madgwick\n"), std::string::npos);
    EXPECT_NE(r.out.find("total_deg"), std::string::npos);
    EXPECT_NE(r.out.find("madgwick"), std::string::npos);
    EXPECT_NE(r.out.find(" 900\n"), std::string::npos);  // eval = 1 on 900 rows
}

TEST_F(FuseCommandTest, ScoreOfAGoodFilterIsSmall) {
    const std::string in = write("in.csv", turning_csv(true));
    const Outcome r = fuse({"--algorithm", "madgwick", "--input", in, "--output", (dir.path() / "q.csv").string(), "--score"});
    ASSERT_EQ(r.status, 0) << r.err;
    std::istringstream lines(r.out);
    std::string header, name;
    double total = 99;
    std::getline(lines, header);
    lines >> name >> total;
    EXPECT_EQ(name, "madgwick");
    EXPECT_LT(total, 1.0);
}

TEST_F(FuseCommandTest, RateAndParamsAreApplied) {
    const std::string in = write("in.csv", turning_csv(false));
    const std::string a = (dir.path() / "a.csv").string(), b = (dir.path() / "b.csv").string();
    ASSERT_EQ(fuse({"--algorithm", "madgwick", "--input", in, "--output", a}).status, 0);
    ASSERT_EQ(fuse({"--algorithm", "madgwick", "--param", "gain=0.5", "--rate", "100", "--input", in, "--output", b}).status, 0);
    EXPECT_NE(read_text_file(a), read_text_file(b));
}

TEST_F(FuseCommandTest, UsageErrorsExitTwoAndNameTheFlag) {
    const std::string in = write("in.csv", turning_csv(false));
    const std::string out = (dir.path() / "q.csv").string();
    struct Case {
        std::vector<std::string> args;
        std::string expect;
    };
    const Case cases[] = {
        {{"--algorithm", "kalman9000", "--input", in, "--output", out}, "unknown algorithm 'kalman9000'"},
        {{"--algorithm", "madgwick", "--param", "gian=1", "--input", in, "--output", out}, "'gian'"},
        {{"--algorithm", "madgwick", "--param", "gain=fast", "--input", in, "--output", out}, "not a number"},
        {{"--algorithm", "madgwick", "--param", "gain", "--input", in, "--output", out}, "expected key=value"},
        {{"--algorithm", "madgwick", "--param", "gain=-3", "--input", in, "--output", out}, "must be within"},
        {{"--algorithm", "all", "--param", "gain=0.1", "--input", in, "--output", out}, "ALGORITHM.KEY"},
        {{"--algorithm", "madgwick", "--rate", "-5", "--input", in, "--output", out}, "--rate"},
        {{"--algorithm", "madgwick", "--output", out}, "--input"},
        {{"--algorithm", "madgwick", "--input", in}, "--output"},
        {{"--input", in, "--output", out}, "--algorithm"},
        {{"--algorithm", "madgwick", "--input", in, "--output", in}, "must not be the --input"},
    };
    for (const Case& c : cases) {
        const Outcome r = fuse(c.args);
        EXPECT_EQ(r.status, 2) << c.expect << ": " << r.err;
        EXPECT_NE(r.err.find(c.expect), std::string::npos) << r.err;
    }
    EXPECT_FALSE(std::filesystem::exists(out));
}

// turning_csv with a magnet beside the sensor from 12 s to 16 s: 60 uT along body x. (reckon
// learns its first reference field over 5 s of readings; with a reading on every other row its
// detector counts the rows' 0.02 s, so the reference exists from 10 s on.)
std::string turning_csv_with_magnet() {
    std::istringstream in(turning_csv(false));
    std::ostringstream out;
    std::string line;
    std::getline(in, line);
    out << line << "\n";
    while (std::getline(in, line)) {
        std::vector<std::string> cells;
        std::stringstream ss(line);
        for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
        const double t = std::stod(cells[0]);
        if (!cells[7].empty() && t >= 12.0 && t < 16.0) cells[7] = std::to_string(std::stod(cells[7]) + 60.0);
        for (std::size_t i = 0; i < cells.size(); ++i) out << (i ? "," : "") << cells[i];
        out << "\n";
    }
    return out.str();
}

// Rows of a fuse --output as cells.
std::vector<std::vector<std::string>> csv_rows(const std::string& text) {
    std::vector<std::vector<std::string>> rows;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) {
        std::vector<std::string> cells;
        std::stringstream ss(line);
        for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
        rows.push_back(cells);
    }
    return rows;
}

TEST_F(FuseCommandTest, DiagnosticsAddsTheMagRejectedColumnAfterTheOthers) {
    const std::string in = write("in.csv", turning_csv_with_magnet());
    const std::string plain = (dir.path() / "plain.csv").string(), diag = (dir.path() / "diag.csv").string();
    const Outcome p = fuse({"--algorithm", "reckon", "--input", in, "--output", plain});
    ASSERT_EQ(p.status, 0) << p.err;
    EXPECT_EQ(p.err.find("mag_rejected"), std::string::npos) << "no summary without --diagnostics";
    const Outcome d = fuse({"--algorithm", "reckon", "--input", in, "--output", diag, "--diagnostics"});
    ASSERT_EQ(d.status, 0) << d.err;
    const auto a = csv_rows(read_text_file(plain)), b = csv_rows(read_text_file(diag));
    ASSERT_EQ(a.size(), 1001u);
    ASSERT_EQ(b.size(), a.size());
    EXPECT_EQ(read_text_file(plain).substr(0, 14), "t,qw,qx,qy,qz\n");
    EXPECT_EQ(b[0], (std::vector<std::string>{"t", "qw", "qx", "qy", "qz", "mag_rejected"}));
    std::size_t rejected = 0, rejected_with_magnet = 0, readings_with_magnet = 0;
    for (std::size_t i = 1; i < a.size(); ++i) {
        // Every existing column as it was, in its order; the new one last.
        ASSERT_EQ(std::vector<std::string>(b[i].begin(), b[i].end() - 1), a[i]) << "row " << i;
        const std::string& r = b[i].back();
        ASSERT_TRUE(r == "0" || r == "1") << r;
        const double t = std::stod(a[i][0]);
        const bool reading = (i - 1) % 2 == 0;  // every other row has a magnetometer reading
        if (!reading) {
            EXPECT_EQ(r, "0") << "row " << i << ": no reading, nothing rejected";
        }
        if (r == "1") ++rejected;
        if (t < 12.0 || t >= 16.5) {
            EXPECT_EQ(r, "0") << "t " << t;
        }
        if (reading && t >= 12.5 && t < 16.0) {
            ++readings_with_magnet;
            rejected_with_magnet += r == "1";
        }
    }
    EXPECT_EQ(rejected_with_magnet, readings_with_magnet);
    // The summary on stderr, stdout left to --score.
    EXPECT_NE(d.err.find("reckon: mag_rejected " + std::to_string(rejected) + " of 500 samples with a magnetometer reading"),
              std::string::npos)
        << d.err;
    EXPECT_TRUE(d.out.empty()) << d.out;
}

TEST_F(FuseCommandTest, DiagnosticsWithAllAndScoreKeepsTheAlgorithmColumnFirst) {
    const std::string in = write("in.csv", turning_csv(true));
    const std::string out = (dir.path() / "q.csv").string();
    const Outcome r = fuse({"--algorithm", "all", "--input", in, "--output", out, "--score", "--diagnostics"});
    ASSERT_EQ(r.status, 0) << r.err;
    const auto rows = csv_rows(read_text_file(out));
    EXPECT_EQ(rows[0], (std::vector<std::string>{"t", "qw", "qx", "qy", "qz", "algorithm", "mag_rejected"}));
    bool angular_rate_seen = false;
    for (std::size_t i = 1; i < rows.size(); ++i) {
        ASSERT_EQ(rows[i].size(), 7u);
        if (rows[i][5] == "angular-rate") {
            angular_rate_seen = true;
            ASSERT_EQ(rows[i][6], "0") << "angular-rate never uses the magnetometer, so never rejects it";
        }
    }
    EXPECT_TRUE(angular_rate_seen);
    EXPECT_NE(r.err.find("angular-rate: mag_rejected 0 (does not use the magnetometer)"), std::string::npos) << r.err;
    EXPECT_NE(r.out.find("total_deg"), std::string::npos);
}

// A level sensor at rest, rolled 30 deg, pitched -20 deg and facing 120 deg from east: neither
// level nor north, the start the identity got 100+ degrees wrong.
std::string tilted_rest_csv() {
    std::ostringstream s;
    s << "t,gx,gy,gz,ax,ay,az,mx,my,mz,qw_true,qx_true,qy_true,qz_true,eval\n";
    const Eigen::Vector3d field(0.0, 29.453, -28.176);
    const Eigen::Quaterniond q = from_euler_zyx({30.0 * 3.14159265358979 / 180.0, -20.0 * 3.14159265358979 / 180.0,
                                                 120.0 * 3.14159265358979 / 180.0});
    const Eigen::Vector3d a = q.conjugate() * Eigen::Vector3d(0.0, 0.0, 9.81), m = q.conjugate() * field;
    s.precision(10);
    for (int i = 0; i < 100; ++i) {
        s << i * 0.01 << ",0,0,0," << a.x() << "," << a.y() << "," << a.z() << "," << m.x() << "," << m.y() << "," << m.z()
          << "," << q.w() << "," << q.x() << "," << q.y() << "," << q.z() << ",1\n";
    }
    return s.str();
}

Eigen::Quaterniond first_output(const std::string& file) {
    const auto rows = csv_rows(read_text_file(file));
    return Eigen::Quaterniond(std::stod(rows.at(1).at(1)), std::stod(rows[1][2]), std::stod(rows[1][3]), std::stod(rows[1][4]));
}

TEST_F(FuseCommandTest, AngularRateStartsFromTheFirstSampleOrFromQ0) {
    const std::string in = write("in.csv", tilted_rest_csv());
    const std::string out = (dir.path() / "q.csv").string();
    Outcome r = fuse({"--algorithm", "angular-rate", "--input", in, "--output", out, "--score"});
    ASSERT_EQ(r.status, 0) << r.err;
    const Eigen::Quaterniond truth = from_euler_zyx({30.0 * 3.14159265358979 / 180.0, -20.0 * 3.14159265358979 / 180.0,
                                                     120.0 * 3.14159265358979 / 180.0});
    EXPECT_LT(angular_distance_rad(first_output(out), truth) * 180.0 / 3.14159265358979, 1.0);

    // q0 given, not normalised: honoured, normalised, with the algorithm's name too.
    for (const std::string param : {"q0=2,0,0,2", "angular-rate.q0=2,0,0,2"}) {
        r = fuse({"--algorithm", "angular-rate", "--param", param, "--input", in, "--output", out});
        ASSERT_EQ(r.status, 0) << r.err;
        const Eigen::Quaterniond q = first_output(out);
        EXPECT_NEAR(q.w(), std::sqrt(0.5), 1e-8) << param;
        EXPECT_NEAR(q.z(), std::sqrt(0.5), 1e-8) << param;
        EXPECT_NEAR(q.x(), 0.0, 1e-12);
        EXPECT_NEAR(q.y(), 0.0, 1e-12);
    }
    r = fuse({"--algorithm", "all", "--param", "angular-rate.q0=0,1,0,0", "--input", in, "--output", out});
    ASSERT_EQ(r.status, 0) << r.err;
}

TEST_F(FuseCommandTest, BadQ0IsRefusedWithAClearError) {
    const std::string in = write("in.csv", tilted_rest_csv());
    const std::string out = (dir.path() / "q.csv").string();
    for (const std::string bad : {"q0=0,0,0,0", "q0=1,0,0", "q0=1,0,0,0,0", "q0=1,0,0,nan", "q0=inf,0,0,0", "q0=a,b,c,d",
                                  "q0=", "q0=1,0,,0", "q0=1e-300,0,0,0", "q0=1,0,0,0,", "q0=1 ,0,0,0"}) {
        const Outcome r = fuse({"--algorithm", "angular-rate", "--param", bad, "--input", in, "--output", out});
        EXPECT_EQ(r.status, 2) << bad << ": " << r.err;
        EXPECT_NE(r.err.find("q0 must be four finite numbers w,x,y,z, not all zero"), std::string::npos) << bad << ": " << r.err;
    }
    const Outcome r = fuse({"--algorithm", "all", "--param", "q0=1,0,0,0", "--input", in, "--output", out});
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.err.find("ALGORITHM.q0"), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(out));
}

TEST_F(FuseCommandTest, MalformedCsvNamesLineAndColumnAndKeepsOldOutput) {
    const std::string out = write("q.csv", "previous good output\n");
    struct Case {
        std::string csv, expect;
    };
    const Case cases[] = {
        {"t,gx,gy,gz,ax,ay,az,mx,my\n", "column 'mz': missing column"},
        {"t,gx,gy,gz,ax,ay,az,mx,my,mz\n0,0,0,0,0,0,9.8,1,2,3\n0.1,0,0,zz,0,0,9.8,1,2,3\n", "line 3, column 'gz': 'zz'"},
        {"t,gx,gy,gz,ax,ay,az,mx,my,mz\n1,0,0,0,0,0,9.8,1,2,3\n0.5,0,0,0,0,0,9.8,1,2,3\n", "line 3, column 't': time goes backwards"},
        {"t,gx,gy,gz,ax,ay,az,mx,my,mz\n0,0,0,0,0,0,9.8,1,,3\n", "line 2, column 'my'"},
        {"t,gx,gy,gz,ax,ay,az,mx,my,mz\n0,0,0\n", "line 2, column 'gz': row has 3 cells"},
        {"", "empty file"},
        {"t,gx,gy,gz,ax,ay,az,mx,my,mz\n", "no data rows"},
    };
    for (const Case& c : cases) {
        const Outcome r = fuse({"--algorithm", "madgwick", "--input", write("bad.csv", c.csv), "--output", out});
        EXPECT_EQ(r.status, 1) << c.expect;
        EXPECT_NE(r.err.find(c.expect), std::string::npos) << r.err;
    }
    EXPECT_EQ(read_text_file(out), "previous good output\n");
    const Outcome missing = fuse({"--algorithm", "madgwick", "--input", (dir.path() / "nope.csv").string(), "--output", out});
    EXPECT_EQ(missing.status, 1);
    EXPECT_NE(missing.err.find("nope.csv"), std::string::npos);
}

TEST_F(FuseCommandTest, RepeatedTimesAreAllowedAndScoreNeedsTruth) {
    const std::string in = write("in.csv", "t,gx,gy,gz,ax,ay,az,mx,my,mz\n0,0,0,0,0,0,9.8,,,\n0,0,0,0,0,0,9.8,,,\n0.01,0,0,0,0,0,9.8,,,\n");
    const std::string out = (dir.path() / "q.csv").string();
    EXPECT_EQ(fuse({"--algorithm", "madgwick", "--input", in, "--output", out}).status, 0);
    const Outcome r = fuse({"--algorithm", "madgwick", "--input", in, "--output", out, "--score"});
    EXPECT_EQ(r.status, 1);
    EXPECT_NE(r.err.find("qw_true"), std::string::npos);
}

TEST_F(FuseCommandTest, ListShowsEveryAlgorithmWithParameters) {
    const Outcome r = fuse({"--list"});
    ASSERT_EQ(r.status, 0);
    EXPECT_NE(r.out.find("madgwick"), std::string::npos);
    EXPECT_NE(r.out.find("gain=0.041 [0.033] rad/s"), std::string::npos);
}

}  // namespace
}  // namespace reckon::gateway

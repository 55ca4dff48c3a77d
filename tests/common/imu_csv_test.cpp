// parse_imu_csv on small texts: what it reads, and what it refuses (naming line and column) of a
// file that may be corrupt or hostile; and every recording the project uses still parses.
#include "common/data/imu_csv.hpp"

#include "gateway/analysis/text_file.hpp"
#include "tests/support/test_data.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

namespace reckon {
namespace {

constexpr const char* kHeader = "t,gx,gy,gz,ax,ay,az,mx,my,mz\n";
constexpr const char* kRow = "0.01,0.1,0.2,0.3,0,0,9.81,20,0,-40\n";

// The refusal of `text`; line 0 and "accepted" when it parses.
CsvError refusal(const std::string& text) {
    try {
        parse_imu_csv(text);
    } catch (const CsvError& e) {
        return e;
    }
    return CsvError(0, "", "accepted");
}

std::string message(const std::string& text) { return refusal(text).what(); }

TEST(ImuCsv, ReadsColumnsInAnyOrderWithTruthEvalAndPosition) {
    const ImuRecording rec = parse_imu_csv(
        "az,t,gx,gy,gz,ax,ay,mx,my,mz,qw_true,qx_true,qy_true,qz_true,eval,x_true,y_true,z_true,extra\n"
        "9.8,0,0.1,0,0,0,0,,,,1,0,0,0,1,1.5,-2,0.25,x\n"
        "9.7,0.01,0,0,0,0,0,1,2,3,,,,,0,nan,nan,nan,y\n");
    ASSERT_EQ(rec.samples.size(), 2u);
    EXPECT_EQ(rec.samples[0].acc_mps2.z(), 9.8);
    EXPECT_EQ(rec.samples[0].gyro_rads.x(), 0.1);
    EXPECT_FALSE(rec.samples[0].mag_uT);
    EXPECT_EQ(*rec.samples[1].mag_uT, Eigen::Vector3d(1, 2, 3));
    ASSERT_EQ(rec.truth.size(), 2u);
    EXPECT_TRUE(rec.truth[0]);
    EXPECT_FALSE(rec.truth[1]);
    EXPECT_EQ(rec.eval, (std::vector<bool>{true, false}));
    ASSERT_EQ(rec.position_truth.size(), 2u);
    EXPECT_EQ(*rec.position_truth[0], Eigen::Vector3d(1.5, -2, 0.25));
    EXPECT_FALSE(rec.position_truth[1]);  // BROAD's occluded markers: "nan" in a truth column
}

TEST(ImuCsv, AcceptsAUtf8ByteOrderMarkAndCrlfLines) {
    const ImuRecording rec = parse_imu_csv("\xEF\xBB\xBFt,gx,gy,gz,ax,ay,az,mx,my,mz\r\n0,0,0,0,0,0,9.8,,,\r\n\r\n1,0,0,0,0,0,9.8,,,\r\n");
    ASSERT_EQ(rec.samples.size(), 2u);
    EXPECT_EQ(rec.samples[1].t_s, 1.0);
    // Only at the start of the file: elsewhere it is part of a cell.
    EXPECT_NE(message(std::string(kHeader) + "\xEF\xBB\xBF" + kRow).find("line 2, column 't'"), std::string::npos);
}

TEST(ImuCsv, RefusesReadingsBeyondTheChipsFullScaleNamingLineAndColumn) {
    const std::string gx_huge = message(std::string(kHeader) + kRow + "0.02,1e300,0,0,0,0,9.8,,,\n");
    EXPECT_NE(gx_huge.find("line 3, column 'gx': '1e300' is out of range"), std::string::npos) << gx_huge;
    // Just inside and just outside each bound: ±2000 °/s, ±16 g, ±4912 µT, each with 10 %.
    struct Case {
        const char* row;
        const char* column;  // "" when the row is accepted
    };
    const Case cases[] = {
        {"0,38.3,0,0,0,0,9.8,,,", ""},
        {"0,0,0,-38.5,0,0,9.8,,,", "gz"},
        {"0,0,0,0,172.5,0,9.8,,,", ""},
        {"0,0,0,0,0,-172.7,9.8,,,", "ay"},
        {"0,0,0,0,0,0,9.8,5400,0,0", ""},
        {"0,0,0,0,0,0,9.8,0,0,-5410", "mz"},
        {"1e9,0,0,0,0,0,9.8,,,", ""},  // Unix-epoch seconds
        {"1.7e12,0,0,0,0,0,9.8,,,", "t"},  // epoch milliseconds written as seconds
    };
    for (const Case& c : cases) {
        const CsvError e = refusal(std::string(kHeader) + c.row + "\n");
        if (*c.column == '\0') {
            EXPECT_EQ(e.line(), 0u) << c.row << ": " << e.what();
        } else {
            EXPECT_EQ(e.line(), 2u) << c.row << ": " << e.what();
            EXPECT_EQ(e.column(), c.column) << c.row << ": " << e.what();
        }
    }
}

TEST(ImuCsv, RefusesNonFiniteReadingsAndTruth) {
    for (const char* cell : {"nan", "inf", "-inf", "infinity", "1e400"}) {
        const CsvError e = refusal(std::string(kHeader) + "0,0," + cell + ",0,0,0,9.8,,,\n");
        EXPECT_EQ(e.line(), 2u) << cell;
        EXPECT_EQ(e.column(), "gy") << cell;
        EXPECT_NE(std::string(e.what()).find("not a finite number"), std::string::npos) << e.what();
    }
    const std::string truth_header = "t,gx,gy,gz,ax,ay,az,mx,my,mz,qw_true,qx_true,qy_true,qz_true,x_true,y_true\n";
    EXPECT_EQ(refusal(truth_header + "0,0,0,0,0,0,9.8,,,,1,0,0,0,inf,0\n").column(), "x_true");
    EXPECT_EQ(refusal(truth_header + "0,0,0,0,0,0,9.8,,,,1,0,0,0,0,-2e7\n").column(), "y_true");  // beyond ±1e7 m
    EXPECT_EQ(refusal(truth_header + "0,0,0,0,0,0,9.8,,,,1,0,0,0,6e6,0\n").line(), 0u);
    EXPECT_EQ(refusal(truth_header + "0,0,0,0,0,0,9.8,,,,1,1e300,0,0,0,0\n").column(), "qx_true");
}

TEST(ImuCsv, QuotesAtMostAShortPrefixOfABadCell) {
    // (A longer cell makes a line longer than kMaxCsvLineBytes, refused before it is split.)
    const std::string huge(4000, '7');
    const std::string what = message(std::string(kHeader) + "0,0,0,0,0,0,9.8,1," + huge + "x,1\n");
    EXPECT_LT(what.size(), 200u) << what.substr(0, 300);
    EXPECT_NE(what.find("line 2, column 'my': '" + huge.substr(0, kCsvQuotedCellBytes) + "…' (4001 bytes)"),
              std::string::npos)
        << what;
    // Control bytes, quotes and bytes that are not ASCII are shown escaped, never raw.
    const std::string binary = message(std::string(kHeader) + "0,\x1b[2J\xff'\\,0,0,0,0,9.8,,,\n");
    EXPECT_NE(binary.find("'\\x1b[2J\\xff\\x27\\x5c' is not a finite number"), std::string::npos) << binary;
    const std::string eval = message("t,gx,gy,gz,ax,ay,az,mx,my,mz,eval\n0,0,0,0,0,0,9.8,,,," + huge + "\n");
    EXPECT_LT(eval.size(), 200u) << eval.substr(0, 300);
}

TEST(ImuCsv, RefusesALineLongerThanTheLimitBeforeSplittingIt) {
    // A valid row followed by ignored cells: read whole, it would parse.
    std::string row = "0,0,0,0,0,0,9.8,,,";
    while (row.size() <= kMaxCsvLineBytes) row += ",0";
    const CsvError e = refusal(std::string(kHeader) + kRow + row + "\n" + kRow);
    EXPECT_EQ(e.line(), 3u) << e.what();
    EXPECT_NE(std::string(e.what()).find("longer than 4096 bytes"), std::string::npos) << e.what();
    // A line of exactly the limit is read; the header is bounded too; and so is an endless line
    // with no newline at all.
    std::string fits = "0,0,0,0,0,0,9.8,,,";
    fits += std::string(kMaxCsvLineBytes - fits.size(), ' ');
    EXPECT_EQ(refusal(std::string(kHeader) + fits + "\n").line(), 0u);
    EXPECT_EQ(refusal(std::string(kHeader) + fits).line(), 0u);
    EXPECT_EQ(refusal(std::string(kHeader) + fits + " ").line(), 2u);
    EXPECT_EQ(refusal(std::string(kMaxCsvLineBytes + 1, 't') + "\n" + kRow).line(), 1u);
    EXPECT_EQ(refusal(std::string(kHeader) + std::string(1u << 20, '1')).line(), 2u);
}

TEST(ImuCsv, RefusesMoreRowsThanTheLimit) {
    const std::string four_rows = std::string(kHeader) + kRow + kRow + "\n\n" + kRow + kRow;
    EXPECT_EQ(parse_imu_csv(four_rows, 4).samples.size(), 4u);
    try {
        parse_imu_csv(four_rows, 3);
        FAIL() << "accepted";
    } catch (const CsvError& e) {
        EXPECT_EQ(e.line(), 7u);  // the fourth data row, blank lines counted as lines
        EXPECT_NE(std::string(e.what()).find("more than 3 data rows"), std::string::npos) << e.what();
    }
}

TEST(ImuCsv, SizesTheRecordingOnceAndSkipsBlankLinesWithoutCost) {
    std::string text = std::string(kHeader) + kRow;
    text += std::string(2'000'000, '\n');  // millions of blank lines cost no memory
    for (int i = 0; i < 1000; ++i) text += std::to_string(1 + i) + ",0,0,0,0,0,9.8,1,2,3\n";
    const ImuRecording rec = parse_imu_csv(text);
    ASSERT_EQ(rec.samples.size(), 1001u);
    // Exactly sized: growing by doubling would have left (and briefly held) up to twice as much.
    EXPECT_EQ(rec.samples.capacity(), rec.samples.size());
}

TEST(ImuCsv, RefusesTimeGoingBackwardsAndKeepsRepeatedTimes) {
    EXPECT_EQ(parse_imu_csv(std::string(kHeader) + kRow + kRow).samples.size(), 2u);
    const CsvError e = refusal(std::string(kHeader) + "1,0,0,0,0,0,9.8,,,\n0.5,0,0,0,0,0,9.8,,,\n");
    EXPECT_EQ(e.line(), 3u);
    EXPECT_EQ(e.column(), "t");
}

// The recordings of tests/data (real, the AHRS reference inputs, the independent simulator's
// runs) all parse, with their position gaps, under the bounds above.
TEST(ImuCsv, EveryRecordingOfTheProjectParses) {
    std::vector<std::filesystem::path> files = {testing::test_data_path("ahrs/inputs_dev.csv.gz")};
    for (const char* dir : {"real", "indsim"}) {
        for (const auto& entry : std::filesystem::directory_iterator(testing::test_data_path(dir))) {
            const std::string name = entry.path().filename().string();
            const bool csv = name.ends_with(".csv") || name.ends_with(".csv.gz");
            if (csv && name.find(".truth.") == std::string::npos) files.push_back(entry.path());
        }
    }
    ASSERT_GT(files.size(), 50u);
    std::size_t position_gaps = 0;
    for (const auto& file : files) {
        SCOPED_TRACE(file.string());
        const ImuRecording rec = parse_imu_csv(gateway::read_text_file(file));
        EXPECT_GT(rec.samples.size(), 100u);
        for (const auto& p : rec.position_truth) position_gaps += p ? 0 : 1;
    }
    EXPECT_GT(position_gaps, 0u);  // BROAD's occluded markers were read as gaps
}

}  // namespace
}  // namespace reckon

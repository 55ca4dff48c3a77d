// The four commands that read a recording (`fuse`, `navigate`, `analyze`, `calibrate --input`),
// run in-process through their CLI11 definitions on bad and unusual files: each bad one is exit 1
// with a short message naming the file, line and column, and leaves no output behind.
#include "gateway/commands/analyze_command.hpp"
#include "gateway/commands/calibrate_command.hpp"
#include "gateway/commands/fuse_command.hpp"
#include "gateway/commands/navigate_command.hpp"

#include "command_runner.hpp"
#include "tests/support/temp_dir.hpp"

#include <gtest/gtest.h>

#include <zlib.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <sstream>
#include <string>

namespace reckon::gateway {
namespace {

using testing::Outcome;
using testing::run_command;

struct Reader {
    const char* name;
    /// Runs the command on `input`; whatever it writes goes into `dir`.
    std::function<Outcome(const std::string& input, const std::filesystem::path& dir)> run;
};

const Reader kReaders[] = {
    {"fuse",
     [](const std::string& input, const std::filesystem::path& dir) {
         return run_command<FuseCommand>("fuse", {"--algorithm", "madgwick", "--input", input, "--output", (dir / "q.csv").string()});
     }},
    {"navigate",
     [](const std::string& input, const std::filesystem::path& dir) {
         return run_command<NavigateCommand>("navigate", {"--input", input, "--output", (dir / "track.csv").string()});
     }},
    {"analyze",
     [](const std::string& input, const std::filesystem::path& dir) {
         return run_command<AnalyzeCommand>("analyze", {"--input", input, "--shape", "square-4", "--algorithms", "madgwick",
                                                        "--format", "csv", "--plots", (dir / "plots").string(), "--jobs", "1"});
     }},
    {"calibrate",
     [](const std::string& input, const std::filesystem::path& dir) {
         return run_command<CalibrateCommand>("calibrate", {"--gyro", "--input", input, "--output", (dir / "cal.json").string()});
     }},
};

// Ten seconds still at 50 Hz with a small gyro bias: every command accepts it (calibrate --gyro
// finds its still period).
std::string still_recording() {
    std::ostringstream s;
    s << "t,gx,gy,gz,ax,ay,az,mx,my,mz\n";
    for (int i = 0; i < 500; ++i) s << i * 0.02 << ",0.01,-0.005,0.002,0.05,-0.03,9.81,20,0.5,-40\n";
    return s.str();
}

class RecordingInput : public ::testing::TestWithParam<Reader> {
protected:
    std::string write(const std::string& name, const std::string& text) {
        std::ofstream(in / name, std::ios::binary) << text;
        return (in / name).string();
    }
    /// The command on `input`: exit 1, a message of at most a few hundred bytes that says `expect`,
    /// and nothing written (no output, no partial file, no plot directory).
    void expect_refused(const std::string& input, const std::string& expect) {
        const Outcome r = GetParam().run(input, out.path());
        EXPECT_EQ(r.status, 1) << r.err.substr(0, 500);
        EXPECT_LT(r.err.size(), 400u) << r.err.substr(0, 500);
        EXPECT_NE(r.err.find(expect), std::string::npos) << r.err.substr(0, 500);
        EXPECT_EQ(r.out, "");
        EXPECT_TRUE(std::filesystem::is_empty(out.path())) << std::filesystem::directory_iterator(out.path())->path();
    }
    reckon::testing::TempDir in{"reckon-recording-in"}, out{"reckon-recording-out"};
};

TEST_P(RecordingInput, RefusesAReadingBeyondTheChipNamingFileLineAndColumn) {
    std::string text = still_recording();
    text.insert(text.find('\n', text.find('\n') + 1) + 1, "0.02,1e300,0,0,0,0,9.81,20,0.5,-40\n");  // as line 3
    const std::string file = write("huge-gx.csv", text);
    expect_refused(file, file + ": line 3, column 'gx': '1e300' is out of range");
}

TEST_P(RecordingInput, QuotesNoMoreThanAShortPrefixOfAHugeCell) {
    const std::string file = write("huge-cell.csv", "t,gx,gy,gz,ax,ay,az,mx,my,mz\n0," + std::string(100'000, '1') + ",0,0,0,0,9.8,,,\n");
    expect_refused(file, file + ": line 2: line longer than 4096 bytes");
    // A cell under the line limit is quoted by its first 32 bytes.
    const std::string cell(3000, '9');
    const std::string file2 = write("long-cell.csv", "t,gx,gy,gz,ax,ay,az,mx,my,mz\n0,0," + cell + "x,0,0,0,9.8,,,\n");
    expect_refused(file2, file2 + ": line 2, column 'gy': '" + cell.substr(0, 32) + "…' (3001 bytes) is not a finite number");
}

TEST_P(RecordingInput, RefusesAnOverLongLine) {
    std::string text = still_recording();
    std::string padding;
    while (padding.size() < 5000) padding += ",0";
    text.insert(text.find('\n', text.find('\n') + 1), padding);  // line 2 gets 5000 ignored cells
    const std::string file = write("long-line.csv", text);
    expect_refused(file, file + ": line 2: line longer than 4096 bytes");
}

TEST_P(RecordingInput, RefusesAFileItCannotReadNamingIt) {
    std::string gz("\x1f\x8b\x08\x00\x00\x00\x00\x00\x00\x03", 10);
    gz += std::string(64, '\xff');  // a gzip header and then no valid deflate stream
    const std::string file = write("corrupt.csv.gz", gz);
    expect_refused(file, "--input " + file + ": corrupt gzip data");
}

// Once, with `navigate`: the four commands read through the same read_text_file and print its
// error the same way (the test above), and reading 512 MiB of zeros costs seconds each time.
TEST(RecordingInputDevice, RefusesAnEndlessDevice) {
    ASSERT_TRUE(std::filesystem::exists("/dev/zero"));
    reckon::testing::TempDir out("reckon-recording-out");
    const Outcome r = run_command<NavigateCommand>("navigate", {"--input", "/dev/zero", "--output", (out / "track.csv").string()});
    EXPECT_EQ(r.status, 1);
    EXPECT_EQ(r.err, "reckon-gateway navigate: --input /dev/zero: more than 512 MiB of text (the most a file may hold)\n");
    EXPECT_TRUE(std::filesystem::is_empty(out.path()));
}

TEST_P(RecordingInput, ReadsAFileWithAByteOrderMarkOrGzipLikeThePlainOne) {
    // The same name in three folders: `calibrate` records the input's file name in its output.
    const std::string text = still_recording();
    for (const char* variant : {"plain", "bom", "gzip"}) std::filesystem::create_directory(in / variant);
    write("plain/still.csv", text);
    write("bom/still.csv", "\xEF\xBB\xBF" + text);
    gzFile gz = gzopen((in / "gzip" / "still.csv").c_str(), "wb");
    ASSERT_NE(gz, nullptr);
    ASSERT_EQ(gzwrite(gz, text.data(), static_cast<unsigned>(text.size())), static_cast<int>(text.size()));
    ASSERT_EQ(gzclose(gz), Z_OK);

    // What the command wrote: its standard output and the files in `out`, which it then empties.
    const auto run = [&](const char* variant) {
        const Outcome r = GetParam().run((in / variant / "still.csv").string(), out.path());
        EXPECT_EQ(r.status, 0) << variant << ": " << r.err;
        std::string written = r.out;
        for (const auto& e : std::filesystem::recursive_directory_iterator(out.path())) {
            if (!e.is_regular_file()) continue;
            std::ifstream s(e.path(), std::ios::binary);
            written += "\n" + e.path().filename().string() + ":" + std::string(std::istreambuf_iterator<char>(s), {});
        }
        for (const auto& e : std::filesystem::directory_iterator(out.path())) std::filesystem::remove_all(e.path());
        return written;
    };
    const std::string plain = run("plain");
    EXPECT_GT(plain.size(), 100u);
    EXPECT_EQ(run("bom"), plain);
    EXPECT_EQ(run("gzip"), plain);
}

INSTANTIATE_TEST_SUITE_P(EveryReader, RecordingInput, ::testing::ValuesIn(kReaders),
                         [](const ::testing::TestParamInfo<Reader>& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace reckon::gateway

#include "gateway/analysis/text_file.hpp"

#include "tests/support/temp_dir.hpp"

#include <gtest/gtest.h>

#include <zlib.h>

#include <fstream>
#include <stdexcept>
#include <string>

namespace reckon::gateway {
namespace text_file_test {  // not anonymous: a unity build merges its binary's anonymous namespaces

void write_gzip(const std::filesystem::path& file, const std::string& text) {
    gzFile out = gzopen(file.c_str(), "wb");
    ASSERT_NE(out, nullptr);
    ASSERT_EQ(gzwrite(out, text.data(), static_cast<unsigned>(text.size())), static_cast<int>(text.size()));
    ASSERT_EQ(gzclose(out), Z_OK);
}

void write_plain(const std::filesystem::path& file, const std::string& text) {
    std::ofstream(file, std::ios::binary) << text;
}

std::string error_of(const std::filesystem::path& file, std::size_t max_bytes = kMaxTextFileBytes) {
    try {
        read_text_file(file, max_bytes);
    } catch (const std::runtime_error& e) {
        return e.what();
    }
    return "";
}

TEST(TextFile, ReadsPlainFilesAsTheyAre) {
    testing::TempDir dir;
    write_plain(dir / "a.csv", "t,gx\r\n0,1\n");
    EXPECT_EQ(read_text_file(dir / "a.csv"), "t,gx\r\n0,1\n");
    write_plain(dir / "empty.csv", "");
    EXPECT_EQ(read_text_file(dir / "empty.csv"), "");
}

TEST(TextFile, DecompressesGzipWhateverTheName) {
    testing::TempDir dir;
    std::string big;
    for (int i = 0; i < 100000; ++i) big += std::to_string(i) + ",0.5,-1e-3\n";  // several zlib chunks
    write_gzip(dir / "run.csv.gz", big);
    EXPECT_EQ(read_text_file(dir / "run.csv.gz"), big);
    write_gzip(dir / "no-suffix", "x\n");
    EXPECT_EQ(read_text_file(dir / "no-suffix"), "x\n");
}

TEST(TextFile, RefusesMoreTextThanTheLimit) {
    testing::TempDir dir;
    write_plain(dir / "a.csv", std::string(5000, 'x'));
    EXPECT_EQ(read_text_file(dir / "a.csv", 5000).size(), 5000u);
    EXPECT_NE(error_of(dir / "a.csv", 4999).find("more than 4999 bytes of text"), std::string::npos);
    // The limit is on the text, not on the compressed file: a small gzip bomb is refused too.
    write_gzip(dir / "bomb.gz", std::string(1 << 20, '0'));
    EXPECT_NE(error_of(dir / "bomb.gz", 1 << 16).find("more than"), std::string::npos);
}

TEST(TextFile, AnEndlessDeviceIsRefusedNotReadForever) {
    EXPECT_NE(error_of("/dev/zero", 1 << 20).find("/dev/zero: more than 1 MiB of text"), std::string::npos);
}

TEST(TextFile, NamesTheFileAndTheReason) {
    testing::TempDir dir;
    EXPECT_NE(error_of(dir / "missing.csv").find("missing.csv: No such file or directory"), std::string::npos);
    EXPECT_NE(error_of(dir.path()).find(": is a directory"), std::string::npos);
    // A gzip header followed by garbage.
    write_plain(dir / "broken.gz", std::string("\x1f\x8b\x08\x00\x00\x00\x00\x00\x00\x03garbage-not-deflate", 30));
    EXPECT_NE(error_of(dir / "broken.gz").find("corrupt gzip data"), std::string::npos);
}

}  // namespace text_file_test
}  // namespace reckon::gateway

#include "gateway/api/static_files.hpp"

#include "test_db.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace reckon::gateway {
namespace {

namespace fs = std::filesystem;

// A web root inside a temp dir, with a secret beside it (outside the root) that no request may
// reach, and symlinks inside the root that point out of it.
class StaticFiles : public ::testing::Test {
protected:
    void SetUp() override {
        fs::create_directories(root / "js");
        std::ofstream(root / "index.html") << "<html>";
        std::ofstream(root / "app.js") << "1";
        std::ofstream(root / "js" / "index.html") << "js";
        std::ofstream(root / "js" / "a b.js") << "2";
        fs::create_directories(dir.path() / "keys");
        std::ofstream(secret) << R"({"key":"00"})";
        fs::create_symlink(secret, root / "leak.json");
        fs::create_directory_symlink(dir.path() / "keys", root / "keys");
        fs::create_symlink(root / "app.js", root / "alias.js");  // stays inside: allowed
        real_root = fs::canonical(root);
    }

    testing::TempDir dir;
    fs::path root = dir.path() / "web";
    fs::path secret = dir.path() / "keys" / "node-1.json";
    fs::path real_root;
};

TEST_F(StaticFiles, ResolvesRegularFilesInsideTheRoot) {
    EXPECT_EQ(resolve_static_path(root, "/"), real_root / "index.html");
    EXPECT_EQ(resolve_static_path(root, "/app.js?v=2"), real_root / "app.js");
    EXPECT_EQ(resolve_static_path(root, "/app.js#top"), real_root / "app.js");
    EXPECT_EQ(resolve_static_path(root, "/js/"), real_root / "js" / "index.html");
    EXPECT_EQ(resolve_static_path(root, "/js/a%20b.js"), real_root / "js" / "a b.js");
    EXPECT_EQ(resolve_static_path(root, "/%61pp.js"), real_root / "app.js");
    EXPECT_EQ(resolve_static_path(root, "/alias.js"), real_root / "app.js");
    EXPECT_FALSE(resolve_static_path(root, "/missing.js"));
    EXPECT_FALSE(resolve_static_path(root, "/js"));  // a directory is no regular file
}

TEST_F(StaticFiles, RefusesAbsolutePathsAfterTheLeadingSlash) {
    // The issue's attack: "//<abs path>" joined to the root replaced it.
    EXPECT_FALSE(resolve_static_path(root, "//etc/passwd"));
    EXPECT_FALSE(resolve_static_path(root, "/" + secret.string()));
    EXPECT_FALSE(resolve_static_path(root, "/%2fetc/passwd"));
    EXPECT_FALSE(resolve_static_path(root, "/%2Fetc/passwd"));
    EXPECT_FALSE(resolve_static_path(root, "///etc/passwd"));
    EXPECT_FALSE(resolve_static_path(root, "/js//index.html"));
    EXPECT_FALSE(resolve_static_path(root, "relative"));
    EXPECT_FALSE(resolve_static_path(root, ""));
    EXPECT_FALSE(resolve_static_path(root, "http://host/etc/passwd"));
}

TEST_F(StaticFiles, RefusesDotSegmentsPlainOrEncoded) {
    EXPECT_FALSE(resolve_static_path(root, "/../keys/node-1.json"));
    EXPECT_FALSE(resolve_static_path(root, "/js/../../keys/node-1.json"));
    EXPECT_FALSE(resolve_static_path(root, "/js/../app.js"));  // even when it stays inside
    EXPECT_FALSE(resolve_static_path(root, "/./app.js"));
    EXPECT_FALSE(resolve_static_path(root, "/%2e%2e/keys/node-1.json"));
    EXPECT_FALSE(resolve_static_path(root, "/%2E%2E/keys/node-1.json"));
    EXPECT_FALSE(resolve_static_path(root, "/.%2e/keys/node-1.json"));
    EXPECT_FALSE(resolve_static_path(root, "/..%2fkeys%2fnode-1.json"));
    EXPECT_FALSE(resolve_static_path(root, "/.."));
}

TEST_F(StaticFiles, RefusesBackslashesNulAndEncodedSeparators) {
    EXPECT_FALSE(resolve_static_path(root, "/..\\keys\\node-1.json"));
    EXPECT_FALSE(resolve_static_path(root, "/js\\index.html"));
    EXPECT_FALSE(resolve_static_path(root, "/%5c..%5ckeys"));
    EXPECT_FALSE(resolve_static_path(root, "/%5C..%5Ckeys"));
    EXPECT_FALSE(resolve_static_path(root, std::string("/app.js\0.html", 13)));
    EXPECT_FALSE(resolve_static_path(root, "/app.js%00.html"));
    EXPECT_FALSE(resolve_static_path(root, "/js%2findex.html"));
}

TEST_F(StaticFiles, RefusesBadEscapes) {
    for (const char* bad : {"/app.js%", "/app.js%2", "/%zzapp.js", "/%g0", "/%%30", "/a%2"}) {
        EXPECT_FALSE(resolve_static_path(root, bad)) << bad;
    }
}

TEST_F(StaticFiles, RefusesSymlinksThatLeaveTheRoot) {
    ASSERT_TRUE(fs::is_regular_file(root / "leak.json"));  // the link works: only the check refuses it
    EXPECT_FALSE(resolve_static_path(root, "/leak.json"));
    EXPECT_FALSE(resolve_static_path(root, "/keys/node-1.json"));
    EXPECT_FALSE(resolve_static_path(root, "/keys/"));
}

TEST_F(StaticFiles, ARootThatIsItselfASymlinkStillServes) {
    fs::create_directory_symlink(root, dir.path() / "web-link");
    EXPECT_EQ(resolve_static_path(dir.path() / "web-link", "/app.js"), real_root / "app.js");
    EXPECT_FALSE(resolve_static_path(dir.path() / "web-link", "/leak.json"));
    // A sibling whose name extends the root's is not inside it.
    fs::create_directories(dir.path() / "web2");
    std::ofstream(dir.path() / "web2" / "x.js") << "3";
    fs::create_symlink(dir.path() / "web2" / "x.js", root / "x.js");
    EXPECT_FALSE(resolve_static_path(root, "/x.js"));
}

TEST(StaticFileTypes, MimeTypes) {
    EXPECT_EQ(mime_type("a/index.html"), "text/html; charset=utf-8");
    EXPECT_EQ(mime_type("app.js"), "text/javascript; charset=utf-8");
    EXPECT_EQ(mime_type("style.css"), "text/css; charset=utf-8");
    EXPECT_EQ(mime_type("blob.bin"), "application/octet-stream");
}

}  // namespace
}  // namespace reckon::gateway

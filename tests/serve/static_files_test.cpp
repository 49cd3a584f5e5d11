// The web root is the only part of the file system a client may read: every spelling of a path that
// leaves it is refused, and so is anything in it that is not a bounded regular file.
#include "rtls/serve/static_files.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fstream>

#include "support/test_support.hpp"

namespace rtls::serve {
namespace {

namespace fs = std::filesystem;

struct WebRoot {
  fs::path outside, root;
  WebRoot() {
    // One directory per test: ctest runs the tests of this file as parallel processes.
    const fs::path base = test::scratch_dir(std::string("static-files-") +
                                            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(base);
    outside = base / "outside";
    root = base / "web";
    fs::create_directories(outside);
    fs::create_directories(root / "js");
    std::ofstream(root / "index.html") << "<html>view</html>";
    std::ofstream(root / "js" / "app.js") << "app";
    std::ofstream(root / ".env") << "secret";
    std::ofstream(root / "package.json") << "{}";
    std::ofstream(outside / "secret.txt") << "secret";
    fs::create_symlink(outside / "secret.txt", root / "leak.txt");
    fs::create_symlink("..", root / "up");
    fs::create_symlink("/dev/zero", root / "zero.js");
    fs::create_symlink(root / "js" / "app.js", root / "alias.js");  // inside: allowed
    ::mkfifo((root / "pipe.js").c_str(), 0600);
    std::ofstream big(root / "big.bin", std::ios::binary);
    big.seekp(static_cast<std::streamoff>(kMaxStaticFileBytes));
    big.put('x');
  }
};

TEST(StaticFiles, TheViewsFilesAreServed) {
  const WebRoot w;
  auto r = resolve_static(w.root, "/");
  ASSERT_EQ(r.status, 200) << r.reason;
  EXPECT_EQ(r.file.filename(), "index.html");
  std::string body;
  ASSERT_TRUE(read_static(r, body));
  EXPECT_EQ(body, "<html>view</html>");
  EXPECT_EQ(resolve_static(w.root, "/js/app.js").status, 200);
  EXPECT_EQ(resolve_static(w.root, "/js/%61pp.js").status, 200);        // percent-encoded letters are fine
  EXPECT_EQ(resolve_static(w.root, "/alias.js").status, 200);           // a symlink that stays inside
  EXPECT_EQ(resolve_static(w.root, "/up/web/index.html").status, 200);  // out and back in: inside
  EXPECT_EQ(content_type_of(r.file), "text/html; charset=utf-8");
}

TEST(StaticFiles, EverySpellingOfAPathOutOfTheRootIsRefused) {
  const WebRoot w;
  for (const char* path : {"//etc/hostname",
                           "//proc/self/cmdline",
                           "//dev/zero",
                           "/../outside/secret.txt",
                           "/%2e%2e/outside/secret.txt",
                           "/%2E%2E%2Foutside%2Fsecret.txt",
                           "/js/../../outside/secret.txt",
                           "/%2fetc%2fhostname",
                           "/\\..\\outside",
                           "/js\\..\\..\\outside\\secret.txt",
                           "/..",
                           "/.",
                           "/js//app.js",
                           "/js/",
                           "/leak.txt",
                           "/up/outside/secret.txt",
                           "/zero.js",
                           "/pipe.js",
                           "/js",
                           "/.env",
                           "/%2eenv",
                           "/package.json",
                           "/node_modules/x/package.json",
                           "/js/app.js%00.html",
                           "/C:/windows",
                           "/%",
                           "/%4",
                           "/%zz",
                           "",
                           "etc/passwd"}) {
    const StaticLookup r = resolve_static(w.root, path);
    EXPECT_NE(r.status, 200) << path << " resolved to " << r.file;
    EXPECT_TRUE(r.file.empty()) << path;
  }
}

TEST(StaticFiles, LargeFilesAreRefusedNotRead) {
  const WebRoot w;
  EXPECT_EQ(resolve_static(w.root, "/big.bin").status, 413);
}

TEST(StaticFiles, NoWebRootServesNothing) {
  EXPECT_EQ(resolve_static("", "/").status, 404);
  EXPECT_EQ(resolve_static("/nonexistent-web-root-for-tests", "/").status, 404);
}

}  // namespace
}  // namespace rtls::serve

// libFuzzer target: a raw HTTP request as the server reads it. The bytes go through Boost.Beast's
// request_parser<string_body> with the server's limits (16 KiB header, 1 MiB body); the target is
// split at '?', query_param() is asked for a few keys, and the path is resolved with resolve_static()
// against a fixture web root made once per process (index.html, a sub directory, a symlink pointing
// outside the root, a symlink inside it, a FIFO, a hidden file, package.json, node_modules, a sparse
// file over the size bound). An input that starts with '/' is also resolved as a raw path directly.
// Invariants:
//   - parsing never throws; an accepted request has a non-empty target and a body within the limit;
//   - query_param: a value percent-encoded byte by byte comes back exactly, whatever the bytes, and a
//     lookup never returns more bytes than the query holds;
//   - resolve_static: status is 200, 400, 404 or 413 and never throws; when 200, the file is a regular
//     file, std::filesystem::weakly_canonical(file) lies inside canonical(root), its size is within
//     kMaxStaticFileBytes, and it is none of the fixture's forbidden files; a refusal has a reason.
#include <sys/stat.h>
#include <unistd.h>

#include <boost/beast/core/buffers_to_string.hpp>
#include <boost/beast/http/parser.hpp>
#include <boost/beast/http/read.hpp>
#include <boost/beast/http/string_body.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "fuzz_check.hpp"
#include "rtls/serve/static_files.hpp"
#include "rtls/serve/url.hpp"

namespace {

namespace fs = std::filesystem;
namespace http = boost::beast::http;

struct Fixture {
  fs::path root;       ///< as given to resolve_static (not canonical: /tmp may be a symlink)
  fs::path canonical;  ///< canonical(root)
  fs::path outside;    ///< a file beside the root
};

const Fixture& fixture() {
  static const Fixture f = [] {
    Fixture x;
    const fs::path base = fs::temp_directory_path() / ("rtls-fuzz-web-" + std::to_string(getpid()));
    fs::remove_all(base);
    x.root = base / "root";
    fs::create_directories(x.root / "sub" / "deeper");
    fs::create_directories(x.root / "node_modules");
    std::ofstream(x.root / "index.html") << "<!doctype html><title>t</title>\n";
    std::ofstream(x.root / "sub" / "app.js") << "export {};\n";
    std::ofstream(x.root / "sub" / "deeper" / "x.css") << "body{}\n";
    std::ofstream(x.root / ".hidden") << "secret\n";
    std::ofstream(x.root / "package.json") << "{}\n";
    std::ofstream(x.root / "node_modules" / "a.js") << "1\n";
    x.outside = base / "outside.txt";
    std::ofstream(x.outside) << "outside\n";
    fs::create_symlink(x.outside, x.root / "link_out");
    fs::create_symlink("../..", x.root / "sub" / "up");
    fs::create_symlink("index.html", x.root / "link_in");
    mkfifo((x.root / "fifo").c_str(), 0600);
    { std::ofstream big(x.root / "big.bin"); }
    fs::resize_file(x.root / "big.bin", rtls::serve::kMaxStaticFileBytes + 1);  // sparse
    x.canonical = fs::canonical(x.root);
    static fs::path to_remove;
    to_remove = base;
    std::atexit([] {
      std::error_code ec;
      fs::remove_all(to_remove, ec);
    });
    return x;
  }();
  return f;
}

/// Whether p lies inside root, component by component.
bool inside(const fs::path& root, const fs::path& p) {
  auto q = p.begin();
  for (auto r = root.begin(); r != root.end(); ++r, ++q)
    if (q == p.end() || *r != *q) return false;
  return true;
}

void check_static(std::string_view raw_path) {
  const Fixture& fx = fixture();
  const rtls::serve::StaticLookup r = rtls::serve::resolve_static(fx.root, raw_path);
  FUZZ_CHECK(r.status == 200 || r.status == 400 || r.status == 404 || r.status == 413);
  if (r.status != 200) {
    FUZZ_CHECK(!r.reason.empty());
    return;
  }
  std::error_code ec;
  const fs::path real = fs::weakly_canonical(r.file, ec);
  FUZZ_CHECK(!ec && inside(fx.canonical, real));
  FUZZ_CHECK(fs::is_regular_file(r.file, ec));
  FUZZ_CHECK(r.size <= rtls::serve::kMaxStaticFileBytes && r.size == fs::file_size(r.file, ec));
  const fs::path name = real.lexically_relative(fx.canonical);
  FUZZ_CHECK(name != ".hidden" && name != "fifo" && name != "package.json" && name != "big.bin");
  FUZZ_CHECK(*name.begin() != "node_modules");
  FUZZ_CHECK(real != fs::canonical(fx.outside));
}

std::string percent_encode_all(std::string_view s) {
  static constexpr char kHex[] = "0123456789ABCDEF";
  std::string out;
  for (const char c : s) {
    const auto u = static_cast<unsigned char>(c);
    out += '%';
    out += kHex[u >> 4];
    out += kHex[u & 15];
  }
  return out;
}

void check_query(const std::string& query, std::string_view payload) {
  for (const char* key : {"token", "tag", "from", "to", "limit"})
    FUZZ_CHECK(rtls::serve::query_param(query, key).size() <= query.size());
  // A value encoded byte by byte comes back exactly, in front of whatever the query already holds.
  const std::string value(payload.substr(0, 64));
  const std::string q2 = "fz=" + percent_encode_all(value) + (query.empty() ? "" : "&" + query);
  FUZZ_CHECK(rtls::serve::query_param(q2, "fz") == value);
  FUZZ_CHECK(rtls::serve::percent_decode(percent_encode_all(value), false) == value);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  if (!input.empty() && input.front() == '/') check_static(input.substr(0, input.find_first_of("?#")));

  http::request_parser<http::string_body> parser;
  parser.header_limit(16 * 1024);
  parser.body_limit(1 << 20);
  parser.eager(true);
  boost::beast::error_code ec;
  size_t used = 0;
  while (!ec && !parser.is_done() && used < size) {
    const size_t n = parser.put(boost::asio::const_buffer(data + used, size - used), ec);
    if (ec == http::error::need_more) break;  // the request ends before it is complete
    used += n;
    if (n == 0 && !ec) break;
  }
  if (ec || !parser.is_done()) return 0;

  const auto& req = parser.get();
  const std::string target(req.target());
  FUZZ_CHECK(!target.empty() && req.body().size() <= (1u << 20));
  const size_t q = target.find('?');
  const std::string path = target.substr(0, q);
  const std::string query = q == std::string::npos ? "" : target.substr(q + 1);
  check_query(query, input.substr(used < size ? used : size));
  check_query(query, path);
  check_static(path);
  return 0;
}

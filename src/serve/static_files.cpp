#include "rtls/serve/static_files.hpp"

#include <fstream>
#include <system_error>
#include <vector>

#include "rtls/serve/url.hpp"

namespace rtls::serve {
namespace fs = std::filesystem;

namespace {

StaticLookup refuse(int status, std::string reason) {
  StaticLookup r;
  r.status = status;
  r.reason = std::move(reason);
  return r;
}

bool inside(const fs::path& root, const fs::path& p) {
  auto r = root.begin();
  auto q = p.begin();
  for (; r != root.end(); ++r, ++q)
    if (q == p.end() || *r != *q) return false;
  return true;
}

}  // namespace

StaticLookup resolve_static(const fs::path& web_root, std::string_view raw_path) {
  if (web_root.empty()) return refuse(404, "no web root");
  if (raw_path.empty() || raw_path.front() != '/') return refuse(400, "path must start with '/'");
  // Decode exactly once: "%2e%2e" is "..", and a "%2f" inside a name would be a separator.
  std::string path;
  path.reserve(raw_path.size());
  for (size_t i = 0; i < raw_path.size(); ++i) {
    char c = raw_path[i];
    if (c == '%') {
      const int hi = i + 1 < raw_path.size() ? hex_digit(raw_path[i + 1]) : -1;
      const int lo = i + 2 < raw_path.size() ? hex_digit(raw_path[i + 2]) : -1;
      if (hi < 0 || lo < 0) return refuse(400, "bad percent escape");
      c = static_cast<char>(hi * 16 + lo);
      i += 2;
    }
    path += c;
  }
  std::vector<std::string_view> parts;
  std::string_view rest(path);
  rest.remove_prefix(1);
  if (rest.empty()) rest = "index.html";
  size_t start = 0;
  while (start <= rest.size()) {
    size_t end = rest.find('/', start);
    if (end == std::string_view::npos) end = rest.size();
    const std::string_view part = rest.substr(start, end - start);
    // An empty part is a doubled slash ("//etc/passwd") or a trailing one: both refused.
    if (part.empty()) return refuse(400, "empty path segment");
    if (part.front() == '.') return refuse(404, "hidden or parent path");
    for (const char ch : part) {
      const auto u = static_cast<unsigned char>(ch);
      if (ch == '\\' || ch == ':' || u < 0x20 || u == 0x7f) return refuse(400, "forbidden character in path");
    }
    parts.push_back(part);
    start = end + 1;
  }
  if (parts.size() > 16) return refuse(400, "path too deep");
  const std::string_view name = parts.back();
  if (parts.front() == "node_modules" || (name.starts_with("package") && name.ends_with(".json")))
    return refuse(404, "not part of the view");

  std::error_code ec;
  const fs::path root = fs::canonical(web_root, ec);
  if (ec) return refuse(404, "web root missing");
  fs::path candidate = root;
  for (const auto part : parts) candidate /= fs::path(std::string(part));
  // Symlinks are followed, then the target must still be inside the root.
  const fs::path real = fs::canonical(candidate, ec);
  if (ec) return refuse(404, "no such file");
  if (!inside(root, real)) return refuse(404, "outside the web root");
  const fs::file_status st = fs::status(real, ec);
  if (ec || !fs::is_regular_file(st)) return refuse(404, "not a regular file");
  const uintmax_t size = fs::file_size(real, ec);
  if (ec) return refuse(404, "unreadable");
  if (size > kMaxStaticFileBytes) return refuse(413, "file too large");
  StaticLookup r;
  r.status = 200;
  r.file = real;
  r.size = size;
  return r;
}

bool read_static(const StaticLookup& lookup, std::string& body) {
  if (lookup.status != 200) return false;
  std::ifstream in(lookup.file, std::ios::binary);
  if (!in) return false;
  body.resize(static_cast<size_t>(lookup.size));
  in.read(body.data(), static_cast<std::streamsize>(body.size()));
  body.resize(static_cast<size_t>(in.gcount()));
  // A file that grew since the lookup is cut at the size that was checked; one that shrank is sent as is.
  return !in.bad();
}

std::string_view content_type_of(const fs::path& p) {
  const std::string ext = p.extension().string();
  if (ext == ".html") return "text/html; charset=utf-8";
  if (ext == ".js" || ext == ".mjs") return "text/javascript; charset=utf-8";
  if (ext == ".css") return "text/css; charset=utf-8";
  if (ext == ".json") return "application/json";
  if (ext == ".svg") return "image/svg+xml";
  if (ext == ".png") return "image/png";
  if (ext == ".ico") return "image/x-icon";
  return "application/octet-stream";
}

}  // namespace rtls::serve

// The web view's files, and nothing else. A request path is untrusted text: it is percent-decoded
// once, split on '/', and every spelling that could leave the web root is refused before the file
// system is asked (absolute or doubled slashes, "..", backslashes, NUL, hidden names, the npm files);
// what remains is resolved with symlinks followed and must still lie inside the canonical root and be
// a regular file of bounded size. Pure and thread-safe, so the fuzzer and the tests call it directly.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace rtls::serve {

/// Largest static file served, bytes (the view is a few hundred KiB; this only stops /dev/zero-like
/// surprises and accidental large files in the root).
inline constexpr uint64_t kMaxStaticFileBytes = 16u << 20;

struct StaticLookup {
  int status = 404;            ///< 200, 400 (path not acceptable), 404, 413 (too large)
  std::filesystem::path file;  ///< when 200: a regular file inside canonical(web_root)
  uint64_t size = 0;           ///< when 200: its size in bytes
  std::string reason;          ///< why not, for the log (never sent with the file system's words)
};

/// Resolves a raw (undecoded, query removed) request path such as "/" or "/js/app.js".
StaticLookup resolve_static(const std::filesystem::path& web_root, std::string_view raw_path);

/// Reads a file that resolve_static accepted, at most kMaxStaticFileBytes (false if it cannot or it
/// grew beyond the bound meanwhile).
bool read_static(const StaticLookup& lookup, std::string& body);

/// MIME type by extension.
std::string_view content_type_of(const std::filesystem::path& file);

}  // namespace rtls::serve

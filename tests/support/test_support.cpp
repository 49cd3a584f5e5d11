#include "support/test_support.hpp"

#include <cstdlib>

namespace rtls::test {

std::filesystem::path source_dir() { return RTLS_SOURCE_DIR; }
std::filesystem::path binary_dir() { return RTLS_BINARY_DIR; }

std::filesystem::path shared_data() {
  if (const char* env = std::getenv("RTLS_SHARED_DATA")) return env;
  auto p = source_dir().parent_path() / "shared" / "data";
  if (std::filesystem::exists(p)) return p;
  return {};
}

std::filesystem::path scratch_dir(const std::string& name) {
  auto p = binary_dir() / "test-scratch" / name;
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p;
}

}  // namespace rtls::test

// Helpers shared by the tests: paths to the repository, the shared real data and the built CLI.
#pragma once

#include <filesystem>
#include <string>

namespace rtls::test {

/// ../shared/data next to the checkout (CI lays it out the same way); empty path if missing.
std::filesystem::path shared_data();
std::filesystem::path source_dir();
std::filesystem::path binary_dir();
/// A fresh, empty directory under the build tree for one test's files.
std::filesystem::path scratch_dir(const std::string& name);

}  // namespace rtls::test

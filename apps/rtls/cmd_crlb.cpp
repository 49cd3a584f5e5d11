// Temporary until quality lands.
#include "commands.hpp"
namespace rtls::cli {
void register_crlb(CLI::App&) {}
}  // namespace rtls::cli

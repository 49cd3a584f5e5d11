#include "rtls/core/rx_diagnostics.hpp"

#include <limits>

namespace rtls {

namespace {
constexpr double kAny = -std::numeric_limits<double>::infinity();
}

// Registers are magnitudes or counts (≥ 0; a preamble count of 0 would divide by zero in the power
// levels); power_dif is a difference of two levels and may be negative.
const LinkDiagnosticsField kLinkDiagnosticsFieldTable[kLinkDiagnosticsFields] = {
    {"fp_index", &LinkDiagnostics::fp_index, 0.0, false},
    {"fp_ampl1", &LinkDiagnostics::fp_ampl1, 0.0, false},
    {"fp_ampl2", &LinkDiagnostics::fp_ampl2, 0.0, false},
    {"fp_ampl3", &LinkDiagnostics::fp_ampl3, 0.0, false},
    {"cir_power", &LinkDiagnostics::cir_power, 0.0, false},
    {"std_noise", &LinkDiagnostics::std_noise, 0.0, false},
    {"max_noise", &LinkDiagnostics::max_noise, 0.0, false},
    {"rxpacc", &LinkDiagnostics::rxpacc, 0.0, true},
    {"snr", &LinkDiagnostics::snr, 0.0, false},
    {"power_dif", &LinkDiagnostics::power_dif, kAny, false},
};

}  // namespace rtls

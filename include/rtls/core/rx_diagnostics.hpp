// A DW1000-like receive diagnostics record: what the radio reports next to each time stamp (first-path
// amplitudes, CIR power, preamble count, noise) and the two power levels derived from them
// (DW1000 User Manual §4.7; nlos-identification.md eqs. 5.1–5.3). The simulator writes one per
// received frame so that NLOS identification has inputs; los/excess are the simulator's truth labels.
#pragma once

#include <string>

#include "rtls/core/types.hpp"

namespace rtls {

struct RxDiagnostics {
  double t = 0.0;  ///< s
  std::string tag;
  std::string anchor;       ///< id of the receiving (or ranging) anchor
  double fp_power = kNaN;   ///< dBm, 10·log10((F1² + F2² + F3²)/N²) − A
  double rx_power = kNaN;   ///< dBm, 10·log10(C·2¹⁷/N²) − A
  double fp_ampl1 = kNaN;   ///< F1, raw
  double fp_ampl2 = kNaN;   ///< F2, raw
  double fp_ampl3 = kNaN;   ///< F3, raw
  double cir_power = kNaN;  ///< C, raw
  double rxpacc = kNaN;     ///< N, preamble accumulation count
  double std_noise = kNaN;  ///< raw
  int los = -1;             ///< truth label: 1 = direct path unobstructed, 0 = obstructed, -1 = unknown
  double excess = kNaN;     ///< truth: NLOS excess path length of this reception, m
};

/// The receive registers of one reception as the live ingest carries them (docs/formats.md §Ingest):
/// one per anchor link of an epoch, the anchor by index into the site's AnchorSet. NaN = not reported.
/// The first eight are the DW1000's (what the Bielefeld table holds), snr and power_dif what a
/// Crazyflie/LPS tag logs per anchor packet (the UTIL data).
struct LinkDiagnostics {
  int anchor = -1;
  double fp_index = kNaN;   ///< FP_INDEX, raw 10.6 fixed point
  double fp_ampl1 = kNaN;   ///< F1
  double fp_ampl2 = kNaN;   ///< F2
  double fp_ampl3 = kNaN;   ///< F3
  double cir_power = kNaN;  ///< C, CIR_PWR
  double std_noise = kNaN;  ///< STD_NOISE
  double max_noise = kNaN;  ///< LDE_THRESH
  double rxpacc = kNaN;     ///< N, preamble accumulation count
  double snr = kNaN;        ///< linear ratio
  double power_dif = kNaN;  ///< dB, received minus first-path power
  bool operator==(const LinkDiagnostics&) const = default;
};

/// The register fields of LinkDiagnostics, in wire order, with their names (JSON keys) and the least
/// value each may take (−inf: any finite value); rxpacc must be above its bound, the others at least it.
struct LinkDiagnosticsField {
  const char* name;
  double LinkDiagnostics::*member;
  double min;
  bool strict;
};
inline constexpr int kLinkDiagnosticsFields = 10;
extern const LinkDiagnosticsField kLinkDiagnosticsFieldTable[kLinkDiagnosticsFields];

/// The DW1000 constant A of eqs. 5.1/5.2 for PRF 64 MHz (the value the public NLOS data uses).
inline constexpr double kDw1000PowerConstant64 = 121.74;

}  // namespace rtls

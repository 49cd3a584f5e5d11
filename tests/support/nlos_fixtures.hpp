// What the NLOS tests of the engine and the server share: DW1000-like registers of a clear and of a
// blocked link, and the power-threshold model that tells them apart.
#pragma once

#include <memory>

#include "rtls/core/rx_diagnostics.hpp"
#include "rtls/nlos/classifier.hpp"

namespace rtls::test {

/// Registers whose RX − FP is about 3.6 dB (LOS) or, with weak first-path amplitudes, 13 dB (NLOS).
inline LinkDiagnostics link_registers(int anchor, bool los) {
  LinkDiagnostics d;
  d.anchor = anchor;
  d.fp_ampl1 = d.fp_ampl2 = d.fp_ampl3 = los ? 20000.0 : 7000.0;
  d.cir_power = 21188.0;
  d.rxpacc = 981.0;
  d.std_noise = 8.0;
  return d;
}

/// The power-threshold rule as a two-class model (it needs no training data beyond its features).
inline std::unique_ptr<nlos::Classifier> threshold_model() {
  nlos::LabelledSet s;
  s.features = {nlos::Feature::kPowerDiff};
  s.classes = 2;
  s.x = {1.0};
  s.y = {nlos::ChannelClass::kLos};
  return nlos::train(nlos::ModelKind::kThreshold, s);
}

}  // namespace rtls::test

#include "rtls/nlos/class_weights.hpp"

namespace rtls::nlos {

void class_weights(std::span<const ChannelClass> classes, std::span<double> out, const ClassWeighting& w) {
  const int r = static_cast<int>(classes.size());
  int nl = 0, mp = 0;
  for (ChannelClass c : classes) {
    nl += c == ChannelClass::kNlos;
    mp += c == ChannelClass::kMp;
  }
  if (nl == 0 && mp == 0) {  // nothing to relegate: the identity (unweighted)
    for (int i = 0; i < r; ++i) out[static_cast<size_t>(i)] = 1.0;
    return;
  }
  const double iw = 1.0 / r;
  const double alpha_n = w.nlos_factor / r, alpha_m = w.mp_factor / r;
  const int n_los = r - nl - mp;
  const double w_los = n_los > 0 ? iw * (1.0 + ((1.0 - alpha_n) * nl + (1.0 - alpha_m) * mp) / n_los) : 0.0;
  for (int i = 0; i < r; ++i) {
    const ChannelClass c = classes[static_cast<size_t>(i)];
    out[static_cast<size_t>(i)] = c == ChannelClass::kNlos ? iw * alpha_n
                                  : c == ChannelClass::kMp ? iw * alpha_m
                                                           : w_los;
  }
}

}  // namespace rtls::nlos

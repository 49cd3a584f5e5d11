// The channel condition of one measurement, as the NLOS layer names it: line of sight, non-line of
// sight (the direct path penetrates an obstacle) and multipath (the direct path is lost among
// reflections, or blocked with only reflections arriving). nlos-identification.md §1. A binary
// problem uses the first two; its NLOS class then holds everything that is not LOS.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string_view>

namespace rtls::nlos {

enum class ChannelClass : uint8_t { kLos = 0, kNlos = 1, kMp = 2 };
inline constexpr int kMaxClasses = 3;

/// Probabilities of the classes (entries beyond the problem's class count are 0).
using ClassProbabilities = std::array<double, kMaxClasses>;

inline constexpr std::string_view class_name(ChannelClass c) {
  switch (c) {
    case ChannelClass::kLos:
      return "LOS";
    case ChannelClass::kNlos:
      return "NLOS";
    case ChannelClass::kMp:
      return "MP";
  }
  return "?";
}

/// The Bielefeld table's label (1 = LOS, 2 = NLOS, 3 = MP); nullopt for anything else.
inline std::optional<ChannelClass> class_of_label(int label) {
  if (label < 1 || label > 3) return std::nullopt;
  return static_cast<ChannelClass>(label - 1);
}

/// The most probable of the first `classes` classes (ties: the lower class, LOS before NLOS before MP).
inline ChannelClass most_probable(const ClassProbabilities& p, int classes) {
  int best = 0;
  for (int k = 1; k < classes; ++k)
    if (p[static_cast<size_t>(k)] > p[static_cast<size_t>(best)]) best = k;
  return static_cast<ChannelClass>(best);
}

/// A three-class label seen by a binary problem: MP is not LOS.
inline ChannelClass binary(ChannelClass c) { return c == ChannelClass::kLos ? c : ChannelClass::kNlos; }

}  // namespace rtls::nlos

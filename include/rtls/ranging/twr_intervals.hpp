// The four intervals of a two-way ranging exchange (A = initiator, B = responder; ranging-twr.md §5.1):
//   round_a = A: TX poll → RX response      reply_b = B: RX poll → TX response
//   reply_a = A: RX response → TX final     round_b = B: TX response → RX final
// Each interval is measured on the clock of the device named, in seconds. SS-TWR uses only round_a
// and reply_b; ADS-TWR's final message is A's immediate auto-acknowledgement (round_b = 2·ToF).
#pragma once

#include <cstdint>
#include <optional>
#include <string_view>

namespace rtls::ranging {

struct TwrIntervals {
  double round_a = 0.0;  ///< s, A's clock
  double reply_a = 0.0;  ///< s, A's clock (unused by SS and ADS)
  double round_b = 0.0;  ///< s, B's clock (unused by SS)
  double reply_b = 0.0;  ///< s, B's clock
};

enum class TwrMethod : uint8_t {
  kSs,     ///< single-sided, 2 messages, eq. (3.2)
  kSds,    ///< symmetric double-sided (IEEE 802.15.4-2011), eq. (3.4)
  kAltDs,  ///< alternative double-sided (Neirynck; 802.15.4z), eq. (3.6)
  kAds,    ///< auto-acknowledged double-sided, eq. (3.8)
};

/// "ss", "sds", "altds", "ads".
std::string_view twr_method_name(TwrMethod method);
std::optional<TwrMethod> parse_twr_method(std::string_view name);
/// Whether the method needs the third (final / acknowledgement) message.
constexpr bool uses_final_message(TwrMethod method) { return method != TwrMethod::kSs; }

/// Time of flight (s) by the method's formula (ss_twr.hpp … ads_twr.hpp).
double time_of_flight(TwrMethod method, const TwrIntervals& intervals);

}  // namespace rtls::ranging

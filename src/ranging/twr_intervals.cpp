#include "rtls/ranging/twr_intervals.hpp"

#include <array>
#include <utility>

#include "rtls/ranging/ads_twr.hpp"
#include "rtls/ranging/alt_ds_twr.hpp"
#include "rtls/ranging/sds_twr.hpp"
#include "rtls/ranging/ss_twr.hpp"

namespace rtls::ranging {
namespace {

constexpr std::array<std::pair<TwrMethod, std::string_view>, 4> kNames{{
    {TwrMethod::kSs, "ss"},
    {TwrMethod::kSds, "sds"},
    {TwrMethod::kAltDs, "altds"},
    {TwrMethod::kAds, "ads"},
}};

}  // namespace

std::string_view twr_method_name(TwrMethod method) {
  for (const auto& [m, name] : kNames)
    if (m == method) return name;
  return "?";
}

std::optional<TwrMethod> parse_twr_method(std::string_view name) {
  for (const auto& [m, n] : kNames)
    if (n == name) return m;
  return std::nullopt;
}

double time_of_flight(TwrMethod method, const TwrIntervals& intervals) {
  switch (method) {
    case TwrMethod::kSs:
      return ss_twr_tof(intervals);
    case TwrMethod::kSds:
      return sds_twr_tof(intervals);
    case TwrMethod::kAltDs:
      return alt_ds_twr_tof(intervals);
    case TwrMethod::kAds:
      return ads_twr_tof(intervals);
  }
  return 0.0;
}

}  // namespace rtls::ranging

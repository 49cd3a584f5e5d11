// Measurement records as the solvers see them: anchors by index into an AnchorSet, values in SI units.
// A sigma of 0 means "not given": the solver then uses its NoiseModel default for that kind.
//
// The kinds are registered once, in MeasurementKinds and PerKind below; everything generic (views,
// copies, linear systems, robust weights, tracker rows, the CRLB, epoch assembly, records) iterates
// with for_each_kind, and the model of each kind is models::Model<K> (models/kinds.hpp).
#pragma once

#include <algorithm>
#include <array>
#include <span>
#include <string>
#include <string_view>
#include <tuple>
#include <variant>
#include <vector>

#include "rtls/core/rx_diagnostics.hpp"
#include "rtls/core/types.hpp"

namespace rtls {

/// Range (TOA / two-way ranging) to one anchor: range = |p − anchor| + noise.
struct RangeMeas {
  static constexpr std::string_view kName = "range";
  static constexpr int kRows = 1;
  int anchor = -1;
  double range = 0.0;     ///< m
  double sigma = 0.0;     ///< m, 1σ; 0 = default
  double weight = 1.0;    ///< extra information weight (NLOS mitigation hook): σ_eff = σ / sqrt(weight)
  double quality = kNaN;  ///< optional receiver quality indicator, carried through
};

/// Range difference (TDOA) between anchors A and B: ddiff = |p − B| − |p − A| + noise
/// (the UTIL / Crazyflie convention; A is the reference of the pair).
struct TdoaMeas {
  static constexpr std::string_view kName = "tdoa";
  static constexpr int kRows = 1;
  int anchor_a = -1;
  int anchor_b = -1;
  double ddiff = 0.0;  ///< m
  double sigma = 0.0;  ///< m, 1σ of the difference itself; 0 = default
  double weight = 1.0;
  double quality = kNaN;
};

/// Angle of arrival at a location sensor. Azimuth θ in the XY plane from +X (towards +Y); elevation φ
/// from +Z (a polar angle: 0 = straight up, π/2 = horizontal). Direction u = (sinφcosθ, sinφsinθ, cosφ).
struct AoaMeas {
  static constexpr std::string_view kName = "aoa";
  static constexpr int kRows = 2;  // azimuth, elevation
  int sensor = -1;
  double azimuth = 0.0;    ///< rad
  double elevation = 0.0;  ///< rad, from +Z
  double sigma = 0.0;      ///< rad, 1σ of each angle; 0 = default
  double weight = 1.0;
  double quality = kNaN;
};

/// Height of the tag in the site frame: a barometric altitude referred to the site, or a known
/// mounting height. z = p_z + noise; it involves no anchor.
struct HeightMeas {
  static constexpr std::string_view kName = "height";
  static constexpr int kRows = 1;
  double z = 0.0;      ///< m, site frame
  double sigma = 0.0;  ///< m, 1σ; 0 = default
  double weight = 1.0;
  double quality = kNaN;
};

// ---- the registry ---------------------------------------------------------------------------------------
// Adding a kind: its record above (kName, kRows, fields with sigma/weight/quality), one line in
// MeasurementKinds, one member in PerKind and in for_each_kind, and its model (models/kinds.hpp).

/// Every kind, in row order (ranges, then TDOAs, then AoAs …): the order of stacked rows and of the
/// `used` bits of a fix.
using MeasurementKinds = std::tuple<RangeMeas, TdoaMeas, AoaMeas, HeightMeas>;

/// One measurement of any kind (records read from files, tracker rows).
using AnyMeasurement =
    decltype(std::apply([](auto... k) { return std::variant<decltype(k)...>{}; }, MeasurementKinds{}));

/// The kName of the kind at a variant index of AnyMeasurement ("" beyond the last).
constexpr std::string_view kind_name(size_t index) {
  std::string_view out;
  size_t i = 0;
  std::apply([&](auto... k) { ((out = i++ == index ? decltype(k)::kName : out), ...); }, MeasurementKinds{});
  return out;
}

inline constexpr int kMaxRowsPerMeasurement = 2;
static_assert(std::apply([](auto... k) { return ((decltype(k)::kRows <= kMaxRowsPerMeasurement) && ...); },
                         MeasurementKinds{}));

/// One list of each kind, in a container template C (a span, a vector, a fixed-capacity array).
template <template <class> class C>
struct PerKind {
  C<RangeMeas> ranges{};
  C<TdoaMeas> tdoas{};
  C<AoaMeas> aoas{};
  C<HeightMeas> heights{};
};

/// Calls f(list) for each kind's list of a PerKind (or of anything with the same members), in row order.
template <class P, class F>
constexpr void for_each_kind(P&& p, F&& f) {
  f(p.ranges);
  f(p.tdoas);
  f(p.aoas);
  f(p.heights);
}

/// The same over two PerKinds side by side: f(list_of_p, list_of_q).
template <class P, class Q, class F>
constexpr void for_each_kind(P&& p, Q&& q, F&& f) {
  f(p.ranges, q.ranges);
  f(p.tdoas, q.tdoas);
  f(p.aoas, q.aoas);
  f(p.heights, q.heights);
}

namespace detail {
template <class T>
using KindPtr = T*;
// PerKind, for_each_kind and MeasurementKinds list the kinds in the same order.
consteval bool kinds_in_order() {
  PerKind<KindPtr> p{};
  size_t i = 0;
  bool ok = true;
  for_each_kind(p, [&](auto* q) {
    using K = std::remove_pointer_t<decltype(q)>;
    ok = ok && AnyMeasurement{std::in_place_type<K>}.index() == i++;
  });
  return ok && i == std::tuple_size_v<MeasurementKinds>;
}
static_assert(kinds_in_order(),
              "PerKind, for_each_kind and MeasurementKinds must list the same kinds in order");
}  // namespace detail

/// The kind held by a list (span, vector, …) of it.
template <class List>
using KindOf = std::remove_cvref_t<decltype(*std::declval<List&>().data())>;

template <class T>
using ConstSpan = std::span<const T>;
template <class T>
using List = std::vector<T>;

/// Fixed-capacity list of one kind (no heap), with the data()/size() of a container.
template <class K>
struct FixedList {
  std::array<K, kMaxMeasurements> items;
  size_t n = 0;
  const K* data() const { return items.data(); }
  K* data() { return items.data(); }
  size_t size() const { return n; }
  K& operator[](size_t i) { return items[i]; }
  const K& operator[](size_t i) const { return items[i]; }
};

/// Measurements in one PerKind, and the scalar rows they stack into (an AoA is two rows).
template <class P>
int count_of(const P& p) {
  int n = 0;
  for_each_kind(p, [&](const auto& l) { n += static_cast<int>(l.size()); });
  return n;
}
template <class P>
int rows_of(const P& p) {
  int n = 0;
  for_each_kind(p, [&](const auto& l) { n += static_cast<int>(l.size()) * KindOf<decltype(l)>::kRows; });
  return n;
}

/// Non-owning view of one epoch's measurements; what every solver takes.
struct MeasurementView : PerKind<ConstSpan> {
  MeasurementView() = default;
  /// Lists in row order; MeasurementView({}, tdoas) for the TDOAs alone.
  MeasurementView(ConstSpan<RangeMeas> r, ConstSpan<TdoaMeas> t = {}, ConstSpan<AoaMeas> a = {},
                  ConstSpan<HeightMeas> h = {})
      : PerKind<ConstSpan>{r, t, a, h} {}
  int count() const { return count_of(*this); }
  /// Scalar rows in a stacked system (an AoA is two rows).
  int rows() const { return rows_of(*this); }
};

/// The view of any PerKind-shaped storage.
template <class P>
MeasurementView view_of(const P& p) {
  MeasurementView v;
  for_each_kind(v, p, [](auto& s, const auto& l) { s = {l.data(), l.size()}; });
  return v;
}

/// A fixed-capacity copy of a view, whose records can be changed (weights, sigmas) without heap use.
struct MeasurementArrays : PerKind<FixedList> {
  MeasurementArrays() = default;
  explicit MeasurementArrays(const MeasurementView& m) {
    for_each_kind(*this, m, [](auto& copy, const auto& list) {
      copy.n = std::min(list.size(), copy.items.size());
      std::copy(list.begin(), list.begin() + static_cast<std::ptrdiff_t>(copy.n), copy.items.begin());
    });
  }
  MeasurementView view() const { return view_of(*this); }
};

/// Measurements of one tag that belong to one position fix (one blink or one ranging round).
struct Epoch : PerKind<List> {
  double t = 0.0;  ///< s
  std::string tag;
  /// Receive registers per anchor link, if the source sent them (the live ingest): what NLOS
  /// identification reads (engine/channel_stage.hpp). At most one per anchor.
  std::vector<LinkDiagnostics> diagnostics;

  MeasurementView view() const { return view_of(*this); }
  int count() const { return count_of(*this); }
  void add(const AnyMeasurement& m) {
    std::visit([&](const auto& k) { list<std::remove_cvref_t<decltype(k)>>().push_back(k); }, m);
  }
  void clear() {
    for_each_kind(*this, [](auto& l) { l.clear(); });
    diagnostics.clear();
  }
  /// The diagnostics of an anchor's link, or nullptr.
  const LinkDiagnostics* diagnostics_of(int anchor) const {
    for (const LinkDiagnostics& d : diagnostics)
      if (d.anchor == anchor) return &d;
    return nullptr;
  }
  /// The list of kind K.
  template <class K>
  std::vector<K>& list() {
    std::vector<K>* out = nullptr;
    for_each_kind(*this, [&](auto& l) {
      if constexpr (std::is_same_v<KindOf<decltype(l)>, K>) out = &l;
    });
    return *out;
  }
};

}  // namespace rtls

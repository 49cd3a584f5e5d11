// Anchors (and AoA location sensors, which are anchors that measure angles). An id is a string; integer
// ids of the real datasets are kept as their decimal text so that "7" and 7 name the same anchor.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "rtls/core/types.hpp"

namespace rtls {

struct Anchor {
  std::string id;
  Vec3 position = Vec3::Zero();  ///< metres, site frame
  double antenna_delay = 0.0;    ///< seconds; applied by the ranging layer, carried here for I/O
};

/// Ordered set of anchors with O(1) lookup by id. Solvers refer to anchors by index into this set.
class AnchorSet {
 public:
  AnchorSet() = default;
  explicit AnchorSet(std::vector<Anchor> anchors);

  /// Adds an anchor and returns its index, or std::nullopt if the id is already present.
  std::optional<int> add(Anchor anchor);
  /// Index of the anchor with this id.
  std::optional<int> find(std::string_view id) const;

  int size() const { return static_cast<int>(anchors_.size()); }
  bool empty() const { return anchors_.empty(); }
  const Anchor& operator[](int index) const { return anchors_[static_cast<size_t>(index)]; }
  const Vec3& position(int index) const { return anchors_[static_cast<size_t>(index)].position; }
  std::span<const Anchor> all() const { return anchors_; }

 private:
  std::vector<Anchor> anchors_;
  std::unordered_map<std::string, int> index_;
};

}  // namespace rtls

#include "rtls/core/anchor.hpp"

namespace rtls {

AnchorSet::AnchorSet(std::vector<Anchor> anchors) {
  for (auto& a : anchors) add(std::move(a));
}

std::optional<int> AnchorSet::add(Anchor anchor) {
  const int index = size();
  auto [it, inserted] = index_.emplace(anchor.id, index);
  if (!inserted) return std::nullopt;
  anchors_.push_back(std::move(anchor));
  return index;
}

std::optional<int> AnchorSet::find(std::string_view id) const {
  auto it = index_.find(std::string(id));
  if (it == index_.end()) return std::nullopt;
  return it->second;
}

}  // namespace rtls

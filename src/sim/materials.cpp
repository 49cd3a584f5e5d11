#include "rtls/sim/materials.hpp"

#include <algorithm>
#include <cmath>

namespace rtls::sim {

const std::vector<Material>& default_materials() {
  // Dielectric excess from (n − 1)·L with n ≈ 2.5 (glass), 1.6 (dry wood), 2.5 (concrete). Metal passes
  // nothing: the first path is a reflection, modelled as a persistent log-normal excess. The human body
  // numbers reproduce the Bielefeld blocked-anchor logs (+0.1 … +1.6 m, σ 5–85 cm; positioning-
  // algorithms.md §11): median 0.35 m, log-σ 0.75, per-measurement spread 30 % of the link's excess.
  static const std::vector<Material> m = {
      {"glass", 1.5, 0.0, 0.0, 0.002, 0.0, 2.0, 0.0},      {"wood", 0.6, 0.01, 0.5, 0.004, 0.1, 3.0, 20.0},
      {"concrete", 1.5, 0.08, 0.6, 0.02, 0.2, 10.0, 60.0}, {"metal", 0.0, 0.10, 0.5, 0.01, 0.1, 25.0, 0.0},
      {"human", 0.0, 0.35, 0.75, 0.02, 0.3, 10.0, 0.0},
  };
  return m;
}

double refracted_slab_excess(double n, double thickness, double cos_incidence) {
  // Snell: sin θ = n sin θ'. The optical path inside, n·t/cos θ', replaces the free-space path of its
  // projection on the ray, (t/cos θ')·cos(θ − θ'); the difference is t·(n cos θ' − cos θ).
  const double c = std::clamp(cos_incidence, 0.0, 1.0);
  return thickness * (std::sqrt(n * n - 1.0 + c * c) - c);
}

std::optional<Material> find_material(const std::vector<Material>& materials, std::string_view name) {
  const auto it =
      std::find_if(materials.begin(), materials.end(), [&](const Material& x) { return x.name == name; });
  if (it == materials.end()) return std::nullopt;
  return *it;
}

}  // namespace rtls::sim

// What a wall or a body does to a UWB signal that crosses it: the extra path length the first
// detected path gets (NLOS excess delay × c) and the attenuation of the direct path.
//   excess = excess_per_m · L + X_link + N(0, (excess_jitter + excess_jitter_rel·X_link)²), clipped ≥ 0
// L is the length of the direct path inside the material; X_link ~ LogNormal(ln excess_median,
// excess_log_sigma) is drawn once per (link, obstacle) so that a static geometry keeps its bias (the
// persistent NLOS bias of the fire-rescue and Bielefeld experiments), and the jitter is per measurement.
// A `refraction` material (a glass pane or floor slab) replaces excess_per_m · L by the delay of the
// refracted ray when the path passes through two parallel faces of thickness t at incidence θ:
//   excess = t · (sqrt(n² − sin²θ) − cos θ),  n = 1 + excess_per_m
// ((n − 1)·t at normal incidence, bounded by t·sqrt(n² − 1) at grazing incidence, where the straight
// chord t / cos θ would grow without bound).
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace rtls::sim {

struct Material {
  std::string name;
  double excess_per_m = 0.0;       ///< m of excess per m traversed ((n − 1) of a dielectric)
  double excess_median = 0.0;      ///< m, median of the persistent random excess per crossing (0 = none)
  double excess_log_sigma = 0.0;   ///< σ of ln X_link
  double excess_jitter = 0.0;      ///< m, per-measurement 1σ spread added when crossed
  double excess_jitter_rel = 0.0;  ///< extra per-measurement 1σ as a fraction of X_link
  double attenuation_db = 0.0;     ///< dB of direct-path loss per crossing
  double attenuation_db_per_m = 0.0;
  bool refraction = false;  ///< thin-slab crossings take the refracted-ray delay (see above)
};

/// Excess path (m) of a plane wave through a parallel-sided slab: t·(sqrt(n² − 1 + cos²θ) − cos θ).
double refracted_slab_excess(double n, double thickness, double cos_incidence);

/// glass, wood, concrete, metal, human (body): the defaults documented in docs/simulation.md.
const std::vector<Material>& default_materials();

/// The default material of that name, or nullopt.
std::optional<Material> find_material(const std::vector<Material>& materials, std::string_view name);

}  // namespace rtls::sim

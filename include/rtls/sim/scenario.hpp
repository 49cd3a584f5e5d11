// A simulation scenario: the site (volume, floors, obstacles and their materials), the anchors with
// their clocks, the synchronisation, the tags with their trajectories, the measurement scheme and the
// noise. Loaded from YAML (reference: docs/simulation.md); a bad file throws ScenarioError whose
// message names the file, the key path and the problem, e.g.
//   scenario.yaml: anchors[2].clock.drift_ppm: expected a number
#pragma once

#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "rtls/core/types.hpp"
#include "rtls/ranging/twr_intervals.hpp"
#include "rtls/sim/clock.hpp"
#include "rtls/sim/materials.hpp"
#include "rtls/sim/noise.hpp"
#include "rtls/sim/obstacles.hpp"
#include "rtls/sim/trajectory.hpp"

namespace rtls::sim {

class ScenarioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct SiteSpec {
  Vec3 min = Vec3::Zero(), max = Vec3::Zero();  ///< m, the volume (plots, random-walk bounds)
  std::vector<double> floors;                   ///< floor heights, m (empty = single-level site)
  std::vector<Box> obstacles;
};

struct AnchorSpec {
  std::string id;
  Vec3 position = Vec3::Zero();      ///< m, where the radio is
  Vec3 survey_error = Vec3::Zero();  ///< m, surveyed − true: anchors.csv gets position + survey_error
  double antenna_delay = 0.0;        ///< s, the calibrated value written to anchors.csv
  double antenna_delay_error = 0.0;  ///< s, true − calibrated; a constant bias of this anchor's time stamps
  ClockModel clock;
  bool aoa = false;              ///< an AoA location sensor
  double azimuth_sigma = 0.0;    ///< rad
  double elevation_sigma = 0.0;  ///< rad
};

/// A barometer on the tag: one height per epoch, z of the antenna + bias + white noise of sigma.
struct BarometerSpec {
  bool enabled = false;
  double sigma = 0.3;  ///< m, 1σ of one reading (also the sigma the reading carries)
  double bias = 0.0;   ///< m, a constant offset (reference pressure error, drift over the run)
};

struct TagSpec {
  std::string id;
  TrajectorySpec trajectory;  ///< the tag's reference point: what truth.csv records
  CarrierSpec carrier;
  ClockModel clock;
  /// m, the antenna's phase centre relative to the reference point (a tag standing on a floor mark
  /// radiates from above it): the signals leave from trajectory + antenna_offset.
  Vec3 antenna_offset = Vec3::Zero();
  BarometerSpec barometer;
};

enum class SchemeKind { kTwr, kTdoa, kAoa };

struct SchemeSpec {
  SchemeKind kind = SchemeKind::kTwr;
  double rate = 10.0;  ///< Hz: ranging rounds (TWR), blinks (TDOA) or angle sets (AoA) per tag
  ranging::TwrMethod variant = ranging::TwrMethod::kAltDs;  ///< the names of `rtls twr --method`
  double reply_time = 0.4e-3;       ///< s, t_pB of the responder (SS, DS); t_pA of the initiator for DS
  double reply_time_a = 0.4e-3;     ///< s, DS only
  double blink_jitter = 0.1;        ///< fraction of the period by which a blink time is randomised
  bool aloha = true;                ///< overlapping blinks of different tags collide and are lost
  double frame_duration = 150e-6;   ///< s, air time of one blink
  double packet_loss = 0.0;         ///< probability that one reception is lost
  double sensitivity_dbm = -110.0;  ///< a reception weaker than this is lost
  int inter_anchor_rounds = 0;      ///< ranging rounds between every anchor pair (inter_anchor.csv)
};

struct NoiseSpec {
  RangeNoise range;
  double arrival_jitter = 50e-12;   ///< s, 1σ per TDOA arrival
  double timestamp_resolution = 0;  ///< s, quantisation of each raw time stamp (DW1000: 15.65 ps)
  double nlos_angle_factor = 3.0;   ///< AoA σ multiplier when the direct path is obstructed
};

struct Scenario {
  std::string name;
  std::string description;
  SiteSpec site;
  std::vector<Material> materials;  ///< defaults plus the file's overrides and additions
  std::vector<AnchorSpec> anchors;
  SyncModel sync;
  std::vector<TagSpec> tags;
  SchemeSpec scheme;
  NoiseSpec noise;
  double duration = 10.0;  ///< s
  uint64_t seed = 1;       ///< default seed (the CLI's --seed overrides it)
  std::string yaml;        ///< the text it was loaded from (copied to the output folder)
};

/// Parses YAML text; `file` names it in error messages.
Scenario parse_scenario(std::string_view yaml, std::string_view file);
/// Reads and parses a file (ScenarioError if it cannot be read).
Scenario load_scenario(const std::filesystem::path& path);

/// Names of the built-in scenarios (files `<name>.yaml` in the scenario directory).
const std::vector<std::string>& builtin_scenarios();
/// A file path as given, or `<dir>/<name>.yaml` in the first directory that has it; ScenarioError
/// listing the built-in names otherwise.
std::filesystem::path resolve_scenario(std::string_view name_or_file,
                                       const std::vector<std::filesystem::path>& dirs);

}  // namespace rtls::sim

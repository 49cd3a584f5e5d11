// Scenario files: every built-in one loads; a bad file fails naming the key path and the problem.
#include "rtls/sim/scenario.hpp"

#include <gtest/gtest.h>

#include <string>

#include "rtls/sim/fire_rescue.hpp"
#include "support/test_support.hpp"

namespace rtls::sim {
namespace {

std::string error_of(const std::string& yaml) {
  try {
    parse_scenario(yaml, "scenario.yaml");
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "no error";
}

const char* kMinimal = R"(
anchors:
  - {id: a, position: [0, 0, 2]}
  - {id: b, position: [5, 0, 2]}
  - {id: c, position: [0, 5, 2], clock: {drift_ppm: 2}}
tags:
  - {id: t, trajectory: {kind: static, points: [[1, 1, 1]]}}
scheme: {kind: twr}
)";

TEST(Scenario, EveryBuiltInScenarioLoads) {
  const std::vector<std::filesystem::path> dirs = {test::source_dir() / "scenarios"};
  for (const auto& name : builtin_scenarios()) {
    const Scenario s = load_scenario(resolve_scenario(name, dirs));
    EXPECT_EQ(s.name, name);
    EXPECT_FALSE(s.tags.empty());
    EXPECT_GE(s.anchors.size(), 4u);
  }
}

TEST(Scenario, FireRescueMatchesThePaper) {
  const Scenario s = load_scenario(test::source_dir() / "scenarios" / "fire-rescue.yaml");
  ASSERT_EQ(s.site.floors.size(), 10u);
  EXPECT_NEAR(s.site.floors[1] - s.site.floors[0], 0.20, 1e-12);
  EXPECT_DOUBLE_EQ(s.anchors[0].position.z(), 2.85);
  for (size_t i = 1; i < 4; ++i) EXPECT_DOUBLE_EQ(s.anchors[i].position.z(), 0.50);
  EXPECT_EQ(s.sync.kind, SyncKind::kFibre);
  EXPECT_DOUBLE_EQ(s.sync.tdc_resolution, 25e-12);
  EXPECT_EQ(s.scheme.kind, SchemeKind::kTdoa);
  ASSERT_EQ(s.tags.size(), 4u);
  // The YAML and the site of fire_rescue.hpp (used by rtls demo and the CRLB tests) are one site.
  const FireRescueSite site = fire_rescue_site();
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(s.anchors[static_cast<size_t>(i)].id, site.anchors[i].id);
    EXPECT_EQ(s.anchors[static_cast<size_t>(i)].position, site.anchors.position(i));
    EXPECT_EQ(s.tags[static_cast<size_t>(i)].trajectory.points[0], site.test_points[static_cast<size_t>(i)]);
  }
  EXPECT_DOUBLE_EQ(s.sync.tdc_resolution, site.tdc_resolution);
}

TEST(Scenario, MinimalFileGetsDefaults) {
  const Scenario s = parse_scenario(kMinimal, "m.yaml");
  EXPECT_EQ(s.anchors.size(), 3u);
  EXPECT_DOUBLE_EQ(s.anchors[2].clock.drift_ppm, 2.0);
  EXPECT_EQ(s.scheme.variant, ranging::TwrMethod::kAltDs);
  EXPECT_DOUBLE_EQ(s.scheme.rate, 10.0);
  EXPECT_EQ(s.materials.size(), default_materials().size());
}

TEST(Scenario, ErrorsNameTheKeyPathAndTheProblem) {
  std::string y = kMinimal;
  y.replace(y.find("drift_ppm: 2"), 12, "drift_ppm: fast");
  EXPECT_EQ(error_of(y), "scenario.yaml: anchors[2].clock.drift_ppm: expected a number, got 'fast'");

  y = kMinimal;
  y.replace(y.find("drift_ppm: 2"), 12, "drift: 2");
  EXPECT_NE(error_of(y).find("scenario.yaml: anchors[2].clock.drift: unknown key"), std::string::npos);

  y = kMinimal;
  y.replace(y.find("[5, 0, 2]"), 9, "[5, 0]");
  EXPECT_EQ(error_of(y), "scenario.yaml: anchors[1].position: expected a list of 3 numbers [x, y, z]");

  y = kMinimal;
  y.replace(y.find("id: b"), 5, "id: a");
  EXPECT_EQ(error_of(y), "scenario.yaml: anchors[1].id: duplicate anchor id 'a'");

  y = kMinimal;
  y.replace(y.find("kind: twr"), 9, "kind: radar");
  EXPECT_EQ(error_of(y),
            "scenario.yaml: scheme.kind: unknown value 'radar' (expected one of: twr, tdoa, aoa)");

  y = std::string(kMinimal) +
      "site:\n  obstacles:\n    - {min: [0, 0, 0], max: [1, 1, 1], material: cheese}\n";
  EXPECT_NE(error_of(y).find("site.obstacles[0].material: unknown material 'cheese'"), std::string::npos);

  y = std::string(kMinimal) + "site:\n  obstacles:\n    - {min: [0, 0, 0], max: [1, 0, 1], material: wood}\n";
  EXPECT_NE(error_of(y).find("site.obstacles[0].max: every coordinate"), std::string::npos);

  y = kMinimal;
  y.replace(y.find("scheme: {kind: twr}"), 19, "scheme: {kind: twr, packet_loss: 1.5}");
  EXPECT_EQ(error_of(y), "scenario.yaml: scheme.packet_loss: must be in [0, 1]");

  y = kMinimal;
  y.replace(y.find("scheme: {kind: twr}"), 19, "");
  EXPECT_EQ(error_of(y), "scenario.yaml: scheme: missing");

  y = kMinimal;
  y.replace(y.find("scheme: {kind: twr}"), 19, "scheme: {kind: aoa}");
  EXPECT_EQ(error_of(y), "scenario.yaml: scheme.kind: aoa needs anchors with an 'aoa' entry");

  EXPECT_NE(error_of("anchors: [\n").find("scenario.yaml:"), std::string::npos);
  EXPECT_NE(error_of("anchors: [\n").find("YAML syntax error"), std::string::npos);
  EXPECT_EQ(error_of("- 1\n- 2\n"),
            "scenario.yaml: (top level): expected a mapping with site, anchors, tags, scheme");
}

TEST(Scenario, MaterialsCanBeOverriddenAndAdded) {
  const std::string y =
      std::string(kMinimal) + "materials:\n  glass: {excess_per_m: 2.0}\n  foam: {attenuation_db: 1}\n";
  const Scenario s = parse_scenario(y, "m.yaml");
  EXPECT_DOUBLE_EQ(find_material(s.materials, "glass")->excess_per_m, 2.0);
  EXPECT_DOUBLE_EQ(find_material(s.materials, "glass")->attenuation_db, 2.0);  // untouched field stays
  EXPECT_DOUBLE_EQ(find_material(s.materials, "foam")->attenuation_db, 1.0);
}

TEST(Scenario, ResolveNamesAndFiles) {
  const std::vector<std::filesystem::path> dirs = {test::source_dir() / "scenarios"};
  EXPECT_EQ(resolve_scenario("fire-rescue", dirs).filename(), "fire-rescue.yaml");
  try {
    resolve_scenario("no-such-site", dirs);
    FAIL();
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown scenario 'no-such-site'"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("sports-hall-20x40"), std::string::npos);
  }
  EXPECT_THROW(resolve_scenario("missing/file.yaml", dirs), ScenarioError);
}

}  // namespace
}  // namespace rtls::sim

// The UTIL static identification tests (../shared/data/util-nlos and its README): per test a
// `<name>_data.csv` of the tag's and the anchors' logs and a `<name>_pose.txt` of Vicon positions.
// Each test holds four links with their signal quality (SNR, power difference): anchor 1 → tag,
// anchor 2 → tag, anchor 2 → anchor 1 and anchor 1 → anchor 2. The label of a link follows the
// test's condition: in an `anTag` test the obstacle blocks anchor 1 → tag (NLOS), in an `anAn` test
// the path between the anchors (both directions NLOS); every other link, and every link of the LOS
// tests, is LOS. The columns of a data file are padded at their ends and are not simultaneous
// across columns, so a reading pairs the SNR and power difference of one link in one row only.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "rtls/io/channel_table_io.hpp"
#include "rtls/io/diagnostics.hpp"

namespace rtls::io {

struct UtilStaticLink {
  ChannelRow row;    ///< snr and power_dif of one packet, and its label
  int test = 0;      ///< index into the tests
  std::string link;  ///< "an1-tag", "an2-tag", "an2-an1", "an1-an2"
};

struct UtilStaticTest {
  std::string name;            ///< e.g. "metal-anTag-data1"
  std::string condition;       ///< "los", "anTag" or "anAn"
  std::string material;        ///< e.g. "metal", "wooden-cabinet"; "none" for LOS tests
  double true_tdoa12 = kNaN;   ///< m, |tag − an2| − |tag − an1| from the pose file
  double median_error = kNaN;  ///< m, median(tdoa12) − true_tdoa12
  int tdoa_samples = 0;
  int links = 0;  ///< link readings read
};

struct UtilStaticData {
  std::vector<UtilStaticTest> tests;  ///< in name order
  std::vector<UtilStaticLink> links;
};

/// Every `<name>_data.csv` of the folder with its pose file: the two anchor → tag links, and with
/// `anchor_links` the two between the anchors too (their receivers are anchors, not the tag: another
/// domain). A missing pose file or anchor line is fatal for that test (reported, the test skipped);
/// bad cells are reported and skipped.
UtilStaticData read_util_static(const std::filesystem::path& dir, Diagnostics& diag,
                                bool anchor_links = false);

}  // namespace rtls::io

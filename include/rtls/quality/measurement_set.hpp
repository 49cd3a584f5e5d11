// A measurement *set*: which measurements a tag at some point would produce — ranges to which anchors,
// which TDOA pairs, which AoA sensors — with their 1σ, but without measured values. It is stored in the
// ordinary measurement records of every kind (RangeMeas, TdoaMeas, AoaMeas, …) with the values left at 0, so
// that everything in the quality layer takes a MeasurementView and the bound of an actual epoch
// (Epoch::view()) is computed by the same code: the measured values are never read.
//
// Indices refer to one AnchorSet. AoA sensors are anchors too: for a hybrid set put the anchors and the
// sensors into one AnchorSet and build the parts against it.
#pragma once

#include <vector>

#include "rtls/core/anchor.hpp"
#include "rtls/core/measurement.hpp"

namespace rtls::quality {

struct MeasurementSet : PerKind<List> {
  MeasurementView view() const { return view_of(*this); }
  int count() const { return count_of(*this); }
  /// Adds the measurements of another set (hybrid sets: toa + tdoa + aoa against one AnchorSet).
  MeasurementSet& append(const MeasurementSet& other);
};

/// A range (TOA / TWR) to every anchor, each with 1σ = sigma (m).
MeasurementSet toa_set(const AnchorSet& anchors, double sigma);

/// Every anchor against the reference anchor ref_index: ddiff(ref, i) = |p − a_i| − |p − a_ref|.
/// sigma_per_arrival (m) is the noise of one anchor's arrival time, in metres; each difference gets
/// sigma = √2·sigma_per_arrival, and under TdoaNoise::kCorrelated (the NoiseModel default)
/// models::noise_covariance turns that back into Q = σ²(I + 11ᵀ) with σ = sigma_per_arrival.
/// An out-of-range ref_index is kept in the pairs, so that every evaluation of the set reports
/// kInvalidInput ("tdoa refers to an unknown anchor") instead of silently using another reference.
MeasurementSet tdoa_set_common_reference(const AnchorSet& anchors, int ref_index, double sigma_per_arrival);

/// All M(M−1)/2 pairs (a < b), each with sigma = √2·sigma_per_arrival. Under kCorrelated noise the
/// differences are redundant (Q has rank M − 1); the CRLB then uses the pseudo-inverse of Q and equals
/// the common-reference bound (see crlb.hpp).
MeasurementSet tdoa_set_all_pairs(const AnchorSet& anchors, double sigma_per_arrival);

/// Azimuth and elevation at every sensor, each angle with 1σ = sigma (rad).
MeasurementSet aoa_set(const AnchorSet& sensors, double sigma);

}  // namespace rtls::quality

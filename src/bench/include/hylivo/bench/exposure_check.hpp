#pragma once
// A run's inverse-exposure estimate (frames.csv `inv_exposure`) against the
// simulator's exposure · gain · light of each image (exposure.csv): used by
// `hylivo eval --exposure` and by the report for simulated sequences.
#include <hylivo/bench/csv_table.hpp>
#include <hylivo/eval/exposure.hpp>

namespace hylivo::bench {

struct ExposureCheck {
  eval::ExposureTracking tracking;  ///< changes over 1 s
  bool light_column = false;        ///< exposure.csv had `light` (else light changes count as errors)
};

/// Pairs the camera steps of `frames` with the rows of `exposure` by stamp
/// (to the millisecond). Throws hylivo::Error(kBadData) when a table lacks
/// its columns or fewer than 3 images pair up.
ExposureCheck check_exposure(const CsvTable& exposure, const CsvTable& frames);

}  // namespace hylivo::bench

#pragma once
#include <string>

#include <hylivo/common/frame_stats.hpp>

namespace hylivo {

/// "stamp,kind,<every column name>\n"
std::string frame_stats_csv_header();
/// Appends one CSV line (stamp in seconds; empty cell for an unset column).
/// Reuses `buffer`'s capacity: no allocation once it has grown.
void append_frame_stats_csv(std::string& buffer, const FrameStats& row);

}  // namespace hylivo

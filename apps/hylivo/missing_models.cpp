// The one line `demo` and `bench` print for a configuration skipped because
// its weights are missing: which models, and the command that gets them.
#include <string>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <hylivo/common/error.hpp>
#include <hylivo/features/models.hpp>
#include <hylivo/features/pairs.hpp>

#include "command.hpp"

namespace hylivo::cli {

std::string skipped_configuration_line(const std::string& configuration, const std::string& reason) {
  std::string missing, shipped;
  std::vector<std::string> fetch;
  try {
    for (const std::string_view key : features::find_pair(configuration).models) {
      if (key.empty() || features::find_model(key, {})) continue;
      missing += (missing.empty() ? "" : ", ") + std::string(key);
      if (features::model_spec(key).ships_with_hylivo()) {
        shipped = features::model_fetch_command(features::model_spec(key));
      } else {
        fetch.emplace_back(key);
      }
    }
  } catch (const Error&) {
    // Not a feature pair (lio, sd): fall through to the run's own reason.
  }
  if (missing.empty()) return fmt::format("skipped {}: {}", configuration, reason);
  const std::string get = fetch.empty() ? shipped : fmt::format("hylivo models fetch {}", fmt::join(fetch, " "));
  return fmt::format("skipped {}: model{} {} missing; get {} with: {}", configuration,
                     missing.find(',') == std::string::npos ? "" : "s", missing,
                     missing.find(',') == std::string::npos ? "it" : "them", get);
}

}  // namespace hylivo::cli

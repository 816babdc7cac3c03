// hylivo ros in a build without Debian's ROS1 packages: says how to get it.
#include <hylivo/common/error.hpp>

#include "command.hpp"

namespace hylivo::cli {
namespace {

void setup(CLI::App& app) {
  app.allow_extras();
  app.callback([] {
    fail(ErrorCode::kUsage, "this hylivo was built without ROS1; run it as './hylivo ros ...', which installs "
                            "Debian's ROS1 packages (deps/optional/ros.txt) and rebuilds with the node");
  });
}

const bool registered = register_command({"ros", "live ROS1 node (needs Debian's ROS1 packages: ./hylivo ros)", 22, &setup});

}  // namespace
}  // namespace hylivo::cli

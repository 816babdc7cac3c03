// hylivo info BAG...: topics, message types, md5s, counts, rates and time span
// of ROS1 bags (like `rosbag info`); several bags also get a combined total.
#include <cmath>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <hylivo/io/bag_info.hpp>

#include "command.hpp"

namespace hylivo::cli {
namespace {

struct InfoArgs {
  std::vector<std::string> bags;
  bool json = false;
  bool no_read = false;
  int threads = 2;
};

nlohmann::json to_json(const io::BagInfo& b) {
  nlohmann::json topics = nlohmann::json::array();
  for (const auto& t : b.topics) {
    topics.push_back({{"topic", t.topic},
                      {"type", t.datatype},
                      {"md5", t.md5},
                      {"count", t.count},
                      {"rate_hz", std::round(t.rate_hz() * 1e6) / 1e6},  // 1 µHz resolution: no 199.99999999999997
                      {"first_s", to_seconds(t.first)},
                      {"last_s", to_seconds(t.last)}});
  }
  nlohmann::json read = nlohmann::json::object();
  for (const auto& [c, r] : b.read) {
    read[c] = {{"bag_bytes", r.bag_bytes},
               {"messages", r.messages},
               {"seconds", r.seconds},
               {"mb_per_s", r.mb_per_s()},
               {"messages_per_s", r.messages_per_s()},
               {"threads", b.read_threads}};
  }
  return {{"path", b.path.string()},
          {"version", b.version},
          {"size_bytes", b.size_bytes},
          {"start_s", to_seconds(b.start)},
          {"end_s", to_seconds(b.end)},
          {"duration_s", b.duration_s()},
          {"messages", b.messages},
          {"compression", b.chunks_by_compression},
          {"compressed_bytes", b.compressed_bytes},
          {"uncompressed_bytes", b.uncompressed_bytes},
          {"recovered", b.recovered},
          {"warnings", b.warnings},
          {"read", read},
          {"topics", topics}};
}

void run_info(const InfoArgs& args) {
  std::vector<io::BagInfo> infos;
  io::BagInfoOptions options;
  options.measure_read = !args.no_read;
  options.reader.threads = args.threads;
  for (const auto& bag : args.bags) infos.push_back(io::read_bag_info(bag, options));
  if (args.json) {
    nlohmann::json j = {{"bags", nlohmann::json::array()}};
    for (const auto& b : infos) j["bags"].push_back(to_json(b));
    if (infos.size() > 1) j["total"] = to_json(io::combine_bag_info(infos));
    fmt::print("{}\n", j.dump(2));
    return;
  }
  for (std::size_t i = 0; i < infos.size(); ++i) {
    fmt::print("{}{}", i > 0 ? "\n" : "", io::format_bag_info(infos[i]));
  }
  if (infos.size() > 1) fmt::print("\n{}", io::format_bag_info(io::combine_bag_info(infos)));
}

void setup_info(CLI::App& app) {
  auto args = std::make_shared<InfoArgs>();
  app.add_option("bags", args->bags, "ROS1 bag file(s); several are also summed as one sequence")->required();
  app.add_flag("--json", args->json, "print JSON instead of text");
  app.add_flag("--no-read", args->no_read, "index only: do not read every message to measure the read throughput");
  app.add_option("--threads", args->threads, "threads decompressing chunks for the read (0: one, on the main thread)")
      ->capture_default_str()
      ->check(CLI::Range(0, 64));
  app.callback([args] { run_info(*args); });
}

const bool registered =
    register_command({"info", "show topics, types, md5s, counts, rates and time span of ROS1 bags", 30, &setup_info});

}  // namespace
}  // namespace hylivo::cli

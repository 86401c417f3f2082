// glassnav-bench: times the library's hot paths and prints one JSON object
// {"backend", "stages": [{"name", "median_us", "p90_us", "n", ...}], "peak_rss_mb"}.
#include "bench.hpp"

#include "glassnav/geometry/polygon_ops.hpp"
#include "glassnav/io/process.hpp"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <iostream>
#include <regex>

namespace glassnav::bench {
std::vector<Stage>& registry() {
  static std::vector<Stage> stages;
  return stages;
}
}  // namespace glassnav::bench

namespace {
double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<size_t>(pos);
  const size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"glassnav-bench: time glassnav's stages and print one JSON object"};
  std::string filter = ".*";
  glassnav::bench::Options options;
  bool list = false;
  app.add_option("--filter", filter, "Regular expression selecting stage names");
  app.add_option("--repeat", options.repeat, "Samples per stage (default: each stage's own)");
  app.add_flag("--quick", options.quick, "Fewer samples, for a smoke run");
  app.add_option("--seed", options.seed, "RNG seed for generated inputs");
  app.add_option("--yolo-model", options.yolo_model,
                 "YOLOv8-seg ONNX export (imgsz 640) for the yolo_seg stage (default: the tests' replica)");
  app.add_flag("--list", list, "List stage names and exit");
  CLI11_PARSE(app, argc, argv);

  auto& stages = glassnav::bench::registry();
  std::sort(stages.begin(), stages.end(), [](const auto& a, const auto& b) { return a.name < b.name; });
  std::regex re;
  try {
    re = std::regex(filter);
  } catch (const std::regex_error& e) {
    std::cerr << "glassnav-bench: --filter '" << filter << "' is not a valid regular expression\n";
    return 2;
  }
  nlohmann::json out;
  out["backend"] = glassnav::polygonBackend();
  out["seed"] = options.seed;
  out["stages"] = nlohmann::json::array();
  for (const auto& stage : stages) {
    if (!std::regex_search(stage.name, re)) continue;
    if (list) {
      std::cout << stage.name << "\n";
      continue;
    }
    std::cerr << "bench: " << stage.name << " ..." << std::endl;
    const auto result = stage.run(options);
    nlohmann::json s;
    s["name"] = stage.name;
    s["median_us"] = percentile(result.samples_us, 0.5);
    s["p90_us"] = percentile(result.samples_us, 0.9);
    s["n"] = result.samples_us.size();
    for (const auto& [key, value] : result.extra) s[key] = value;
    out["stages"].push_back(s);
  }
  if (list) return 0;
  out["peak_rss_mb"] = glassnav::peakRssMb();
  std::cout << out.dump(2) << std::endl;
  return 0;
}

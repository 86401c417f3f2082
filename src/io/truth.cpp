// truth.json: ground-truth panes of a rendered sequence.
#include "glassnav/io/truth.hpp"

#include "json_util.hpp"

namespace glassnav {

std::vector<PaneTruth> sceneTruth(const Scene& scene) {
  const auto geometries = scene.paneGeometries();
  std::vector<PaneTruth> out;
  for (std::size_t i = 0; i < scene.panes.size(); ++i) {
    PaneTruth t;
    t.id = static_cast<int>(i) + 1;
    t.corners = scene.panes[i].corners;
    t.centroid = geometries[i].centroid;
    t.normal = geometries[i].normal;
    t.glass = scene.panes[i].glass;
    out.push_back(t);
  }
  return out;
}

void writeTruthJson(const std::filesystem::path& file, const std::vector<PaneTruth>& panes) {
  using io_detail::toJson;
  io_detail::OrderedJson root;
  root["panes"] = io_detail::OrderedJson::array();
  for (const auto& p : panes) {
    io_detail::OrderedJson j;
    j["id"] = p.id;
    j["corners"] = io_detail::OrderedJson::array();
    for (const auto& c : p.corners) j["corners"].push_back(toJson(c));
    j["centroid"] = toJson(p.centroid);
    j["normal"] = toJson(p.normal);
    j["glass"] = p.glass;
    root["panes"].push_back(j);
  }
  io_detail::writeText(file, io_detail::pretty(root));
}

std::vector<PaneTruth> readTruthJson(const std::filesystem::path& file) {
  using namespace io_detail;
  const Json root = readFile(file);
  return withPrefix(file.string(), [&] {
    checkObject(root, "", {"panes"});
    const Json& panes = array(required(root, "", "panes"), "panes");
    std::vector<PaneTruth> out;
    for (std::size_t i = 0; i < panes.size(); ++i) {
      const std::string path = element("panes", i);
      checkObject(panes[i], path, {"id", "corners", "centroid", "normal", "glass"});
      PaneTruth t;
      t.id = static_cast<int>(integer(required(panes[i], path, "id"), child(path, "id")));
      const std::string cpath = child(path, "corners");
      const Json& corners = array(required(panes[i], path, "corners"), cpath);
      for (std::size_t k = 0; k < corners.size(); ++k)
        t.corners.push_back(vec3(corners[k], element(cpath, k)));
      t.centroid = vec3(required(panes[i], path, "centroid"), child(path, "centroid"));
      t.normal = vec3(required(panes[i], path, "normal"), child(path, "normal"));
      t.glass = boolean(required(panes[i], path, "glass"), child(path, "glass"));
      out.push_back(t);
    }
    return out;
  });
}

}  // namespace glassnav

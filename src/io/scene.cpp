// Scene files: validation with JSON paths, parsing (unknown keys rejected) and writing.
#include "glassnav/io/scene.hpp"

#include "json_util.hpp"

#include <cmath>
#include <sstream>

namespace glassnav {

using io_detail::child;
using io_detail::element;
using io_detail::Json;
using io_detail::OrderedJson;

namespace {
std::string show(const Eigen::Vector3d& v) {
  std::ostringstream os;
  os << "[" << v.x() << ", " << v.y() << ", " << v.z() << "]";
  return os.str();
}

void requireInside(const Eigen::AlignedBox3d& bounds, const Eigen::Vector3d& p, const std::string& path) {
  if (!p.allFinite()) fail(path, ": must be finite");
  if (!bounds.contains(p))
    fail(path, ": ", show(p), " is outside bounds ", show(bounds.min()), " .. ", show(bounds.max()));
}
}  // namespace

void Scene::validate() const {
  if (!bounds.min().allFinite() || !bounds.max().allFinite()) fail("bounds: must be finite");
  if (!(bounds.min().array() < bounds.max().array()).all())
    fail("bounds: min must be < max on every axis (got min ", show(bounds.min()), ", max ",
         show(bounds.max()), ")");
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    const auto& b = boxes[i];
    const std::string path = element("boxes", i);
    if (!b.min.allFinite()) fail(path, ".min: must be finite");
    if (!b.max.allFinite()) fail(path, ".max: must be finite");
    if (!(b.min.array() < b.max.array()).all())
      fail(path, ": min must be < max on every axis (got min ", show(b.min), ", max ", show(b.max), ")");
    for (int k = 0; k < 3; ++k)
      if (!(b.color[k] >= 0 && b.color[k] <= 1))
        fail(path, ".color[", k, "]: must be in [0, 1] (got ", b.color[k], ")");
  }
  for (std::size_t i = 0; i < panes.size(); ++i)
    io_detail::withPrefix(
        element("panes", i), [&] { return paneGeometry(panes[i]); }, ".");
  requireInside(bounds, start, "start");
  for (std::size_t i = 0; i < goals.size(); ++i) requireInside(bounds, goals[i], element("goals", i));
}

std::vector<PaneGeometry> Scene::paneGeometries() const {
  std::vector<PaneGeometry> out;
  out.reserve(panes.size());
  for (std::size_t i = 0; i < panes.size(); ++i)
    out.push_back(io_detail::withPrefix(
        element("panes", i), [&] { return paneGeometry(panes[i]); }, "."));
  return out;
}

namespace {
Scene sceneFromJson(const Json& root) {
  using namespace io_detail;
  checkObject(root, "", {"name", "bounds", "boxes", "panes", "start", "goals"});
  Scene scene;
  if (root.contains("name")) scene.name = string(root["name"], "name");
  const Json& bounds = required(root, "", "bounds");
  checkObject(bounds, "bounds", {"min", "max"});
  scene.bounds = Eigen::AlignedBox3d(vec3(required(bounds, "bounds", "min"), "bounds.min"),
                                     vec3(required(bounds, "bounds", "max"), "bounds.max"));
  if (root.contains("boxes")) {
    const Json& boxes = array(root["boxes"], "boxes");
    for (std::size_t i = 0; i < boxes.size(); ++i) {
      const std::string path = element("boxes", i);
      checkObject(boxes[i], path, {"min", "max", "color"});
      SceneBox box;
      box.min = vec3(required(boxes[i], path, "min"), child(path, "min"));
      box.max = vec3(required(boxes[i], path, "max"), child(path, "max"));
      if (boxes[i].contains("color")) box.color = vec3(boxes[i]["color"], child(path, "color"));
      scene.boxes.push_back(box);
    }
  }
  if (root.contains("panes")) {
    const Json& panes = array(root["panes"], "panes");
    for (std::size_t i = 0; i < panes.size(); ++i) {
      const std::string path = element("panes", i);
      const Json& p = panes[i];
      checkObject(p, path, {"corners", "glass", "frame", "confidence"});
      ScenePane pane;
      const std::string cpath = child(path, "corners");
      const Json& corners = array(required(p, path, "corners"), cpath);
      for (std::size_t k = 0; k < corners.size(); ++k)
        pane.corners.push_back(vec3(corners[k], element(cpath, k)));
      if (p.contains("glass")) pane.glass = boolean(p["glass"], child(path, "glass"));
      if (p.contains("frame")) pane.frame = number(p["frame"], child(path, "frame"));
      if (p.contains("confidence")) pane.confidence = number(p["confidence"], child(path, "confidence"));
      scene.panes.push_back(pane);
    }
  }
  scene.start = vec3(required(root, "", "start"), "start");
  if (root.contains("goals")) {
    const Json& goals = array(root["goals"], "goals");
    for (std::size_t i = 0; i < goals.size(); ++i) scene.goals.push_back(vec3(goals[i], element("goals", i)));
  }
  scene.validate();
  return scene;
}
}  // namespace

Scene parseScene(const std::string& json_text, const std::string& source) {
  const Json root = io_detail::parse(json_text, source);
  return io_detail::withPrefix(source, [&] { return sceneFromJson(root); });
}

Scene loadScene(const std::filesystem::path& file) {
  const Json root = io_detail::readFile(file);
  return io_detail::withPrefix(file.string(), [&] { return sceneFromJson(root); });
}

std::string sceneToJson(const Scene& scene) {
  using io_detail::toJson;
  OrderedJson root;
  root["name"] = scene.name;
  root["bounds"] = {{"min", toJson(scene.bounds.min())}, {"max", toJson(scene.bounds.max())}};
  root["boxes"] = OrderedJson::array();
  for (const auto& b : scene.boxes) {
    OrderedJson j;
    j["min"] = toJson(b.min);
    j["max"] = toJson(b.max);
    j["color"] = toJson(b.color);
    root["boxes"].push_back(j);
  }
  root["panes"] = OrderedJson::array();
  for (const auto& p : scene.panes) {
    OrderedJson j;
    j["corners"] = OrderedJson::array();
    for (const auto& c : p.corners) j["corners"].push_back(toJson(c));
    j["glass"] = p.glass;
    j["frame"] = p.frame;
    j["confidence"] = p.confidence;
    root["panes"].push_back(j);
  }
  root["start"] = toJson(scene.start);
  root["goals"] = OrderedJson::array();
  for (const auto& g : scene.goals) root["goals"].push_back(toJson(g));
  return io_detail::pretty(root);
}

void saveScene(const Scene& scene, const std::filesystem::path& file) {
  io_detail::writeText(file, sceneToJson(scene));
}

}  // namespace glassnav

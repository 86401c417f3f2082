#include "outputs.hpp"

#include "glassnav/error.hpp"

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdio>
#include <fstream>

namespace glassnav::replay {

namespace {

nlohmann::json vec(const Eigen::Vector3d& v) {
  return nlohmann::json::array({v.x(), v.y(), v.z()});
}

std::ofstream openOut(const std::filesystem::path& file) {
  std::ofstream out(file);
  if (!out) fail(file.string(), ": cannot open for writing");
  return out;
}

cv::Vec3b stateColour(SurfaceState s) {  // RGB
  switch (s) {
    case SurfaceState::Potential:
      return {255, 200, 0};
    case SurfaceState::Confirmed:
      return {220, 30, 30};
    case SurfaceState::Invalidated:
      return {140, 140, 140};
    case SurfaceState::Unresolved:
      return {200, 0, 200};
  }
  return {255, 255, 255};
}

}  // namespace

void writeSurfacesJson(const std::filesystem::path& file, const std::vector<GlassSurface>& surfaces) {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& s : surfaces) {
    nlohmann::json poly = nlohmann::json::array();
    for (const auto& p : s.polygonWorld()) poly.push_back(vec(p));
    list.push_back({{"id", s.id},
                    {"state", toString(s.state)},
                    {"centroid", vec(s.centroid)},
                    {"normal", vec(s.normal)},
                    {"polygon", poly},
                    {"observations", s.observations},
                    {"confidence", s.confidence}});
  }
  auto out = openOut(file);
  out << nlohmann::json{{"surfaces", list}}.dump(2) << "\n";
  if (!out) fail(file.string(), ": write failed");
}

void writeGlassPly(const std::filesystem::path& file, const std::vector<GlassSurface>& surfaces) {
  std::size_t n = 0;
  for (const auto& s : surfaces) n += s.cloud.size();
  auto out = openOut(file);
  out << "ply\nformat ascii 1.0\ncomment glassnav-replay: glass surface clouds C_i, coloured by state\n"
      << "element vertex " << n << "\nproperty float x\nproperty float y\nproperty float z\n"
      << "property uchar red\nproperty uchar green\nproperty uchar blue\nproperty int surface\nend_header\n";
  char line[160];
  for (const auto& s : surfaces) {
    const cv::Vec3b c = stateColour(s.state);
    for (const auto& p : s.cloud) {
      std::snprintf(line, sizeof line, "%.4f %.4f %.4f %d %d %d %d\n", p.x(), p.y(), p.z(), c[0], c[1], c[2],
                    s.id);
      out << line;
    }
  }
  if (!out) fail(file.string(), ": write failed");
}

void writeOverlay(const std::filesystem::path& file, const RgbdFrame& frame,
                  const std::vector<GlassInstance>& instances, const FrameDetections& detections,
                  const std::vector<GlassSurface>& surfaces, const PinholeIntrinsics& intrinsics) {
  cv::Mat img = frame.rgb.empty() ? cv::Mat(intrinsics.height, intrinsics.width, CV_8UC3, cv::Scalar::all(0))
                                  : frame.rgb.clone();
  for (const auto& inst : instances) {
    const bool accepted =
        std::find(detections.labels.begin(), detections.labels.end(), inst.label) != detections.labels.end();
    cv::Mat tint(img.size(), CV_8UC3, accepted ? cv::Scalar(0, 200, 0) : cv::Scalar(0, 0, 220));
    cv::Mat blended;
    cv::addWeighted(img, 0.6, tint, 0.4, 0, blended);
    blended.copyTo(img, inst.mask);
  }
  if (frame.T_world_camera) {
    const Eigen::Isometry3d T_camera_world = frame.T_world_camera->inverse();
    for (const auto& s : surfaces) {
      std::vector<cv::Point> pts;
      bool behind = false;
      for (const auto& p : s.polygonWorld()) {
        const auto px = intrinsics.project(T_camera_world * p);
        if (!px) {
          behind = true;
          break;
        }
        pts.emplace_back(static_cast<int>(std::lround(px->x())), static_cast<int>(std::lround(px->y())));
      }
      if (behind || pts.size() < 3) continue;
      cv::polylines(img, pts, true, cv::Scalar(0, 220, 255), 2, cv::LINE_AA);
      cv::putText(img, std::to_string(s.id), pts.front(), cv::FONT_HERSHEY_SIMPLEX, 0.5,
                  cv::Scalar(0, 220, 255), 1, cv::LINE_AA);
    }
  }
  if (!cv::imwrite(file.string(), img)) fail(file.string(), ": cannot write PNG");
}

void writeInstances(const std::filesystem::path& dir, const std::string& stem,
                    const std::vector<GlassInstance>& instances) {
  nlohmann::json list = nlohmann::json::array();
  for (std::size_t k = 0; k < instances.size(); ++k) {
    const GlassInstance& g = instances[k];
    const std::string mask = stem + "." + std::to_string(k) + ".png";
    if (!cv::imwrite((dir / mask).string(), g.mask)) fail((dir / mask).string(), ": cannot write");
    list.push_back({{"label", g.label},
                    {"confidence", g.confidence},
                    {"box", {g.box.x, g.box.y, g.box.width, g.box.height}},
                    {"pixels", cv::countNonZero(g.mask)},
                    {"mask", mask}});
  }
  openOut(dir / (stem + ".json")) << nlohmann::json{{"instances", list}}.dump(1) << "\n";
}

}  // namespace glassnav::replay

#pragma once
// Output files of glassnav-replay: surfaces.json, glass.ply, overlay images, and the summary line.
#include "glassnav/geometry/camera.hpp"
#include "glassnav/map/glass_surface_map.hpp"
#include "glassnav/perception/glass_detector.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace glassnav::replay {

/// {"surfaces": [{"id", "state", "centroid", "normal", "polygon", "observations", "confidence"}]}.
void writeSurfacesJson(const std::filesystem::path& file, const std::vector<GlassSurface>& surfaces);

/// ASCII PLY of every surface's sampled cloud C_i, coloured by state (potential yellow, confirmed red,
/// invalidated grey, unresolved magenta), with the surface id per vertex.
void writeGlassPly(const std::filesystem::path& file, const std::vector<GlassSurface>& surfaces);

/// Colour image with accepted masks tinted green, rejected ones red, and the map's surface outlines
/// projected (yellow), written as PNG.
void writeOverlay(const std::filesystem::path& file, const RgbdFrame& frame,
                  const std::vector<GlassInstance>& instances, const FrameDetections& detections,
                  const std::vector<GlassSurface>& surfaces, const PinholeIntrinsics& intrinsics);

/// The segmenter's instances of one frame: `dir/<stem>.json` {"instances": [{"label", "confidence", "box":
/// [x, y, w, h] px, "pixels", "mask"}]} and one PNG mask per instance (`<stem>.<k>.png`, 255 inside).
void writeInstances(const std::filesystem::path& dir, const std::string& stem,
                    const std::vector<GlassInstance>& instances);


}  // namespace glassnav::replay

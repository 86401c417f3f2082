// glassnav-replay: run a segmenter, GlassDetector and GlassSurfaceMap over a TUM-layout sequence and write
// the glass surfaces (surfaces.json, glass.ply), the OctoMap of the depth frames plus confirmed glass
// (map.bt) and, with --overlays, one PNG per frame. The parts' configurations are the navigator's
// (NavigatorConfig::withGeometry with --resolution).
#include "../common/progress.hpp"
#include "glassnav/error.hpp"
#include "glassnav/io/tum_sequence.hpp"
#include "glassnav/map/glass_surface_map.hpp"
#include "glassnav/map/volumetric_map.hpp"
#include "glassnav/navigation/navigator.hpp"
#include "glassnav/perception/depth_cue_segmenter.hpp"
#include "glassnav/perception/glass_detector.hpp"
#include "glassnav/perception/yolo_seg.hpp"
#include "outputs.hpp"

#include <CLI/CLI.hpp>

#include <iostream>
#include <memory>
#include <sstream>

namespace {

struct Args {
  std::string sequence, out, model;
  bool masks = false, depth_cue = false, overlays = false, instances = false, quiet = false;
  int imgsz = 640, glass_class = 0;
  double confidence = 0.75, resolution = 0.1;
};

std::unique_ptr<glassnav::GlassSegmenter> makeSegmenter(const Args& a, const glassnav::PinholeIntrinsics& k) {
  using namespace glassnav;
  if (a.masks + !a.model.empty() + a.depth_cue > 1) fail("give at most one of --masks, --model, --depth-cue");
  if (!a.model.empty()) {
    YoloSegConfig c;
    c.input_width = c.input_height = a.imgsz;
    c.glass_class_id = a.glass_class;
    c.confidence_threshold = a.confidence;
    return std::make_unique<YoloSegSegmenter>(a.model, c);
  }
  if (a.depth_cue) return std::make_unique<DepthCueSegmenter>(k);
  return std::make_unique<MaskSegmenter>();
}

std::string stem(const std::string& rgb_file) {
  return std::filesystem::path(rgb_file).stem().string();
}

// The replayed parts. One owner for the map resolution: withGeometry writes it into the detector's cloud
// spacing, the surface map's tolerance and the voxel size (the navigator's defaults of these parts
// otherwise).
struct Pipeline {
  static glassnav::NavigatorConfig parts(const Args& a) {
    glassnav::VehicleGeometry geometry;
    geometry.resolution = a.resolution;
    glassnav::NavigatorConfig c = glassnav::NavigatorConfig{}.withGeometry(geometry);
    c.detector.confidence_threshold = a.confidence;
    return c;
  }
  Pipeline(const Args& a, const glassnav::PinholeIntrinsics& K)
      : config(parts(a)), detector(K, config.detector), map(config.surfaces), volume(config.volumetric) {}

  glassnav::NavigatorConfig config;
  glassnav::GlassDetector detector;
  glassnav::GlassSurfaceMap map;
  glassnav::VolumetricMap volume;
};

struct ReplayCounts {
  std::size_t done = 0, invalid_frames = 0;
  std::string first_invalid;
};

ReplayCounts replayFrames(const Args& a, glassnav::TumSequenceReader& reader,
                          glassnav::GlassSegmenter& segmenter, Pipeline& p,
                          const std::filesystem::path& out) {
  using namespace glassnav;
  const PinholeIntrinsics& K = reader.camera().intrinsics;
  tools::Progress progress("replay", reader.size(), a.quiet, tools::Progress::tenth(reader.size()));
  ReplayCounts c;
  while (auto frame = reader.next()) {
    try {
      const auto instances = segmenter.segment(*frame);
      if (a.instances) replay::writeInstances(out / "instances", stem(frame->rgb_file), instances);
      const auto found = p.detector.detect(*frame, instances);
      p.map.integrate(found.surfaces);
      const cv::Mat& d = frame->depth;
      p.volume.insertDepth(
          DepthImageView::fromU16(d.ptr<std::uint16_t>(), d.cols, d.rows, frame->depth_scale), K,
          *frame->T_world_camera);
      if (a.overlays)
        replay::writeOverlay(out / "overlays" / (stem(frame->rgb_file) + ".png"), *frame, instances, found,
                             p.map.surfaces(), K);
    } catch (const Error& e) {
      // A frame the reader accepted but the pipeline cannot use (e.g. a pose that is not a rotation).
      if (c.invalid_frames++ == 0) c.first_invalid = e.what();
    }
    ++c.done;
    progress.update(c.done + reader.report().skippedTotal(),
                    "replay: " + std::to_string(c.done) + " frames used");
  }
  progress.update(reader.size(), "replay: " + std::to_string(c.done) + " frames used");
  progress.finish();
  return c;
}

std::string summaryLine(const glassnav::TumSequenceReader& reader, const ReplayCounts& c,
                        const glassnav::GlassSegmenter& segmenter, const Pipeline& p) {
  using namespace glassnav;
  const auto& st = p.detector.stats();
  std::ostringstream line;
  line << "frames: " << (c.done - c.invalid_frames) << " used, "
       << reader.report().skippedTotal() + c.invalid_frames << " skipped";
  for (std::size_t r = 0; r < kSkipReasonCount; ++r)
    if (reader.report().skipped_by_reason[r])
      line << " (" << reader.report().skipped_by_reason[r] << " " << toString(static_cast<SkipReason>(r))
           << ")";
  if (c.invalid_frames) line << " (" << c.invalid_frames << " invalid: " << c.first_invalid << ")";
  line << "; detections (" << segmenter.name() << "): " << st.accepted << " accepted, " << st.rejectedTotal()
       << " rejected";
  for (std::size_t r = 0; r < kDetectionRejectionCount; ++r)
    if (st.rejected[r])
      line << " (" << st.rejected[r] << " " << toString(static_cast<DetectionRejection>(r)) << ")";
  line << "; surfaces: " << p.map.size();
  for (auto s : {SurfaceState::Potential, SurfaceState::Confirmed, SurfaceState::Invalidated,
                 SurfaceState::Unresolved})
    if (!p.map.withState(s).empty()) line << " (" << p.map.withState(s).size() << " " << toString(s) << ")";
  return line.str();
}

int run(const Args& a) {
  using namespace glassnav;
  TumSequenceReader reader(a.sequence);
  auto segmenter = makeSegmenter(a, reader.camera().intrinsics);
  Pipeline p(a, reader.camera().intrinsics);
  const std::filesystem::path out(a.out);
  std::filesystem::create_directories(out);
  if (a.overlays) std::filesystem::create_directories(out / "overlays");
  if (a.instances) std::filesystem::create_directories(out / "instances");
  const ReplayCounts counts = replayFrames(a, reader, *segmenter, p, out);
  for (const auto& s : p.map.surfaces())
    if (s.state == SurfaceState::Confirmed) p.volume.insertConfirmedGlass(s);
  replay::writeSurfacesJson(out / "surfaces.json", p.map.surfaces());
  replay::writeGlassPly(out / "glass.ply", p.map.surfaces());
  p.volume.save((out / "map.bt").string());
  std::cout << summaryLine(reader, counts, *segmenter, p) << std::endl;
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"glassnav-replay: detect and fuse glass surfaces over a TUM-layout RGB-D sequence"};
  Args a;
  app.add_option("sequence", a.sequence, "Sequence directory (docs/SEQUENCES.md)")
      ->required()
      ->check(CLI::ExistingDirectory);
  auto* masks = app.add_flag("--masks", a.masks, "Segment with the sequence's masks/ (default)");
  auto* model =
      app.add_option("--model", a.model, "Segment with a YOLOv8-seg ONNX model (docs/PERCEPTION.md)")
          ->check(CLI::ExistingFile);
  auto* cue = app.add_flag("--depth-cue", a.depth_cue, "Segment from depth alone (no trained model)");
  masks->excludes(model)->excludes(cue);
  model->excludes(cue);
  app.add_option("--imgsz", a.imgsz, "Input size of the --model export [px]")->capture_default_str();
  app.add_option("--glass-class", a.glass_class, "Class id of glass in the --model")->capture_default_str();
  app.add_option("--confidence", a.confidence, "Segmentation confidence threshold tau_s")
      ->capture_default_str();
  app.add_option("--resolution", a.resolution,
                 "Map resolution: voxel size, glass outline tolerance and cloud spacing [m]")
      ->capture_default_str();
  app.add_option("--out", a.out, "Output directory")->required();
  app.add_flag("--overlays", a.overlays, "Write OUT/overlays/<stem>.png per frame");
  app.add_flag("--instances", a.instances,
               "Write the segmenter's instances per frame: OUT/instances/<stem>.json and masks");
  app.add_flag("--quiet", a.quiet,
               "No progress output (bar on a terminal, a line every 10 % of frames otherwise)");
  CLI11_PARSE(app, argc, argv);
  try {
    return run(a);
  } catch (const glassnav::Error& e) {
    std::cerr << "glassnav-replay: " << e.what() << "\n";
    return 1;
  }
}

// Writer of TUM-layout RGB-D sequences.
#include "glassnav/io/tum_sequence.hpp"

#include "glassnav/error.hpp"

#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <fstream>

namespace glassnav {

struct TumSequenceWriter::Files {
  std::ofstream rgb, depth, groundtruth;
};

namespace {
void openIndex(std::ofstream& out, const std::filesystem::path& file, const char* header) {
  out.open(file, std::ios::trunc);
  if (!out) fail(file.string(), ": cannot write");
  out << header;
}

void writePng(const std::filesystem::path& file, const cv::Mat& image) {
  bool ok = false;
  try {
    ok = cv::imwrite(file.string(), image);
  } catch (const cv::Exception& e) {
    fail(file.string(), ": cannot write PNG (", e.what(), ")");
  }
  if (!ok) fail(file.string(), ": cannot write PNG");
}
}  // namespace

TumSequenceWriter::TumSequenceWriter(std::filesystem::path directory, SequenceCamera camera)
    : directory_(std::move(directory)), camera_(std::move(camera)), files_(std::make_unique<Files>()) {
  camera_.validate();
  std::error_code ec;
  for (const char* sub : {"rgb", "depth", "masks"}) {
    std::filesystem::create_directories(directory_ / sub, ec);
    if (ec) fail((directory_ / sub).string(), ": cannot create directory (", ec.message(), ")");
  }
  writeCameraJson(directory_ / "camera.json", camera_);
  openIndex(files_->rgb, directory_ / "rgb.txt", "# color images\n# timestamp filename\n");
  openIndex(files_->depth, directory_ / "depth.txt", "# depth maps\n# timestamp filename\n");
  openIndex(
      files_->groundtruth, directory_ / "groundtruth.txt",
      "# ground truth trajectory (camera optical frame in the world)\n# timestamp tx ty tz qx qy qz qw\n");
}

TumSequenceWriter::~TumSequenceWriter() {
  try {
    close();
  } catch (const Error&) {  // a destructor must not throw; close() explicitly to see write errors
  }
}

void TumSequenceWriter::write(const RgbdFrame& frame) {
  if (!files_) fail(directory_.string(), ": TumSequenceWriter is closed");
  const auto& K = camera_.intrinsics;
  const cv::Size size(K.width, K.height);
  const std::string t = formatTimestamp(frame.timestamp);
  if (!std::isfinite(frame.timestamp))
    fail("TumSequenceWriter: frame timestamp must be finite (got ", frame.timestamp, ")");
  if (frames_ > 0 && !(std::llround(frame.timestamp * 1e6) > std::llround(last_timestamp_ * 1e6)))
    fail("TumSequenceWriter: timestamps must increase by at least 1 µs (", t, " after ",
         formatTimestamp(last_timestamp_), ")");
  if (frame.rgb.type() != CV_8UC3 || frame.rgb.size() != size)
    fail("TumSequenceWriter: frame ", t, ": rgb must be CV_8UC3 of ", K.width, "x", K.height);
  if (frame.depth.type() != CV_16UC1 || frame.depth.size() != size)
    fail("TumSequenceWriter: frame ", t, ": depth must be CV_16UC1 of ", K.width, "x", K.height);
  if (frame.depth_scale != camera_.depth_scale)
    fail("TumSequenceWriter: frame ", t, ": depth_scale ", frame.depth_scale, " differs from the sequence's ",
         camera_.depth_scale);
  if (!frame.mask.empty() &&
      ((frame.mask.type() != CV_16UC1 && frame.mask.type() != CV_8UC1) || frame.mask.size() != size))
    fail("TumSequenceWriter: frame ", t, ": mask must be CV_16UC1 or CV_8UC1 of ", K.width, "x", K.height);
  if (!frame.T_world_camera) fail("TumSequenceWriter: frame ", t, ": has no pose");
  if (!frame.T_world_camera->matrix().allFinite())
    fail("TumSequenceWriter: frame ", t, ": pose is not finite");

  const std::string name = t + ".png";
  writePng(directory_ / "rgb" / name, frame.rgb);
  writePng(directory_ / "depth" / name, frame.depth);
  if (!frame.mask.empty()) {
    double max_label = 0;
    cv::minMaxLoc(frame.mask, nullptr, &max_label);
    cv::Mat mask = frame.mask;
    if (max_label <= 255 && mask.type() != CV_8UC1) frame.mask.convertTo(mask, CV_8U);
    writePng(directory_ / "masks" / name, mask);
    if (!frame.confidence.empty())
      writeMaskConfidence(directory_ / "masks" / (t + ".json"), frame.confidence);
  }
  files_->rgb << t << " rgb/" << name << "\n";
  files_->depth << t << " depth/" << name << "\n";
  files_->groundtruth << formatTrajectoryLine({frame.timestamp, *frame.T_world_camera}) << "\n";
  if (!files_->rgb || !files_->depth || !files_->groundtruth)
    fail(directory_.string(), ": cannot write index files");
  last_timestamp_ = frame.timestamp;
  ++frames_;
}

void TumSequenceWriter::close() {
  if (!files_) return;
  auto files = std::move(files_);
  for (auto* f : {&files->rgb, &files->depth, &files->groundtruth}) {
    f->flush();
    if (!*f) fail(directory_.string(), ": cannot write index files");
  }
}

}  // namespace glassnav

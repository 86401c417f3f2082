// Lazy reader of TUM-layout RGB-D sequences.
#include "glassnav/io/tum_sequence.hpp"

#include "glassnav/error.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <optional>
#include <sstream>
#include <tuple>

namespace glassnav {

namespace {
std::string describe(const cv::Mat& m) {
  const int bits = m.depth() == CV_8U ? 8 : m.depth() == CV_16U ? 16 : m.depth() == CV_32F ? 32 : 0;
  std::ostringstream os;
  os << m.channels() << " channel(s), " << (bits ? std::to_string(bits) + "-bit" : "unsupported depth");
  return os.str();
}

std::string sizeOf(const cv::Mat& m) {
  return std::to_string(m.cols) + "x" + std::to_string(m.rows);
}

std::string seconds(double s) {
  std::ostringstream os;
  os << s;
  return os.str();
}

std::string frameName(double t, const std::string& rgb_file) {
  return rgb_file + " (t = " + formatTimestamp(t) + " s)";
}

using IndexEntries = std::vector<std::pair<double, std::string>>;

// rgb↔depth: one-to-one, smallest time difference first (TUM associate.py). The depth index per rgb
// entry, -1 where none lies within tol [s]. Both lists sorted by time.
std::vector<long> associateDepth(const IndexEntries& rgb, const IndexEntries& depth, double tol) {
  const auto byTime = [](const auto& a, const auto& b) { return a.first < b.first; };
  std::vector<std::tuple<double, std::size_t, std::size_t>> pairs;
  for (std::size_t i = 0; i < rgb.size(); ++i) {
    auto j =
        static_cast<std::size_t>(std::lower_bound(depth.begin(), depth.end(),
                                                  std::make_pair(rgb[i].first - tol, std::string()), byTime) -
                                 depth.begin());
    for (; j < depth.size() && depth[j].first <= rgb[i].first + tol; ++j)
      pairs.emplace_back(std::abs(depth[j].first - rgb[i].first), i, j);
  }
  std::sort(pairs.begin(), pairs.end());
  std::vector<long> depth_of(rgb.size(), -1);
  std::vector<bool> depth_used(depth.size(), false);
  for (const auto& [dt, i, j] : pairs) {
    if (depth_of[i] >= 0 || depth_used[j]) continue;
    depth_of[i] = static_cast<long>(j);
    depth_used[j] = true;
  }
  return depth_of;
}

// The pose nearest in time to t (the earlier on a tie) of a non-empty list sorted by time.
const StampedPose& nearestPose(const std::vector<StampedPose>& poses, double t) {
  const auto it = std::lower_bound(poses.begin(), poses.end(), t,
                                   [](const StampedPose& p, double v) { return p.timestamp < v; });
  const StampedPose* best = nullptr;
  if (it != poses.end()) best = &*it;
  if (it != poses.begin() && (!best || t - std::prev(it)->timestamp < best->timestamp - t))
    best = &*std::prev(it);
  return *best;
}

// Why a frame's files could not be loaded.
struct LoadFailure {
  SkipReason reason;
  std::string message;
};

// An 8-bit image of 1, 3 or 4 channels, as BGR.
std::optional<LoadFailure> readRgb(const std::string& rgb_path, cv::Mat& rgb) {
  if (!std::filesystem::is_regular_file(rgb_path))
    return LoadFailure{SkipReason::RgbUnreadable, rgb_path + ": missing file"};
  rgb = cv::imread(rgb_path, cv::IMREAD_UNCHANGED);
  if (rgb.empty()) return LoadFailure{SkipReason::RgbUnreadable, rgb_path + ": cannot decode image"};
  if (rgb.depth() != CV_8U || (rgb.channels() != 1 && rgb.channels() != 3 && rgb.channels() != 4))
    return LoadFailure{SkipReason::RgbUnreadable,
                       rgb_path + ": expected an 8-bit colour image (got " + describe(rgb) + ")"};
  if (rgb.channels() == 1) cv::cvtColor(rgb, rgb, cv::COLOR_GRAY2BGR);
  if (rgb.channels() == 4) cv::cvtColor(rgb, rgb, cv::COLOR_BGRA2BGR);
  return std::nullopt;
}

std::optional<LoadFailure> readDepth(const std::string& depth_path, cv::Mat& depth) {
  if (!std::filesystem::is_regular_file(depth_path))
    return LoadFailure{SkipReason::DepthUnreadable, depth_path + ": missing file"};
  depth = cv::imread(depth_path, cv::IMREAD_UNCHANGED);
  if (depth.empty()) return LoadFailure{SkipReason::DepthUnreadable, depth_path + ": cannot decode image"};
  if (depth.type() != CV_16UC1)
    return LoadFailure{
        SkipReason::DepthUnreadable,
        depth_path + ": expected a 16-bit single-channel depth image (got " + describe(depth) + ")"};
  return std::nullopt;
}

// masks/<stem>.png and .json where they exist: f.mask, and a confidence for every instance present.
std::optional<LoadFailure> readMasks(const std::filesystem::path& directory, const std::string& rgb_file,
                                     RgbdFrame& f) {
  const std::string stem = std::filesystem::path(rgb_file).stem().string();
  const auto mask_png = directory / "masks" / (stem + ".png");
  const auto mask_json = directory / "masks" / (stem + ".json");
  if (!std::filesystem::exists(mask_png)) return std::nullopt;
  try {
    f.mask = readMaskPng(mask_png);
    if (std::filesystem::exists(mask_json)) f.confidence = readMaskConfidence(mask_json);
  } catch (const Error& err) {
    return LoadFailure{SkipReason::MaskUnreadable, err.what()};
  }
  if (f.mask.size() != f.rgb.size())
    return LoadFailure{SkipReason::SizeMismatch, mask_png.string() + ": size " + sizeOf(f.mask) +
                                                     " differs from the rgb image's " + sizeOf(f.rgb)};
  // Every instance present gets a confidence; a missing entry means 1.0.
  for (int v = 0; v < f.mask.rows; ++v) {
    const auto* row = f.mask.ptr<std::uint16_t>(v);
    for (int u = 0; u < f.mask.cols; ++u)
      if (row[u] != 0 && !f.confidence.count(row[u])) f.confidence[row[u]] = 1.0;
  }
  return std::nullopt;
}
}  // namespace

TumSequenceReader::TumSequenceReader(std::filesystem::path directory, TumReaderConfig config)
    : directory_(std::move(directory)), config_(std::move(config)) {
  config_.validate();
  if (!std::filesystem::is_directory(directory_)) fail(directory_.string(), ": not a directory");
  camera_ = config_.camera ? *config_.camera : readCameraJson(directory_ / "camera.json");
  auto rgb = readIndexFile(directory_ / "rgb.txt");
  auto depth = readIndexFile(directory_ / "depth.txt");
  std::vector<StampedPose> poses;
  const auto gt = directory_ / "groundtruth.txt";
  if (std::filesystem::exists(gt)) {
    poses = readTrajectory(gt);
  } else if (config_.require_pose) {
    fail(gt.string(), ": cannot open (a sequence without poses needs TumReaderConfig.require_pose = false)");
  }
  const auto byTime = [](const auto& a, const auto& b) { return a.first < b.first; };
  std::stable_sort(rgb.begin(), rgb.end(), byTime);
  std::stable_sort(depth.begin(), depth.end(), byTime);
  std::stable_sort(poses.begin(), poses.end(),
                   [](const StampedPose& a, const StampedPose& b) { return a.timestamp < b.timestamp; });
  report_.rgb_entries = rgb.size();
  report_.depth_entries = depth.size();
  report_.pose_entries = poses.size();

  const double tol = config_.max_time_difference;
  const std::vector<long> depth_of = associateDepth(rgb, depth, tol);

  for (std::size_t i = 0; i < rgb.size(); ++i) {
    const auto& [t, file] = rgb[i];
    if (depth_of[i] < 0) {
      recordSkip({t, file, SkipReason::NoDepth,
                  frameName(t, file) + ": no unused depth image within " + seconds(tol) + " s"});
      continue;
    }
    SequenceEntry e;
    e.timestamp = t;
    e.rgb_file = file;
    e.depth_timestamp = depth[static_cast<std::size_t>(depth_of[i])].first;
    e.depth_file = depth[static_cast<std::size_t>(depth_of[i])].second;
    if (!poses.empty()) {
      const StampedPose& best = nearestPose(poses, t);
      const double dt = std::abs(best.timestamp - t);
      if (dt <= tol) e.T_world_camera = best.T_world_camera;
      if (!e.T_world_camera && config_.require_pose) {
        recordSkip({t, file, SkipReason::NoPose,
                    frameName(t, file) + ": no pose within " + seconds(tol) + " s (nearest " + seconds(dt) +
                        " s away)"});
        continue;
      }
    } else if (config_.require_pose) {
      recordSkip({t, file, SkipReason::NoPose, frameName(t, file) + ": groundtruth.txt has no poses"});
      continue;
    }
    entries_.push_back(std::move(e));
  }
  report_.associated = entries_.size();
}

void TumSequenceReader::recordSkip(SkippedFrame skipped) {
  ++report_.skipped_by_reason[static_cast<std::size_t>(skipped.reason)];
  if (report_.skipped.size() < SequenceReport::kMaxSkippedKept) report_.skipped.push_back(std::move(skipped));
}

std::optional<RgbdFrame> TumSequenceReader::load(std::size_t index, SkippedFrame* why) const {
  if (index >= entries_.size())
    fail("TumSequenceReader::load: index ", index, " out of range (", entries_.size(), " frames)");
  const SequenceEntry& e = entries_[index];
  const auto bad = [&](SkipReason reason, const std::string& message) -> std::optional<RgbdFrame> {
    if (why) *why = SkippedFrame{e.timestamp, e.rgb_file, reason, message};
    return std::nullopt;
  };
  const std::string rgb_path = (directory_ / e.rgb_file).string();
  const std::string depth_path = (directory_ / e.depth_file).string();

  RgbdFrame f;
  if (auto failure = readRgb(rgb_path, f.rgb)) return bad(failure->reason, failure->message);
  if (auto failure = readDepth(depth_path, f.depth)) return bad(failure->reason, failure->message);

  const auto& K = camera_.intrinsics;
  if (f.rgb.cols != K.width || f.rgb.rows != K.height)
    return bad(SkipReason::SizeMismatch, rgb_path + ": size " + sizeOf(f.rgb) +
                                             " differs from the camera's " + std::to_string(K.width) + "x" +
                                             std::to_string(K.height));
  if (f.depth.size() != f.rgb.size())
    return bad(SkipReason::SizeMismatch,
               depth_path + ": size " + sizeOf(f.depth) + " differs from the rgb image's " + sizeOf(f.rgb));

  if (config_.load_masks) {
    if (auto failure = readMasks(directory_, e.rgb_file, f)) return bad(failure->reason, failure->message);
  }
  f.timestamp = e.timestamp;
  f.depth_scale = camera_.depth_scale;
  f.T_world_camera = e.T_world_camera;
  f.rgb_file = e.rgb_file;
  return f;
}

std::optional<RgbdFrame> TumSequenceReader::next() {
  while (cursor_ < entries_.size()) {
    SkippedFrame why;
    auto frame = load(cursor_++, &why);
    if (frame) {
      ++report_.loaded;
      if (frame->mask.empty()) ++report_.without_mask;
      return frame;
    }
    if (config_.strict) fail(why.message);
    recordSkip(std::move(why));
  }
  return std::nullopt;
}

}  // namespace glassnav

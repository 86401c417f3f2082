#pragma once
/// @file
/// RGB-D sequences in the TUM RGB-D layout (docs/SEQUENCES.md): rgb/, depth/ (16-bit PNG), rgb.txt,
/// depth.txt, groundtruth.txt, camera.json, and glass masks masks/<rgb-stem>.png (+ optional
/// masks/<rgb-stem>.json confidences).
///
/// Two tiers of bad input: a broken index (rgb.txt, depth.txt, groundtruth.txt, camera.json) throws
/// glassnav::Error naming the file and line; a broken frame (missing or corrupt image, size mismatch,
/// bad mask) is skipped and counted by reason, or throws when TumReaderConfig::strict is set.

#include "glassnav/geometry/camera.hpp"
#include "glassnav/io/rgbd_frame.hpp"
#include "glassnav/io/trajectory.hpp"

#include <array>
#include <cstddef>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace glassnav {

/// camera.json: pinhole intrinsics plus the depth scale of the depth PNGs.
struct SequenceCamera {
  PinholeIntrinsics intrinsics;  ///< fx, fy, cx, cy [px], width, height [px]
  double depth_scale = 5000.0;   ///< depth units per metre (TUM: 5000, RealSense: 1000) [1/m]

  /// Throws glassnav::Error naming the field and value.
  void validate() const;
};

/// Reads camera.json `{"fx", "fy", "cx", "cy", "width", "height", "depth_scale"}` (all required, no other
/// keys). Throws glassnav::Error naming the file and key.
SequenceCamera readCameraJson(const std::filesystem::path& file);
/// Parses camera.json text; errors are prefixed with `source` as readCameraJson prefixes the file name.
SequenceCamera parseCameraJson(const std::string& text, const std::string& source = "<camera.json>");
void writeCameraJson(const std::filesystem::path& file, const SequenceCamera& camera);

/// Reads masks/<stem>.json `{"confidence": {"1": 0.93, "2": 0.81}}`. Throws glassnav::Error naming the
/// file and key for bad JSON, a label that is not a positive integer or a confidence outside [0, 1].
MaskConfidence readMaskConfidence(const std::filesystem::path& file);
/// Parses mask confidence JSON text; errors are prefixed with `source`.
MaskConfidence parseMaskConfidence(const std::string& text, const std::string& source = "<mask.json>");
void writeMaskConfidence(const std::filesystem::path& file, const MaskConfidence& confidence);

/// Reads a label PNG (8- or 16-bit, one channel) as CV_16UC1. Throws glassnav::Error naming the file.
cv::Mat readMaskPng(const std::filesystem::path& file);

/// Reads a TUM index file (`timestamp filename` lines, `#` comments) as (timestamp [s], relative path)
/// pairs. Throws glassnav::Error `rgb.txt:7: expected 'timestamp filename'` for a bad line.
std::vector<std::pair<double, std::string>> readIndexFile(const std::filesystem::path& file);
/// Parses index file text; errors read `source:line: ...`.
std::vector<std::pair<double, std::string>> parseIndexFile(const std::string& text,
                                                           const std::string& source = "<index>");

/// Options of TumSequenceReader.
struct TumReaderConfig {
  double max_time_difference = 0.02;  ///< association tolerance rgb↔depth and rgb↔pose [s]
  bool require_pose = true;           ///< groundtruth.txt must exist; frames without a pose are skipped
  bool load_masks = true;             ///< read masks/<stem>.png and .json when present
  bool strict = false;                ///< throw on the first broken frame instead of skipping it
  /// Intrinsics to use instead of camera.json (e.g. an original TUM sequence, which has none).
  std::optional<SequenceCamera> camera;

  /// Throws glassnav::Error naming the field and value.
  void validate() const;
};

/// Why a frame was skipped.
enum class SkipReason {
  NoDepth,          ///< no depth image within max_time_difference (or every near one already used)
  NoPose,           ///< no groundtruth pose within max_time_difference
  RgbUnreadable,    ///< RGB file missing, corrupt or not 8-bit colour
  DepthUnreadable,  ///< depth file missing, corrupt or not 16-bit single-channel
  SizeMismatch,     ///< RGB, depth or mask size differs from the other images or from camera.json
  MaskUnreadable,   ///< mask PNG corrupt or not single-channel 8/16-bit, or its JSON invalid
};
inline constexpr std::size_t kSkipReasonCount = 6;
const char* toString(SkipReason reason);

/// One skipped frame and the reason, with a message naming the file.
struct SkippedFrame {
  double timestamp = 0.0;  ///< RGB timestamp [s]
  std::string rgb_file;    ///< relative path from rgb.txt
  SkipReason reason = SkipReason::NoDepth;
  std::string message;  ///< e.g. "depth/1.000000.png: cannot decode PNG"
};

/// What the reader has used and skipped so far.
struct SequenceReport {
  std::size_t rgb_entries = 0;    ///< lines of rgb.txt
  std::size_t depth_entries = 0;  ///< lines of depth.txt
  std::size_t pose_entries = 0;   ///< lines of groundtruth.txt
  std::size_t associated = 0;     ///< frames with rgb, depth (and pose) within tolerance
  std::size_t loaded = 0;         ///< frames returned by next()
  std::size_t without_mask = 0;   ///< loaded frames that had no mask file
  std::array<std::size_t, kSkipReasonCount> skipped_by_reason{};  ///< indexed by SkipReason
  /// The first kMaxSkippedKept skipped frames in detail (counts above are complete).
  std::vector<SkippedFrame> skipped;
  static constexpr std::size_t kMaxSkippedKept = 1000;

  std::size_t skippedCount(SkipReason reason) const {
    return skipped_by_reason[static_cast<std::size_t>(reason)];
  }
  std::size_t skippedTotal() const;
  /// One line, e.g. "120 rgb, 118 loaded, skipped: 1 no_depth, 1 depth_unreadable".
  std::string summary() const;
};

/// One associated frame before its images are loaded.
struct SequenceEntry {
  double timestamp = 0.0;                           ///< RGB timestamp [s]
  double depth_timestamp = 0.0;                     ///< associated depth timestamp [s]
  std::string rgb_file;                             ///< relative to the sequence directory
  std::string depth_file;                           ///< relative to the sequence directory
  std::optional<Eigen::Isometry3d> T_world_camera;  ///< nearest groundtruth pose, if any
};

/// Reads a TUM-layout sequence lazily: the constructor reads only the index files and associates them;
/// next() loads one frame at a time, so long sequences replay in constant memory.
///
/// Association: each RGB timestamp takes the nearest unused depth timestamp (greedy by smallest time
/// difference, one-to-one, as TUM's associate.py) and the nearest pose, each within max_time_difference.
class TumSequenceReader {
 public:
  /// Reads the index files of `directory`; throws glassnav::Error for a missing rgb.txt/depth.txt/
  /// camera.json (or groundtruth.txt when require_pose) or any unparsable line.
  explicit TumSequenceReader(std::filesystem::path directory, TumReaderConfig config = {});

  const SequenceCamera& camera() const { return camera_; }
  const std::filesystem::path& directory() const { return directory_; }
  /// Associated frames in timestamp order (images not loaded).
  const std::vector<SequenceEntry>& entries() const { return entries_; }
  std::size_t size() const { return entries_.size(); }

  /// The next frame that loads, or nothing at the end. Broken frames are skipped and counted in
  /// report() (strict: throws glassnav::Error instead).
  std::optional<RgbdFrame> next();
  /// Starts next() again from the first frame (counts of loaded/skipped frames are kept).
  void rewind() { cursor_ = 0; }
  /// Loads entry `index` without touching the report; on failure returns nothing and fills `why`.
  std::optional<RgbdFrame> load(std::size_t index, SkippedFrame* why = nullptr) const;

  const SequenceReport& report() const { return report_; }

 private:
  void recordSkip(SkippedFrame skipped);

  std::filesystem::path directory_;
  TumReaderConfig config_;
  SequenceCamera camera_;
  std::vector<SequenceEntry> entries_;
  SequenceReport report_;
  std::size_t cursor_ = 0;
};

/// Writes a TUM-layout sequence. File names are the formatted timestamps (rgb/<t>.png, depth/<t>.png,
/// masks/<t>.png/.json); index files are flushed by close() or the destructor.
class TumSequenceWriter {
 public:
  /// Creates `directory` (and rgb/, depth/, masks/) and writes camera.json. Throws glassnav::Error.
  TumSequenceWriter(std::filesystem::path directory, SequenceCamera camera);
  ~TumSequenceWriter();
  TumSequenceWriter(const TumSequenceWriter&) = delete;
  TumSequenceWriter& operator=(const TumSequenceWriter&) = delete;

  /// Writes one frame: rgb (CV_8UC3), depth (CV_16UC1), the pose (required) and, if non-empty, the mask
  /// (8-bit PNG if every label ≤ 255, else 16-bit) and its confidences. Throws glassnav::Error for a
  /// wrong type or size, a missing pose, a non-increasing timestamp or an I/O failure.
  void write(const RgbdFrame& frame);
  /// Flushes and closes the index files; further writes throw.
  void close();
  std::size_t framesWritten() const { return frames_; }

 private:
  struct Files;
  std::filesystem::path directory_;
  SequenceCamera camera_;
  std::unique_ptr<Files> files_;
  std::size_t frames_ = 0;
  double last_timestamp_ = 0.0;
};

}  // namespace glassnav

// Small files of the TUM layout: camera.json, mask confidences, label PNGs and index files.
#include "glassnav/io/tum_sequence.hpp"

#include "json_util.hpp"
#include "text_util.hpp"

#include <opencv2/imgcodecs.hpp>

#include <sstream>

namespace glassnav {

void SequenceCamera::validate() const {
  intrinsics.validate();
  require(std::isfinite(depth_scale) && depth_scale > 0, "SequenceCamera.depth_scale", depth_scale,
          "must be finite and > 0 per metre");
}

SequenceCamera parseCameraJson(const std::string& text, const std::string& source) {
  using namespace io_detail;
  const Json root = parse(text, source);
  return withPrefix(source, [&] {
    checkObject(root, "", {"fx", "fy", "cx", "cy", "width", "height", "depth_scale"});
    SequenceCamera c;
    c.intrinsics.fx = number(required(root, "", "fx"), "fx");
    c.intrinsics.fy = number(required(root, "", "fy"), "fy");
    c.intrinsics.cx = number(required(root, "", "cx"), "cx");
    c.intrinsics.cy = number(required(root, "", "cy"), "cy");
    const long long w = integer(required(root, "", "width"), "width");
    const long long h = integer(required(root, "", "height"), "height");
    if (w < 1 || w > 16384) fail("width: must be in [1, 16384] px (got ", w, ")");
    if (h < 1 || h > 16384) fail("height: must be in [1, 16384] px (got ", h, ")");
    c.intrinsics.width = static_cast<int>(w);
    c.intrinsics.height = static_cast<int>(h);
    c.depth_scale = number(required(root, "", "depth_scale"), "depth_scale");
    c.validate();
    return c;
  });
}

SequenceCamera readCameraJson(const std::filesystem::path& file) {
  return parseCameraJson(io_detail::readText(file), file.string());
}

void writeCameraJson(const std::filesystem::path& file, const SequenceCamera& camera) {
  camera.validate();
  io_detail::OrderedJson j;
  j["fx"] = camera.intrinsics.fx;
  j["fy"] = camera.intrinsics.fy;
  j["cx"] = camera.intrinsics.cx;
  j["cy"] = camera.intrinsics.cy;
  j["width"] = camera.intrinsics.width;
  j["height"] = camera.intrinsics.height;
  j["depth_scale"] = camera.depth_scale;
  io_detail::writeText(file, io_detail::pretty(j));
}

MaskConfidence parseMaskConfidence(const std::string& text, const std::string& source) {
  using namespace io_detail;
  const Json root = parse(text, source);
  return withPrefix(source, [&] {
    checkObject(root, "", {"confidence"});
    const Json& conf = required(root, "", "confidence");
    if (!conf.is_object())
      fail("confidence: expected an object {\"label\": confidence} (got ", conf.type_name(), ")");
    MaskConfidence out;
    for (auto it = conf.begin(); it != conf.end(); ++it) {
      const std::string path = child("confidence", it.key());
      const auto label = toNumber(it.key());
      if (!label || *label != std::floor(*label) || *label < 1 || *label > 65535)
        fail(path, ": label must be an integer in [1, 65535]");
      const double v = number(it.value(), path);
      if (v < 0 || v > 1) fail(path, ": must be in [0, 1] (got ", v, ")");
      // "1" and "1.0" are one label; keeping the last silently would hide a typo.
      if (!out.emplace(static_cast<int>(*label), v).second)
        fail(path, ": label ", static_cast<int>(*label), " is given twice");
    }
    return out;
  });
}

MaskConfidence readMaskConfidence(const std::filesystem::path& file) {
  return parseMaskConfidence(io_detail::readText(file), file.string());
}

void writeMaskConfidence(const std::filesystem::path& file, const MaskConfidence& confidence) {
  io_detail::OrderedJson conf = io_detail::OrderedJson::object();
  for (const auto& [label, value] : confidence) {
    if (label < 1 || label > 65535) fail(file.string(), ": mask label ", label, " is not in [1, 65535]");
    if (!(value >= 0 && value <= 1))
      fail(file.string(), ": confidence of label ", label, " is not in [0, 1] (got ", value, ")");
    conf[std::to_string(label)] = value;
  }
  io_detail::OrderedJson root;
  root["confidence"] = conf;
  io_detail::writeText(file, io_detail::pretty(root));
}

cv::Mat readMaskPng(const std::filesystem::path& file) {
  if (!std::filesystem::is_regular_file(file)) fail(file.string(), ": missing file");
  cv::Mat m = cv::imread(file.string(), cv::IMREAD_UNCHANGED);
  if (m.empty()) fail(file.string(), ": cannot decode image");
  if (m.channels() != 1 || (m.depth() != CV_8U && m.depth() != CV_16U))
    fail(file.string(), ": expected a single-channel 8- or 16-bit label image (got ", m.channels(),
         " channels, ",
         m.depth() == CV_8U    ? 8
         : m.depth() == CV_16U ? 16
                               : 32,
         "-bit)");
  if (m.depth() == CV_8U) m.convertTo(m, CV_16U);
  return m;
}

std::vector<std::pair<double, std::string>> parseIndexFile(const std::string& text, const std::string& source) {
  std::vector<std::pair<double, std::string>> out;
  io_detail::forEachLine(text, [&](std::string_view line, std::size_t number) {
    if (io_detail::isCommentOrBlank(line)) return;
    const auto f = io_detail::fields(line);
    const std::string where = source + ":" + std::to_string(number);
    if (f.size() != 2) fail(where, ": expected 'timestamp filename' (got ", f.size(), " fields)");
    const auto t = io_detail::toNumber(f[0]);
    if (!t) fail(where, ": '", std::string(f[0]), "' is not a timestamp");
    out.emplace_back(*t, std::string(f[1]));
  });
  return out;
}

std::vector<std::pair<double, std::string>> readIndexFile(const std::filesystem::path& file) {
  return parseIndexFile(io_detail::readText(file), file.string());
}

const char* toString(SkipReason reason) {
  switch (reason) {
    case SkipReason::NoDepth:
      return "no_depth";
    case SkipReason::NoPose:
      return "no_pose";
    case SkipReason::RgbUnreadable:
      return "rgb_unreadable";
    case SkipReason::DepthUnreadable:
      return "depth_unreadable";
    case SkipReason::SizeMismatch:
      return "size_mismatch";
    case SkipReason::MaskUnreadable:
      return "mask_unreadable";
  }
  return "unknown";
}

std::size_t SequenceReport::skippedTotal() const {
  std::size_t n = 0;
  for (auto c : skipped_by_reason) n += c;
  return n;
}

std::string SequenceReport::summary() const {
  std::ostringstream os;
  os << rgb_entries << " rgb, " << associated << " associated, " << loaded << " loaded";
  if (skippedTotal() == 0) return os.str() + ", none skipped";
  os << ", skipped:";
  const char* sep = " ";
  for (std::size_t i = 0; i < kSkipReasonCount; ++i) {
    if (skipped_by_reason[i] == 0) continue;
    os << sep << skipped_by_reason[i] << " " << toString(static_cast<SkipReason>(i));
    sep = ", ";
  }
  return os.str();
}

void TumReaderConfig::validate() const {
  require(std::isfinite(max_time_difference) && max_time_difference >= 0,
          "TumReaderConfig.max_time_difference", max_time_difference, "must be finite and >= 0 s");
  if (camera) camera->validate();
}

}  // namespace glassnav

// SegmenterNoise: a real segmenter's errors on the simulator's exact masks (segmenter_noise.hpp).
#include "glassnav/sim/segmenter_noise.hpp"

#include "glassnav/error.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace glassnav {

void SegmenterNoiseConfig::validate() const {
  require(max_grow >= 0 && max_grow <= 64, "SegmenterNoiseConfig.max_grow", max_grow,
          "must be in [0, 64] px");
  require(std::isfinite(outline_jitter) && outline_jitter >= 0 && outline_jitter <= 32,
          "SegmenterNoiseConfig.outline_jitter", outline_jitter, "must be in [0, 32] px");
  require(jitter_cell >= 2, "SegmenterNoiseConfig.jitter_cell", jitter_cell, "must be >= 2 px");
  require(miss_rate >= 0 && miss_rate <= 1, "SegmenterNoiseConfig.miss_rate", miss_rate, "must be in [0, 1]");
  require(false_positive_rate >= 0 && false_positive_rate <= 1, "SegmenterNoiseConfig.false_positive_rate",
          false_positive_rate, "must be in [0, 1]");
  require(false_positive_confidence_min >= 0 && false_positive_confidence_min <= 1,
          "SegmenterNoiseConfig.false_positive_confidence_min", false_positive_confidence_min,
          "must be in [0, 1]");
  require(
      false_positive_confidence_max >= false_positive_confidence_min && false_positive_confidence_max <= 1,
      "SegmenterNoiseConfig.false_positive_confidence_max", false_positive_confidence_max,
      "must be in [false_positive_confidence_min, 1]");
  require(false_positive_min_size >= 4, "SegmenterNoiseConfig.false_positive_min_size",
          false_positive_min_size, "must be >= 4 px");
  require(false_positive_max_size >= false_positive_min_size, "SegmenterNoiseConfig.false_positive_max_size",
          false_positive_max_size, "must be >= false_positive_min_size");
  require(std::isfinite(confidence_jitter) && confidence_jitter >= 0 && confidence_jitter <= 1,
          "SegmenterNoiseConfig.confidence_jitter", confidence_jitter, "must be in [0, 1]");
}

SegmenterNoise::SegmenterNoise(SegmenterNoiseConfig config) : config_(config), rng_(config.seed) {
  config_.validate();
}

// Grow or shrink by a random amount, then move the outline along a smooth random displacement field.
void SegmenterNoise::degradeMask(GlassInstance& inst) {
  const int grow = std::uniform_int_distribution<int>(-config_.max_grow, config_.max_grow)(rng_);
  if (grow != 0) {
    const cv::Mat kernel = cv::getStructuringElement(
        cv::MORPH_ELLIPSE, cv::Size(2 * std::abs(grow) + 1, 2 * std::abs(grow) + 1));
    if (grow > 0)
      cv::dilate(inst.mask, inst.mask, kernel);
    else
      cv::erode(inst.mask, inst.mask, kernel);
  }
  if (config_.outline_jitter > 0) {
    const cv::Size size = inst.mask.size();
    const cv::Size nodes(size.width / config_.jitter_cell + 2, size.height / config_.jitter_cell + 2);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    cv::Mat dx(nodes, CV_32F), dy(nodes, CV_32F);
    for (int i = 0; i < nodes.area(); ++i) dx.ptr<float>()[i] = u(rng_), dy.ptr<float>()[i] = u(rng_);
    cv::resize(dx, dx, size, 0, 0, cv::INTER_CUBIC);
    cv::resize(dy, dy, size, 0, 0, cv::INTER_CUBIC);
    cv::Mat map_x(size, CV_32F), map_y(size, CV_32F);
    const float a = static_cast<float>(config_.outline_jitter);
    for (int v = 0; v < size.height; ++v)
      for (int x = 0; x < size.width; ++x) {
        map_x.at<float>(v, x) = static_cast<float>(x) + a * dx.at<float>(v, x);
        map_y.at<float>(v, x) = static_cast<float>(v) + a * dy.at<float>(v, x);
      }
    cv::Mat moved;
    cv::remap(inst.mask, moved, map_x, map_y, cv::INTER_NEAREST, cv::BORDER_CONSTANT, 0);
    inst.mask = moved;
  }
  inst.box = cv::boundingRect(inst.mask);
}

// One confident blob where the camera sees an opaque surface and no glass (a textured wall). Gives up
// after a few tries in a frame that has no such region.
bool SegmenterNoise::addFalsePositive(std::vector<GlassInstance>& instances, const cv::Mat& labels,
                                      const cv::Mat& depth) {
  std::uniform_int_distribution<int> side(config_.false_positive_min_size, config_.false_positive_max_size);
  for (int attempt = 0; attempt < 20; ++attempt) {
    const int w = std::min(side(rng_), depth.cols), h = std::min(side(rng_), depth.rows);
    const int x = std::uniform_int_distribution<int>(0, depth.cols - w)(rng_);
    const int y = std::uniform_int_distribution<int>(0, depth.rows - h)(rng_);
    const cv::Rect r(x, y, w, h);
    const double area = static_cast<double>(r.area());
    if (cv::countNonZero(labels(r)) > 0 || cv::countNonZero(depth(r)) < 0.9 * area) continue;
    GlassInstance fp;
    fp.mask = cv::Mat::zeros(depth.size(), CV_8UC1);
    cv::ellipse(fp.mask, cv::Point(x + w / 2, y + h / 2), cv::Size(w / 2, h / 2), 0, 0, 360, cv::Scalar(255),
                cv::FILLED);
    fp.box = cv::boundingRect(fp.mask);
    fp.confidence = std::uniform_real_distribution<double>(config_.false_positive_confidence_min,
                                                           config_.false_positive_confidence_max)(rng_);
    fp.label = 1000 + static_cast<int>(stats_.false_positives);  // apart from the scene's pane labels
    instances.push_back(std::move(fp));
    return true;
  }
  return false;
}

std::vector<GlassInstance> SegmenterNoise::apply(std::vector<GlassInstance> instances, const cv::Mat& labels,
                                                 const cv::Mat& depth) {
  if (!config_.enabled) return instances;
  if (labels.size() != depth.size())
    fail("SegmenterNoise: label image is ", labels.cols, "x", labels.rows, " but depth is ", depth.cols, "x",
         depth.rows);
  ++stats_.frames;
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> gauss(0.0, 1.0);
  if (unit(rng_) < config_.miss_rate) {
    ++stats_.missed_frames;
    instances.clear();
  }
  std::vector<GlassInstance> out;
  for (auto& inst : instances) {
    degradeMask(inst);
    if (inst.box.area() == 0) {
      ++stats_.vanished;
      continue;
    }
    out.push_back(std::move(inst));
  }
  if (unit(rng_) < config_.false_positive_rate && addFalsePositive(out, labels, depth))
    ++stats_.false_positives;
  for (auto& inst : out)
    inst.confidence = std::clamp(inst.confidence + config_.confidence_jitter * gauss(rng_), 0.0, 1.0);
  return out;
}

}  // namespace glassnav

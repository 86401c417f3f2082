#pragma once
// Private: rewrites an ONNX export so that OpenCV 4.5–4.6's importer runs it as written (used by
// YoloSegSegmenter). Those versions ignore Split's sizes (they split into equal parts) and fail on the
// broadcast of a constant against a computed tensor, both of which an Ultralytics YOLOv8-seg export has.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace glassnav::perception_detail {

/// What rewriteForOpenCv() did and what it found.
struct OnnxRewrite {
  std::string bytes;             ///< the rewritten model, serialized ONNX
  int splits_to_slices = 0;      ///< Split nodes with sizes replaced by one Slice per part [-]
  int constants_expanded = 0;    ///< broadcast constants written out at the full output shape [-]
  std::string output0, output1;  ///< names of the boxes/scores (rank 3) and prototype (rank 4) outputs
  std::vector<std::int64_t> output0_shape, output1_shape;  ///< as ONNX shape inference gives them
  /// The raw head [1, 4·16 + nc, N] (box DFL logits and class logits before Split), when the graph
  /// has one (every YOLOv8 export); empty otherwise (e.g. the tiny test model).
  std::string raw_head;
};

/// Reads `file`, checks that its input is 1×3×height×width (a dynamic input is fixed to it), infers
/// every shape, replaces each Split with sizes by Slices, expands every non-scalar constant operand of
/// Add/Sub/Mul/Div to the node's output shape, and serializes the result. Throws glassnav::Error naming
/// the file, and the node and op where one cannot be served.
OnnxRewrite rewriteForOpenCv(const std::filesystem::path& file, int width, int height);

}  // namespace glassnav::perception_detail

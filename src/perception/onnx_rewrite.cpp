// ONNX graph rewriting for OpenCV 4.5–4.6 (onnx_rewrite.hpp): sized Splits → Slices, broadcast constants →
// full-shape constants, with shapes from ONNX shape inference (Debian's libonnx).
#include "onnx_rewrite.hpp"

#include "glassnav/error.hpp"

#include <onnx/onnx_pb.h>
#include <onnx/shape_inference/implementation.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <map>
#include <numeric>
#include <sstream>

namespace glassnav::perception_detail {

namespace {

using Shape = std::vector<std::int64_t>;  // -1: unknown dimension

std::string shapeText(const Shape& s) {
  std::ostringstream os;
  os << "[";
  for (size_t i = 0; i < s.size(); ++i) os << (i ? ", " : "") << s[i];
  os << "]";
  return os.str();
}

std::int64_t numel(const Shape& s) {
  return std::accumulate(s.begin(), s.end(), std::int64_t{1}, std::multiplies<>());
}

Shape shapeOf(const onnx::ValueInfoProto& v) {
  Shape s;
  if (!v.type().has_tensor_type() || !v.type().tensor_type().has_shape()) return s;
  for (const auto& d : v.type().tensor_type().shape().dim())
    s.push_back(d.has_dim_value() ? d.dim_value() : -1);
  return s;
}

bool known(const Shape& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](std::int64_t d) { return d >= 0; });
}

// Values of a constant tensor as doubles (float, double, int32, int64; raw or typed storage).
std::vector<double> values(const onnx::TensorProto& t, const std::string& where) {
  const std::int64_t n = numel(Shape(t.dims().begin(), t.dims().end()));
  std::vector<double> out(static_cast<size_t>(n));
  const std::string& raw = t.raw_data();
  auto read = [&](auto tag, const auto& typed) {
    using T = decltype(tag);
    for (std::int64_t i = 0; i < n; ++i) {
      T v{};
      if (!raw.empty())
        std::memcpy(&v, raw.data() + i * static_cast<std::int64_t>(sizeof(T)), sizeof(T));
      else
        v = static_cast<T>(typed.Get(static_cast<int>(i)));
      out[static_cast<size_t>(i)] = static_cast<double>(v);
    }
  };
  const size_t have = raw.empty() ? 0 : raw.size();
  auto check = [&](size_t elem, int typed_size) {
    if (raw.empty() ? typed_size != n : have != static_cast<size_t>(n) * elem)
      fail("constant '", t.name(), "' of ", where, " holds fewer values than its shape needs");
  };
  switch (t.data_type()) {
    case onnx::TensorProto::FLOAT:
      check(4, t.float_data_size()), read(float{}, t.float_data());
      break;
    case onnx::TensorProto::DOUBLE:
      check(8, t.double_data_size()), read(double{}, t.double_data());
      break;
    case onnx::TensorProto::INT64:
      check(8, t.int64_data_size()), read(std::int64_t{}, t.int64_data());
      break;
    case onnx::TensorProto::INT32:
      check(4, t.int32_data_size()), read(std::int32_t{}, t.int32_data());
      break;
    default:
      fail("constant '", t.name(), "' of ", where, " has ONNX data type ", t.data_type(),
           " (float, double, int32 or int64 expected)");
  }
  return out;
}

onnx::TensorProto makeTensor(const std::string& name, const Shape& dims, const std::vector<double>& v,
                             bool as_int64) {
  onnx::TensorProto t;
  t.set_name(name);
  for (auto d : dims) t.add_dims(d);
  t.set_data_type(as_int64 ? onnx::TensorProto::INT64 : onnx::TensorProto::FLOAT);
  for (double x : v)
    as_int64 ? t.add_int64_data(static_cast<std::int64_t>(x)) : t.add_float_data(static_cast<float>(x));
  return t;
}

// numpy broadcasting of `v` (shape `from`) to `to`.
std::vector<double> broadcast(const std::vector<double>& v, Shape from, const Shape& to) {
  from.insert(from.begin(), to.size() - from.size(), 1);
  std::vector<double> out(static_cast<size_t>(numel(to)));
  std::vector<std::int64_t> idx(to.size(), 0);
  for (size_t k = 0; k < out.size(); ++k) {
    std::int64_t src = 0;
    for (size_t d = 0; d < to.size(); ++d) src = src * from[d] + (from[d] == 1 ? 0 : idx[d]);
    out[k] = v[static_cast<size_t>(src)];
    for (size_t d = to.size(); d-- > 0;)
      if (++idx[d] < to[d])
        break;
      else
        idx[d] = 0;
  }
  return out;
}

struct Graph {
  onnx::ModelProto model;
  std::string file;
  std::map<std::string, Shape> shapes;
  std::map<std::string, const onnx::TensorProto*> constants;
  bool uneven_split = false;  // a Split-18 num_outputs rewritten: its outputs' shapes are to be inferred
  bool defer_unknown = false;  // a sized Split whose input shape is unknown waits for the next pass
  bool deferred = false;

  std::string where(const onnx::NodeProto& n) const {
    return detail::concat("node '", n.name(), "' (op ", n.op_type(), ") of '", file, "'");
  }
  Shape shape(const std::string& tensor) const {
    const auto it = shapes.find(tensor);
    return it == shapes.end() ? Shape{} : it->second;
  }
  void index() {
    shapes.clear();
    constants.clear();
    const auto& g = model.graph();
    for (const auto& v : g.input()) shapes[v.name()] = shapeOf(v);
    for (const auto& v : g.value_info()) shapes[v.name()] = shapeOf(v);
    for (const auto& v : g.output()) shapes[v.name()] = shapeOf(v);
    for (const auto& t : g.initializer()) {
      constants[t.name()] = &t;
      shapes[t.name()] = Shape(t.dims().begin(), t.dims().end());
    }
    for (const auto& n : g.node())
      if (n.op_type() == "Constant" && n.output_size() == 1)
        for (const auto& a : n.attribute())
          if (a.name() == "value" && a.has_t()) {
            constants[n.output(0)] = &a.t();
            shapes[n.output(0)] = Shape(a.t().dims().begin(), a.t().dims().end());
          }
  }
};

void fixInput(Graph& g, int width, int height) {
  auto* in = g.model.mutable_graph()->mutable_input();
  for (auto& v : *in) {
    if (g.constants.count(v.name())) continue;  // old exporters list initializers as inputs
    auto* dims = v.mutable_type()->mutable_tensor_type()->mutable_shape()->mutable_dim();
    const Shape want{1, 3, height, width};
    if (dims->size() != 4)
      fail("YoloSegSegmenter: model '", g.file, "' input '", v.name(), "' has rank ", dims->size(),
           " (expected [1, 3, H, W])");
    for (int d = 0; d < 4; ++d) {
      auto& dim = (*dims)[d];
      if (!dim.has_dim_value() || dim.dim_value() <= 0)
        dim.set_dim_value(want[static_cast<size_t>(d)]);  // a dynamic export: fix it to the configured size
      else if (dim.dim_value() != want[static_cast<size_t>(d)])
        fail("YoloSegSegmenter: model '", g.file, "' input '", v.name(), "' is ", shapeText(shapeOf(v)),
             " but YoloSegConfig asks for ", shapeText(want), " (is ", width, "x", height,
             " the model's input size?)");
    }
  }
}

// One Slice per part of a Split with sizes, or with an uneven num_outputs; OpenCV 4.6 would split into equal
// parts instead, or refuse.
std::vector<onnx::NodeProto> splitToSlices(Graph& g, const onnx::NodeProto& n) {
  std::vector<double> sizes;
  std::int64_t axis = 0;
  for (const auto& a : n.attribute()) {
    if (a.name() == "axis") axis = a.i();
    if (a.name() == "split") sizes.assign(a.ints().begin(), a.ints().end());
  }
  if (n.input_size() > 1 && !n.input(1).empty()) {
    const auto it = g.constants.find(n.input(1));
    if (it == g.constants.end())
      fail("YoloSegSegmenter: ", g.where(n), " has split sizes that are not a constant");
    sizes = values(*it->second, g.where(n));
  }
  const Shape in = g.shape(n.input(0));
  if (sizes.empty()) {
    // Split-18's num_outputs: the last part is smaller when the axis does not divide evenly, which OpenCV
    // 4.6 refuses; equal parts it runs as written.
    const std::int64_t a = axis < 0 ? axis + static_cast<std::int64_t>(in.size()) : axis;
    if (a < 0 || a >= static_cast<std::int64_t>(in.size()) || in[static_cast<size_t>(a)] < 0) {
      g.deferred = g.deferred || g.defer_unknown;
      return {};
    }
    const std::int64_t dim = in[static_cast<size_t>(a)], parts = n.output_size();
    if (parts <= 1 || dim % parts == 0) return {};
    const std::int64_t chunk = (dim + parts - 1) / parts, last = dim - chunk * (parts - 1);
    if (last <= 0)
      fail("YoloSegSegmenter: ", g.where(n), " splits ", dim, " channels into ", parts,
           " parts of ", chunk, ", which leaves its last part empty");
    sizes.assign(static_cast<size_t>(parts - 1), static_cast<double>(chunk));
    sizes.push_back(static_cast<double>(last));
    g.uneven_split = true;
  }
  if (in.empty() && g.defer_unknown) {
    g.deferred = true;
    return {};
  }
  if (in.empty()) fail("YoloSegSegmenter: ", g.where(n), ": the shape of its input is unknown");
  if (axis < 0) axis += static_cast<std::int64_t>(in.size());
  if (axis < 0 || axis >= static_cast<std::int64_t>(in.size()) ||
      static_cast<int>(sizes.size()) != n.output_size() ||
      (in[static_cast<size_t>(axis)] >= 0 && std::accumulate(sizes.begin(), sizes.end(), 0.0) !=
                                                 static_cast<double>(in[static_cast<size_t>(axis)])))
    fail("YoloSegSegmenter: ", g.where(n), ": sizes do not add up to input ", shapeText(in), " along axis ",
         axis);
  std::vector<onnx::NodeProto> out;
  double start = 0;
  auto* inits = g.model.mutable_graph()->mutable_initializer();
  for (int k = 0; k < n.output_size(); ++k) {
    const std::string base = detail::concat(n.name(), "/glassnav_slice", k);
    *inits->Add() = makeTensor(base + "_starts", {1}, {start}, true);
    *inits->Add() = makeTensor(base + "_ends", {1}, {start + sizes[static_cast<size_t>(k)]}, true);
    *inits->Add() = makeTensor(base + "_axes", {1}, {static_cast<double>(axis)}, true);
    onnx::NodeProto s;
    s.set_name(base);
    s.set_op_type("Slice");
    for (const char* suffix : {"", "_starts", "_ends", "_axes"})
      s.add_input(*suffix ? base + suffix : n.input(0));
    s.add_output(n.output(k));
    out.push_back(std::move(s));
    start += sizes[static_cast<size_t>(k)];
  }
  return out;
}

// Constant operands of element-wise ops written out at the output shape: OpenCV 4.6 mis-handles a
// constant broadcast against a computed tensor (the stride constant [1, N] times boxes [1, 4, N]).
int expandBroadcasts(Graph& g, onnx::NodeProto& n) {
  const Shape out = g.shape(n.output(0));
  if (!known(out)) fail("YoloSegSegmenter: ", g.where(n), ": its output shape cannot be inferred");
  int expanded = 0;
  bool any_constant = false;
  for (int j = 0; j < n.input_size(); ++j) {
    const auto it = g.constants.find(n.input(j));
    if (it == g.constants.end()) continue;
    any_constant = true;
    const Shape c(it->second->dims().begin(), it->second->dims().end());
    if (numel(c) <= 1 || c == out) continue;  // scalars and full shapes run as written
    const std::string name = detail::concat(n.input(j), "/glassnav_full_", n.name(), "_", j);
    *g.model.mutable_graph()->add_initializer() =
        makeTensor(name, out, broadcast(values(*it->second, g.where(n)), c, out), false);
    n.set_input(j, name);
    ++expanded;
  }
  if (!any_constant && n.input_size() == 2 && g.shape(n.input(0)) != g.shape(n.input(1)))
    fail("YoloSegSegmenter: ", g.where(n), " broadcasts ", shapeText(g.shape(n.input(0))), " with ",
         shapeText(g.shape(n.input(1))), ", two computed tensors, which OpenCV 4.6 cannot run");
  return expanded;
}

void findOutputs(const Graph& g, OnnxRewrite& r) {
  const auto& outs = g.model.graph().output();
  if (outs.size() != 2)
    fail("YoloSegSegmenter: model '", g.file, "' has ", outs.size(),
         " outputs; a YOLOv8-seg export has 2 (output0 boxes/scores/coefficients, output1 prototypes)");
  const bool swapped = shapeOf(outs[0]).size() == 4 && shapeOf(outs[1]).size() == 3;
  r.output0 = outs[swapped ? 1 : 0].name();
  r.output1 = outs[swapped ? 0 : 1].name();
  r.output0_shape = g.shape(r.output0);
  r.output1_shape = g.shape(r.output1);
  if (r.output0_shape.size() != 3 || r.output1_shape.size() != 4) return;  // decodeYoloSeg reports the layout
  const std::int64_t nc = r.output0_shape[1] - 4 - r.output1_shape[1], n = r.output0_shape[2];
  for (const auto& node : g.model.graph().node())
    if (node.op_type() == "Concat" && g.shape(node.output(0)) == Shape{1, 4 * 16 + nc, n})
      r.raw_head = node.output(0);
}

// The raw head as a third graph output: OpenCV names layers differently across versions, outputs not.
void exposeRawHead(Graph& g, const OnnxRewrite& r) {
  if (r.raw_head.empty()) return;
  auto* v = g.model.mutable_graph()->add_output();
  v->set_name(r.raw_head);
  auto* t = v->mutable_type()->mutable_tensor_type();
  t->set_elem_type(onnx::TensorProto::FLOAT);
  for (auto d : g.shape(r.raw_head)) t->mutable_shape()->add_dim()->set_dim_value(d);
}

void inferShapes(Graph& g) {
  try {
    onnx::shape_inference::InferShapes(g.model);
  } catch (const std::exception& e) {
    fail("YoloSegSegmenter: ONNX shape inference failed on '", g.file, "': ", e.what());
  }
  g.index();
}

}  // namespace

OnnxRewrite rewriteForOpenCv(const std::filesystem::path& file, int width, int height) {
  Graph g;
  g.file = file.string();
  std::ifstream in(file, std::ios::binary);
  std::stringstream buf;
  buf << in.rdbuf();
  if (!in || !g.model.ParseFromString(buf.str()) || !g.model.has_graph())
    fail("YoloSegSegmenter: cannot read ONNX model '", g.file, "': not an ONNX ModelProto");
  g.index();
  fixInput(g, width, height);
  inferShapes(g);
  OnnxRewrite r;
  // An uneven Split's outputs have no inferred shape (its schema in libonnx 1.12 asks for equal parts), and
  // nor has what follows it: Splits below one wait for the next pass, after shapes are inferred again.
  for (bool last = false;;) {
    g.uneven_split = g.deferred = false;
    g.defer_unknown = !last;
    google::protobuf::RepeatedPtrField<onnx::NodeProto> nodes;
    for (const auto& n : g.model.graph().node()) {
      std::vector<onnx::NodeProto> slices =
          n.op_type() == "Split" ? splitToSlices(g, n) : std::vector<onnx::NodeProto>{};
      if (slices.empty()) {
        *nodes.Add() = n;
        continue;
      }
      ++r.splits_to_slices;
      for (auto& s : slices) *nodes.Add() = std::move(s);
    }
    g.model.mutable_graph()->mutable_node()->Swap(&nodes);
    if (g.uneven_split) {
      g.model.mutable_graph()->clear_value_info();
      inferShapes(g);
      continue;
    }
    g.index();  // Constant nodes were copied: point at the copies
    if (!g.deferred || last) break;
    last = true;  // no uneven Split left to explain an unknown shape: the next pass names the node
  }
  for (auto& n : *g.model.mutable_graph()->mutable_node())
    if (n.op_type() == "Add" || n.op_type() == "Sub" || n.op_type() == "Mul" || n.op_type() == "Div")
      r.constants_expanded += expandBroadcasts(g, n);
  findOutputs(g, r);
  exposeRawHead(g, r);
  r.bytes = g.model.SerializeAsString();
  return r;
}

}  // namespace glassnav::perception_detail

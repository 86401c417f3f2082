#!/usr/bin/python3
"""Writes a replica of an Ultralytics YOLOv8n-seg ONNX export (`yolo export format=onnx`), op for op, with
seeded random weights, and the outputs that its own numpy forward pass computes for a crafted image. The
tests run the replica through glassnav (OpenCV DNN) and compare (docs/PERCEPTION.md).

Graph, as torch.onnx writes the Ultralytics modules (ultralytics/nn/modules/{conv,block,head}.py) with
BatchNorm folded into the convolutions:
  Conv       Conv -> Sigmoid -> Mul (SiLU)
  C2f        Conv 1x1 -> Split (two halves) -> n Bottlenecks (Conv 3x3, Conv 3x3, Add if shortcut)
             -> Concat -> Conv 1x1
  SPPF       Conv 1x1 -> MaxPool 5 (x3) -> Concat -> Conv 1x1
  Upsample   Resize (nearest, asymmetric, floor; scales [1, 1, 2, 2])
  Segment    per level: cv2 (box, 4*16 ch), cv3 (classes), Concat, Reshape [1, 64+nc, -1];
             Concat over levels; Split [64, nc]; DFL: Reshape [1, 4, 16, N], Transpose, Softmax over the
             16 bins (opset 12: Transpose, Softmax(axis=3), Transpose), 1x1 Conv with weights 0..15,
             Reshape [1, 4, N]; dist2bbox: Split [2, 2], Sub/Add with the anchor constant [1, 2, N], Add,
             Div 2, Sub, Concat, Mul by the stride constant [1, N]; Sigmoid of the class logits; cv4
             mask coefficients Reshape [1, 32, -1] and Concat; output0 = Concat [boxes, scores, coefficients]
  Proto      Conv 3x3 -> ConvTranspose 2x2 stride 2 -> Conv 3x3 -> Conv 1x1 (32) = output1
At opset 12 Split sizes are an attribute and constants are initializers (as after onnx-simplifier); at
opset >= 13 Split sizes are an input and small constants are Constant nodes (as torch writes them); at
opset >= 18 a Split into equal parts (the C2f halves, dist2bbox's [2, 2]) carries Split-18's num_outputs
attribute instead (torch >= 2.1), the head's [64, nc] keeps its sizes input. python3-onnx 1.12 knows
opsets up to 17: an opset-18/19 model is checked as its opset-17 twin (the same graph with sized Splits).

Outputs (OUT_DIR/NAME.*):
  NAME_op<K>.onnx      the model at each opset K of --opsets
  NAME.ppm             the crafted 640 x 640 image (binary PPM, RGB)
  NAME.output0.f32     numpy output0 [1, 4+nc+32, 8400], float32 little endian (row-major)
  NAME.output1.f32     numpy output1 [1, 32, 160, 160]
  NAME.json            shapes, the confidence threshold chosen for the test and the expected detections
                       (cx, cy, w, h [input px], score, mask file) decoded as glassnav documents it
  NAME.mask<k>.pgm     expected mask of detection k (binary PGM, 255 inside)

The weights, image and expected outputs are the same at every opset (one forward pass serves them all).

Usage: make_yolov8_seg_replica.py OUT_DIR NAME --opsets 12,17,18,19 --nc 1|80 [--seed 1] [--variant ok]
"""
import argparse
import json
import os

import numpy as np
import onnx
from onnx import TensorProto, helper, numpy_helper

import yolo_replica_numpy as ref

SIZE = 640
NM = 32
REG_MAX = 16


class Graph:
    """Collects nodes and initializers; constants as initializers (opset 12) or Constant nodes."""

    def __init__(self, opset):
        self.opset = opset
        self.nodes, self.inits, self.count = [], [], 0

    def name(self, prefix):
        self.count += 1
        return f"/{prefix}_{self.count}"

    def const(self, value, prefix="const", weight=False):
        value = np.asarray(value)
        n = self.name(prefix)
        if weight or self.opset <= 12:
            self.inits.append(numpy_helper.from_array(value, n))
        else:
            self.nodes.append(helper.make_node("Constant", [], [n], name=n + "_node",
                                               value=numpy_helper.from_array(value, n + "_value")))
        return n

    def op(self, op_type, inputs, n_out=1, prefix=None, **attrs):
        n = self.name(prefix or op_type)
        outs = [f"{n}_out{i}" for i in range(n_out)]
        self.nodes.append(helper.make_node(op_type, inputs, outs, name=n, **attrs))
        return outs[0] if n_out == 1 else outs

    def split(self, x, sizes, axis):
        if self.opset <= 12:
            return self.op("Split", [x], len(sizes), axis=axis, split=list(sizes))
        if self.opset >= 18 and len(set(sizes)) == 1:
            return self.op("Split", [x], len(sizes), axis=axis, num_outputs=len(sizes))
        return self.op("Split", [x, self.const(np.array(sizes, np.int64), "split")], len(sizes), axis=axis)


def emit_conv(g, x, p, act=True, stride=1):
    w, b = p["w"], p["b"]
    k = w.shape[2]
    y = g.op("Conv", [x, g.const(w, "w", True), g.const(b, "b", True)], kernel_shape=[k, k],
             strides=[stride, stride], pads=[k // 2] * 4, dilations=[1, 1], group=1)
    return g.op("Mul", [y, g.op("Sigmoid", [y])]) if act else y


def emit_c2f(g, x, p):
    y = g.split(emit_conv(g, x, p["cv1"]), [p["c"], p["c"]], 1)
    ys = list(y)
    for m in p["m"]:
        h = emit_conv(g, emit_conv(g, ys[-1], m["cv1"]), m["cv2"])
        ys.append(g.op("Add", [ys[-1], h]) if m["add"] else h)
    return emit_conv(g, g.op("Concat", ys, axis=1), p["cv2"])


def emit_sppf(g, x, p):
    y = [emit_conv(g, x, p["cv1"])]
    for _ in range(3):
        y.append(g.op("MaxPool", [y[-1]], kernel_shape=[5, 5], strides=[1, 1], pads=[2, 2, 2, 2],
                      ceil_mode=0, dilations=[1, 1]))
    return emit_conv(g, g.op("Concat", y, axis=1), p["cv2"])


def emit_upsample(g, x):
    roi = g.const(np.array([], np.float32), "roi")
    scales = g.const(np.array([1, 1, 2, 2], np.float32), "scales")
    return g.op("Resize", [x, roi, scales], coordinate_transformation_mode="asymmetric", mode="nearest",
                nearest_mode="floor")


def emit_branch(g, x, p):
    return emit_conv(g, emit_conv(g, emit_conv(g, x, p[0]), p[1]), p[2], act=False)


def emit_softmax_bins(g, x):
    """Softmax over axis 1 of [1, 16, 4, N], as torch exports it at each opset."""
    if g.opset >= 13:
        return g.op("Softmax", [x], axis=1)
    t = g.op("Transpose", [x], perm=[0, 3, 2, 1])
    return g.op("Transpose", [g.op("Softmax", [t], axis=3)], perm=[0, 3, 2, 1])


def emit_head(g, feats, p, nc, n_anchor, variant="ok"):
    no = 4 * REG_MAX + nc
    levels, coefs = [], []
    for i, f in enumerate(feats):
        cat = g.op("Concat", [emit_branch(g, f, p["cv2"][i]), emit_branch(g, f, p["cv3"][i])], axis=1)
        levels.append(g.op("Reshape", [cat, g.const(np.array([1, no, -1], np.int64), "shape")]))
        coefs.append(g.op("Reshape", [emit_branch(g, f, p["cv4"][i]),
                                      g.const(np.array([1, NM, -1], np.int64), "shape")]))
    mc = g.op("Concat", coefs, axis=2)
    x_cat = g.op("Concat", levels, axis=2)
    if variant == "uneven-split":  # an identity through Split-18's num_outputs into unequal parts (33 + 32)
        c = no - no // 2
        parts = g.op("Split", [x_cat], 2, axis=1, num_outputs=2) if g.opset >= 18 else \
            g.op("Split", [x_cat, g.const(np.array([c, no - c], np.int64), "split")], 2, axis=1)
        x_cat = g.op("Concat", list(parts), axis=1)
    box, cls = g.split(x_cat, [4 * REG_MAX, nc], 1)
    # DFL
    d = g.op("Reshape", [box, g.const(np.array([1, 4, REG_MAX, n_anchor], np.int64), "shape")])
    d = emit_softmax_bins(g, g.op("Transpose", [d], perm=[0, 2, 1, 3]))
    dfl_w = np.arange(REG_MAX, dtype=np.float32).reshape(1, REG_MAX, 1, 1)
    d = g.op("Conv", [d, g.const(dfl_w, "dfl_w", True)], kernel_shape=[1, 1], strides=[1, 1],
             pads=[0, 0, 0, 0], dilations=[1, 1], group=1)
    d = g.op("Reshape", [d, g.const(np.array([1, 4, n_anchor], np.int64), "shape")])
    # dist2bbox (xywh) and strides
    anchors, strides = ref.make_anchors(SIZE)
    lt, rb = g.split(d, [2, 2], 1)
    a = g.const(anchors[None].astype(np.float32), "anchors")
    x1y1 = g.op("Sub", [a, lt])
    x2y2 = g.op("Add", [a, rb])
    c_xy = g.op("Div", [g.op("Add", [x1y1, x2y2]), g.const(np.array(2.0, np.float32), "two")])
    wh = g.op("Sub", [x2y2, x1y1])
    s = g.const(strides[None].astype(np.float32), "strides")
    if variant == "computed-broadcast":  # the strides as a computed tensor: a broadcast OpenCV 4.6 cannot run
        s = g.op("Identity", [g.const(strides[None].astype(np.float32), "strides")])
    dbox = g.op("Mul", [g.op("Concat", [c_xy, wh], axis=1), s])
    scores = cls if variant == "no-sigmoid" else g.op("Sigmoid", [cls])  # no-sigmoid: output0 breaks its layout
    y = g.op("Concat", [dbox, scores], axis=1)
    return g.op("Concat", [y, mc], axis=1)


def emit_proto(g, x, p):
    y = emit_conv(g, x, p["cv1"])
    w, b = p["up"]["w"], p["up"]["b"]
    y = g.op("ConvTranspose", [y, g.const(w, "w", True), g.const(b, "b", True)], kernel_shape=[2, 2],
             strides=[2, 2], pads=[0, 0, 0, 0], dilations=[1, 1], group=1)
    return emit_conv(g, emit_conv(g, y, p["cv2"]), p["cv3"])


def build(params, nc, opset, variant="ok"):
    g = Graph(opset)
    b = params["backbone"]
    x = "images"
    feats = {}
    for i, (kind, p) in enumerate(b):
        x = emit_conv(g, x, p, stride=2) if kind == "conv" else emit_c2f(g, x, p) if kind == "c2f" else \
            emit_sppf(g, x, p)
        feats[i] = x
    h = params["neck"]
    p4 = emit_c2f(g, g.op("Concat", [emit_upsample(g, feats[9]), feats[6]], axis=1), h["c2f12"])
    p3 = emit_c2f(g, g.op("Concat", [emit_upsample(g, p4), feats[4]], axis=1), h["c2f15"])
    n4 = emit_c2f(g, g.op("Concat", [emit_conv(g, p3, h["conv16"], stride=2), p4], axis=1), h["c2f18"])
    n5 = emit_c2f(g, g.op("Concat", [emit_conv(g, n4, h["conv19"], stride=2), feats[9]], axis=1), h["c2f21"])
    n_anchor = ref.make_anchors(SIZE)[0].shape[1]
    out0 = emit_head(g, [p3, n4, n5], params["head"], nc, n_anchor, variant)
    out1 = emit_proto(g, p3, params["proto"])
    for node in g.nodes:  # the export names the last Concat's and the last Mul's outputs
        node.output[:] = [{out0: "output0", out1: "output1"}.get(o, o) for o in node.output]
        node.input[:] = [{out0: "output0", out1: "output1"}.get(i, i) for i in node.input]
    graph = helper.make_graph(
        g.nodes, "main_graph",
        [helper.make_tensor_value_info("images", TensorProto.FLOAT, [1, 3, SIZE, SIZE])],
        [helper.make_tensor_value_info("output0", TensorProto.FLOAT, [1, 4 + nc + NM, n_anchor]),
         helper.make_tensor_value_info("output1", TensorProto.FLOAT, [1, NM, SIZE // 4, SIZE // 4])],
        g.inits)
    model = helper.make_model(graph, producer_name="pytorch", producer_version="2.0.0",
                              opset_imports=[helper.make_opsetid("", opset)])
    model.ir_version = 7 if opset <= 12 else 8
    model.metadata_props.add(key="names", value=str({k: f"class{k}" for k in range(nc)}))
    if opset <= 17:
        onnx.checker.check_model(model)
    else:
        build(params, nc, 17, variant)  # checked there: python3-onnx 1.12 has no opset-18 schemas
    return model


def write_ppm(path, rgb):
    with open(path, "wb") as f:
        f.write(b"P6\n%d %d\n255\n" % (rgb.shape[1], rgb.shape[0]))
        f.write(rgb.astype(np.uint8).tobytes())


def write_pgm(path, mask):
    with open(path, "wb") as f:
        f.write(b"P5\n%d %d\n255\n" % (mask.shape[1], mask.shape[0]))
        f.write((mask.astype(np.uint8) * 255).tobytes())


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("out_dir")
    parser.add_argument("name")
    parser.add_argument("--opsets", default="12,17", help="comma-separated opsets in [12, 19]")
    parser.add_argument("--nc", type=int, required=True, help="number of classes (1..1000)")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--variant", default="ok",
                        choices=["ok", "no-sigmoid", "computed-broadcast", "uneven-split"],
                        help="ok: the export; uneven-split: ok with an identity Split-18 into unequal parts on "
                             "the head (model only, ok's weights); others: broken graphs for the loader's error "
                             "tests (model only)")
    args = parser.parse_args()
    if not 1 <= args.nc <= 1000:
        raise SystemExit(f"--nc must be in [1, 1000] (got {args.nc})")
    opsets = [int(o) for o in args.opsets.split(",")]
    if any(not 12 <= o <= 19 for o in opsets):
        raise SystemExit(f"--opsets must lie in [12, 19] (got {args.opsets})")
    os.makedirs(args.out_dir, exist_ok=True)
    base = os.path.join(args.out_dir, args.name)
    # uneven-split computes what ok does, so it keeps ok's calibrated weights and expected outputs
    params = ref.make_params(args.nc, args.seed, calibrate=args.variant in ("ok", "uneven-split"))
    for opset in opsets:
        onnx.save(build(params, args.nc, opset, args.variant), f"{base}_op{opset}.onnx")
    if args.variant != "ok":
        return

    rgb = ref.crafted_image(SIZE)
    write_ppm(base + ".ppm", rgb)
    # The input exactly as the network gets it (cv::dnn::blobFromImage: float32 pixel × float32 1/255).
    images = (rgb.transpose(2, 0, 1)[None].astype(np.float32) * np.float32(1.0 / 255.0)).astype(np.float64)
    out0, out1 = ref.forward(params, images)
    out0.astype("<f4").tofile(base + ".output0.f32")
    out1.astype("<f4").tofile(base + ".output1.f32")
    threshold, dets = ref.decode(out0, out1, glass_class=0)
    meta = {"opsets": opsets, "nc": args.nc, "seed": args.seed, "imgsz": SIZE,
            "output0_shape": list(out0.shape), "output1_shape": list(out1.shape),
            "confidence_threshold": threshold, "nms_iou_threshold": ref.NMS_IOU, "detections": []}
    for k, d in enumerate(dets):
        mask_file = f"{args.name}.mask{k}.pgm"
        write_pgm(os.path.join(args.out_dir, mask_file), d["mask"])
        meta["detections"].append({"box_cxcywh": d["box"], "score": d["score"], "anchor": d["anchor"],
                                   "mask": mask_file, "mask_pixels": int(d["mask"].sum())})
    with open(base + ".json", "w") as f:
        json.dump(meta, f, indent=1)


if __name__ == "__main__":
    main()

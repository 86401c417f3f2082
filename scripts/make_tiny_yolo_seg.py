#!/usr/bin/python3
"""Writes a tiny ONNX model with the output layout of an Ultralytics YOLOv8-seg export, for testing
glassnav's YoloSegSegmenter through OpenCV's DNN module without trained weights.

Layout (exactly as `yolo export format=onnx` writes it):
  input  "images"  [1, 3, S, S]            RGB in [0, 1] (letterboxed, pad 114)
  output "output0" [1, 4 + nc + 32, N]     cx, cy, w, h [input px], nc class scores (sigmoid), 32 coefficients
  output "output1" [1, 32, S/4, S/4]       mask prototypes

What it computes (so tests know the truth): the S x S input is split into a 2 x 2 grid, one anchor per cell
(N = 4, index gy * 2 + gx) whose box is the cell. With the "blueness" b = B - R of a pixel,
  class 0 ("glass") score = sigmoid(GAIN * (mean b over the cell - T)),
  class 1 ("red")   score = sigmoid(GAIN * (mean (R - B) over the cell - T)),
  prototype 0 = MASK_GAIN * (mean b over each 4 x 4 block - 0.5), prototypes 1..31 = 0,
  coefficients = (1, 0, ..., 0),
so the decoded mask of a glass detection is the blue pixels inside its cell. Grey letterbox padding has
b = 0 and is never glass. Every Conv node carries kernel_shape (OpenCV 4.6 requires it).

Variants for bad-input tests (--variant): "transposed" writes output0 as [1, N, 4 + nc + 32] (the layout of
some other exporters), "one-output" drops output1.

Usage: make_tiny_yolo_seg.py OUT.onnx [--imgsz 64] [--variant ok|transposed|one-output]
"""
import argparse

import numpy as np
import onnx
from onnx import TensorProto, helper, numpy_helper

NC = 2
NM = 32
GAIN = 30.0
T = 0.1
MASK_GAIN = 20.0


def conv(name, x, out, weight, bias, stride):
    k = weight.shape[2]
    inits = [numpy_helper.from_array(weight.astype(np.float32), name + "_w"),
             numpy_helper.from_array(bias.astype(np.float32), name + "_b")]
    node = helper.make_node("Conv", [x, name + "_w", name + "_b"], [out], name=name,
                            kernel_shape=[k, k], strides=[stride, stride], pads=[0, 0, 0, 0])
    return node, inits


def build(size, variant="ok"):
    if size % 8 != 0 or size < 16:
        raise SystemExit(f"--imgsz must be a multiple of 8 and >= 16 (got {size})")
    cell = size // 2
    nodes, inits = [], []

    # Class logits over each grid cell: mean(B - R) and mean(R - B).
    w = np.zeros((NC, 3, cell, cell))
    w[0, 2], w[0, 0] = 1.0, -1.0
    w[1, 0], w[1, 2] = 1.0, -1.0
    w *= GAIN / (cell * cell)
    n, i = conv("cls_conv", "images", "cls_logit", w, np.full(NC, -GAIN * T), cell)
    nodes.append(n), inits.extend(i)
    nodes.append(helper.make_node("Sigmoid", ["cls_logit"], ["cls_prob"], name="cls_sigmoid"))

    # Boxes: a zero-weight 1 x 1 conv at the cell stride (so the graph stays image-shaped) plus the fixed
    # cell geometry.
    n, i = conv("box_conv", "images", "box_zero", np.zeros((4, 3, 1, 1)), np.zeros(4), cell)
    nodes.append(n), inits.extend(i)
    boxes = np.zeros((1, 4, 2, 2))
    for gy in range(2):
        for gx in range(2):
            boxes[0, :, gy, gx] = [(gx + 0.5) * cell, (gy + 0.5) * cell, cell, cell]
    inits.append(numpy_helper.from_array(boxes.astype(np.float32), "box_const"))
    nodes.append(helper.make_node("Add", ["box_zero", "box_const"], ["box"], name="box_add"))

    # Mask coefficients: constant (1, 0, ..., 0).
    cb = np.zeros(NM)
    cb[0] = 1.0
    n, i = conv("coef_conv", "images", "coef", np.zeros((NM, 3, 1, 1)), cb, cell)
    nodes.append(n), inits.extend(i)

    nodes.append(helper.make_node("Concat", ["box", "cls_prob", "coef"], ["head"], name="head_concat", axis=1))
    inits.append(numpy_helper.from_array(np.array([1, 4 + NC + NM, 4], dtype=np.int64), "head_shape"))
    head_shape = [1, 4 + NC + NM, 4]
    if variant == "transposed":
        nodes.append(helper.make_node("Reshape", ["head", "head_shape"], ["head_flat"], name="head_reshape"))
        nodes.append(helper.make_node("Transpose", ["head_flat"], ["output0"], name="head_transpose", perm=[0, 2, 1]))
        head_shape = [1, 4, 4 + NC + NM]
    else:
        nodes.append(helper.make_node("Reshape", ["head", "head_shape"], ["output0"], name="head_reshape"))

    # Prototypes at stride 4: channel 0 = MASK_GAIN * (mean blueness of the 4 x 4 block - 0.5).
    wp = np.zeros((NM, 3, 4, 4))
    wp[0, 2], wp[0, 0] = 1.0, -1.0
    wp *= MASK_GAIN / 16.0
    bp = np.zeros(NM)
    bp[0] = -MASK_GAIN * 0.5
    n, i = conv("proto_conv", "images", "output1", wp, bp, 4)
    nodes.append(n), inits.extend(i)

    outputs = [helper.make_tensor_value_info("output0", TensorProto.FLOAT, head_shape)]
    if variant == "one-output":
        nodes = [n for n in nodes if n.name != "proto_conv"]
        inits = [i for i in inits if not i.name.startswith("proto_conv")]
    else:
        outputs.append(helper.make_tensor_value_info("output1", TensorProto.FLOAT, [1, NM, size // 4, size // 4]))
    graph = helper.make_graph(
        nodes, "tiny_yolov8_seg",
        [helper.make_tensor_value_info("images", TensorProto.FLOAT, [1, 3, size, size])], outputs, inits)
    model = helper.make_model(graph, producer_name="glassnav make_tiny_yolo_seg.py",
                              opset_imports=[helper.make_opsetid("", 12)])
    model.ir_version = 7
    onnx.checker.check_model(model)
    return model


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("out", help="output .onnx file")
    parser.add_argument("--imgsz", type=int, default=64, help="square input size [px], multiple of 8")
    parser.add_argument("--variant", choices=["ok", "transposed", "one-output"], default="ok",
                        help="ok: the YOLOv8-seg layout; others: wrong layouts for bad-input tests")
    args = parser.parse_args()
    onnx.save(build(args.imgsz, args.variant), args.out)


if __name__ == "__main__":
    main()

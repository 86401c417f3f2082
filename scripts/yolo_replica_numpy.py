"""Seeded weights and a float64 numpy forward pass of YOLOv8n-seg (the Ultralytics modules, BatchNorm
folded), plus the decoding glassnav documents (docs/PERCEPTION.md), for make_yolov8_seg_replica.py. Written
from the module definitions, not from the ONNX graph, so that the graph is checked against an independent
computation."""
import numpy as np

NM = 32
REG_MAX = 16
NMS_IOU = 0.45
MASK_THRESHOLD = 0.5
HIDDEN_STD = 0.6  # pre-activation spread of hidden convs: SiLU's smooth range keeps float32 errors small


# ---------------------------------------------------------------- weights (YOLOv8n-seg widths)
def conv_p(rng, c1, c2, k, std=None, mean=0.0):
    """Random weights; the first forward pass rescales each output channel to `std` around `mean` plus a
    seeded offset (as trained BatchNorm, folded, keeps activations in range)."""
    w = rng.standard_normal((c2, c1, k, k)) / np.sqrt(c1 * k * k)
    std = HIDDEN_STD if std is None else std
    target = (std, mean + rng.standard_normal(c2) * 0.2 * std)
    return {"w": w.astype(np.float32), "b": np.zeros(c2, np.float32), "target": target}


def c2f_p(rng, c1, c2, n, shortcut):
    c = c2 // 2
    return {"c": c, "cv1": conv_p(rng, c1, 2 * c, 1), "cv2": conv_p(rng, (2 + n) * c, c2, 1),
            "m": [{"cv1": conv_p(rng, c, c, 3), "cv2": conv_p(rng, c, c, 3), "add": shortcut} for _ in range(n)]}


def sppf_p(rng, c1, c2):
    return {"cv1": conv_p(rng, c1, c1 // 2, 1), "cv2": conv_p(rng, c1 // 2 * 4, c2, 1)}


def make_params(nc, seed, size=640, calibrate=True):
    rng = np.random.default_rng(seed)
    backbone = [("conv", conv_p(rng, 3, 16, 3)), ("conv", conv_p(rng, 16, 32, 3)), ("c2f", c2f_p(rng, 32, 32, 1, True)),
                ("conv", conv_p(rng, 32, 64, 3)), ("c2f", c2f_p(rng, 64, 64, 2, True)),
                ("conv", conv_p(rng, 64, 128, 3)), ("c2f", c2f_p(rng, 128, 128, 2, True)),
                ("conv", conv_p(rng, 128, 256, 3)), ("c2f", c2f_p(rng, 256, 256, 1, True)),
                ("sppf", sppf_p(rng, 256, 256))]
    neck = {"c2f12": c2f_p(rng, 384, 128, 1, False), "c2f15": c2f_p(rng, 192, 64, 1, False),
            "conv16": conv_p(rng, 64, 64, 3), "c2f18": c2f_p(rng, 192, 128, 1, False),
            "conv19": conv_p(rng, 128, 128, 3), "c2f21": c2f_p(rng, 384, 256, 1, False)}
    c2, c3, c4 = 64, max(64, min(nc, 100)), 32
    head = {"cv2": [], "cv3": [], "cv4": []}
    for ch in (64, 128, 256):
        head["cv2"].append([conv_p(rng, ch, c2, 3), conv_p(rng, c2, c2, 3), conv_p(rng, c2, 4 * REG_MAX, 1, 0.8)])
        cls = conv_p(rng, c3, nc, 1, 1.5, -3.0)
        cls["target"][1][0] += 1.5 if nc > 1 else 0.0  # glass (class 0) wins often enough among 80
        head["cv3"].append([conv_p(rng, ch, c3, 3), conv_p(rng, c3, c3, 3), cls])
        head["cv4"].append([conv_p(rng, ch, c4, 3), conv_p(rng, c4, c4, 3), conv_p(rng, c4, NM, 1, 1.0, 0.3)])
    up = {"w": (rng.standard_normal((64, 64, 2, 2)) / np.sqrt(64)).astype(np.float32),
          "b": (rng.standard_normal(64) * 0.05).astype(np.float32)}
    proto = {"cv1": conv_p(rng, 64, 64, 3), "up": up, "cv2": conv_p(rng, 64, 64, 3), "cv3": conv_p(rng, 64, NM, 1)}
    params = {"backbone": backbone, "neck": neck, "head": head, "proto": proto}
    if calibrate:  # the first pass folds each conv's BatchNorm (broken variants for error tests skip it)
        forward(params, crafted_image(size).transpose(2, 0, 1)[None] / 255.0)
    return params


def make_anchors(size):
    """ultralytics.utils.tal.make_anchors with offset 0.5: anchors [2, N] (grid units), strides [1, N]."""
    pts, strides = [], []
    for s in (8, 16, 32):
        n = size // s
        sy, sx = np.meshgrid(np.arange(n) + 0.5, np.arange(n) + 0.5, indexing="ij")
        pts.append(np.stack((sx, sy), -1).reshape(-1, 2))
        strides.append(np.full((n * n, 1), float(s)))
    return np.concatenate(pts).T, np.concatenate(strides).T


def crafted_image(size):
    """RGB uint8: a gradient with coloured rectangles and a checkerboard, so every level sees structure."""
    y, x = np.mgrid[0:size, 0:size]
    img = np.stack(((x * 255) // size, (y * 255) // size, ((x + y) * 127) // size), -1).astype(np.int64)
    img[100:300, 80:260] = (40, 90, 220)
    img[350:600, 300:560] = (200, 40, 30)
    img[60:220, 400:600] = np.where(((x[60:220, 400:600] // 16 + y[60:220, 400:600] // 16) % 2)[..., None] == 0,
                                    (250, 250, 250), (10, 10, 10))
    img[420:520, 40:200] = (114, 114, 114)
    return img.astype(np.uint8)


# ---------------------------------------------------------------- forward (float64)
def conv(x, p, act=True, stride=1):
    c2, c1, k, _ = p["w"].shape
    pad = k // 2
    xp = np.pad(x, ((0, 0), (pad, pad), (pad, pad)))
    h = (xp.shape[1] - k) // stride + 1
    wd = (xp.shape[2] - k) // stride + 1
    win = np.lib.stride_tricks.sliding_window_view(xp, (k, k), axis=(1, 2))[:, ::stride, ::stride][:, :h, :wd]
    cols = win.transpose(0, 3, 4, 1, 2).reshape(c1 * k * k, h * wd)
    y = (p["w"].astype(np.float64).reshape(c2, -1) @ cols).reshape(c2, h, wd)
    if "target" in p:  # first pass: fold a BatchNorm that maps this channel to its target statistics
        std, mean = p.pop("target")
        # One scale per layer, not per channel: a channel that hardly varies on the calibration image
        # must not be amplified (that would make the replica ill-conditioned against float32 rounding).
        scale = std / max(float(y.std()), 1e-6)
        p["w"] = (p["w"] * scale).astype(np.float32)
        p["b"] = (mean - y.mean(axis=(1, 2)) * scale).astype(np.float32)
        y = (p["w"].astype(np.float64).reshape(c2, -1) @ cols).reshape(c2, h, wd)
    y = y + p["b"].astype(np.float64)[:, None, None]
    return y / (1.0 + np.exp(-y)) if act else y


def c2f(x, p):
    y = conv(x, p["cv1"])
    ys = [y[: p["c"]], y[p["c"]:]]
    for m in p["m"]:
        h = conv(conv(ys[-1], m["cv1"]), m["cv2"])
        ys.append(ys[-1] + h if m["add"] else h)
    return conv(np.concatenate(ys), p["cv2"])


def maxpool5(x):
    xp = np.pad(x, ((0, 0), (2, 2), (2, 2)), constant_values=-np.inf)
    return np.lib.stride_tricks.sliding_window_view(xp, (5, 5), axis=(1, 2)).max(axis=(3, 4))


def sppf(x, p):
    y = [conv(x, p["cv1"])]
    for _ in range(3):
        y.append(maxpool5(y[-1]))
    return conv(np.concatenate(y), p["cv2"])


def upsample(x):
    return x.repeat(2, axis=1).repeat(2, axis=2)


def branch(x, p):
    return conv(conv(conv(x, p[0]), p[1]), p[2], act=False)


def head(feats, p, size):
    levels = [np.concatenate((branch(f, p["cv2"][i]), branch(f, p["cv3"][i]))).reshape(-1, f.shape[1] * f.shape[2])
              for i, f in enumerate(feats)]
    mc = np.concatenate([branch(f, p["cv4"][i]).reshape(NM, -1) for i, f in enumerate(feats)], axis=1)
    x = np.concatenate(levels, axis=1)
    box, cls = x[: 4 * REG_MAX], x[4 * REG_MAX:]
    logits = box.reshape(4, REG_MAX, -1)
    e = np.exp(logits - logits.max(axis=1, keepdims=True))
    dist = (e / e.sum(axis=1, keepdims=True) * np.arange(REG_MAX)[None, :, None]).sum(axis=1)
    anchors, strides = make_anchors(size)
    x1y1, x2y2 = anchors - dist[:2], anchors + dist[2:]
    dbox = np.concatenate(((x1y1 + x2y2) / 2, x2y2 - x1y1)) * strides
    return np.concatenate((dbox, 1.0 / (1.0 + np.exp(-cls)), mc))


def proto(x, p):
    y = conv(x, p["cv1"])
    w, b = p["up"]["w"].astype(np.float64), p["up"]["b"].astype(np.float64)
    c, h, wd = y.shape
    up = np.einsum("ihw,ioab->ohawb", y, w).reshape(w.shape[1], 2 * h, 2 * wd) + b[:, None, None]
    return conv(conv(up, p["cv2"]), p["cv3"])


def forward(params, images):
    """images [1, 3, S, S] in [0, 1] → (output0 [1, 4+nc+32, N], output1 [1, 32, S/4, S/4]), float64."""
    x = images[0]
    feats = {}
    for i, (kind, p) in enumerate(params["backbone"]):
        x = conv(x, p, stride=2) if kind == "conv" else c2f(x, p) if kind == "c2f" else sppf(x, p)
        feats[i] = x
    h = params["neck"]
    p4 = c2f(np.concatenate((upsample(feats[9]), feats[6])), h["c2f12"])
    p3 = c2f(np.concatenate((upsample(p4), feats[4])), h["c2f15"])
    n4 = c2f(np.concatenate((conv(p3, h["conv16"], stride=2), p4)), h["c2f18"])
    n5 = c2f(np.concatenate((conv(n4, h["conv19"], stride=2), feats[9])), h["c2f21"])
    return head([p3, n4, n5], params["head"], images.shape[2])[None], proto(p3, params["proto"])[None]


# ---------------------------------------------------------------- decoding (docs/PERCEPTION.md)
def thresholds(scores):
    """Thresholds keeping 8..30 candidates, each in a gap between sorted scores that float32 rounding
    cannot close (>= 1e-4), widest gap first."""
    s = np.sort(scores)[::-1]
    ks = sorted(range(8, min(30, len(s) - 1)), key=lambda k: s[k] - s[k - 1])
    return [float((s[k - 1] + s[k]) / 2) for k in ks if s[k - 1] - s[k] >= 1e-4]


def upsample_linear(m, factor):
    """cv::resize INTER_LINEAR for an integer upscale: half-pixel centres, edges replicated."""
    n = m.shape[0] * factor
    src = np.clip((np.arange(n) + 0.5) / factor - 0.5, 0, m.shape[0] - 1)
    i0 = np.floor(src).astype(int)
    i1 = np.minimum(i0 + 1, m.shape[0] - 1)
    f = src - i0
    rows = m[i0] * (1 - f)[:, None] + m[i1] * f[:, None]
    return rows[:, i0] * (1 - f)[None] + rows[:, i1] * f[None]


def box_iou(a, b):
    ix = max(0.0, min(a[0] + a[2], b[0] + b[2]) - max(a[0], b[0]))
    iy = max(0.0, min(a[1] + a[3], b[1] + b[3]) - max(a[1], b[1]))
    inter = ix * iy
    return inter / (a[2] * a[3] + b[2] * b[3] - inter)


def nms(o, cls, glass_class, threshold):
    """Greedy NMS as glassnav's; None when an IoU lies within 1e-3 of the threshold (not robust)."""
    cand = [a for a in np.flatnonzero(cls.argmax(axis=0) == glass_class) if cls[glass_class, a] >= threshold]
    cand.sort(key=lambda a: -cls[glass_class, a])
    kept = []
    for a in cand:
        box = (o[0, a] - o[2, a] / 2, o[1, a] - o[3, a] / 2, o[2, a], o[3, a])
        ious = [box_iou(box, k[1]) for k in kept]
        if any(abs(i - NMS_IOU) < 1e-3 for i in ious):
            return None
        if all(i <= NMS_IOU for i in ious) and len(kept) < 100:
            kept.append((a, box))
    return kept


def decode(out0, out1, glass_class):
    """(threshold, detections): the first robust threshold and its detections with masks."""
    o = out0[0]
    nc = o.shape[0] - 4 - NM
    cls = o[4:4 + nc]
    best = cls.argmax(axis=0) == glass_class
    for threshold in thresholds(cls[glass_class][best]):
        kept = nms(o, cls, glass_class, threshold)
        if kept is not None:
            break
    else:
        raise SystemExit("no confidence threshold gives a robust NMS for the test")
    protos = out1[0].reshape(NM, -1)
    size = out1.shape[2] * 4
    dets = []
    for a, box in kept:
        logit = (o[4 + nc:, a] @ protos).reshape(out1.shape[2], out1.shape[3])
        up = upsample_linear(1.0 / (1.0 + np.exp(-logit)), 4)
        x0, y0 = max(int(np.floor(box[0])), 0), max(int(np.floor(box[1])), 0)
        x1, y1 = min(int(np.ceil(box[0] + box[2])), size), min(int(np.ceil(box[1] + box[3])), size)
        mask = np.zeros((size, size), bool)
        if x1 > x0 and y1 > y0:
            mask[y0:y1, x0:x1] = up[y0:y1, x0:x1] > MASK_THRESHOLD
        if mask.any():
            dets.append({"box": [float(v) for v in o[:4, a]], "score": float(cls[glass_class, a]),
                         "anchor": int(a), "mask": mask})
    return threshold, dets

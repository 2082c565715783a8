#!/usr/bin/env python3
"""FLIP reference maps for tests/flip.rs, from NVIDIA's reference implementation.

usage: reference.py INPUT_DIR OUTPUT_DIR
INPUT_DIR holds what `cargo test --test flip -- --ignored write_flip_inputs` writes:
pairs.txt ("name width height" lines) and <name>.a.f32 / <name>.b.f32 (row-major
RGB, little-endian float32, sRGB in [0, 1], colour over black). For each pair this
runs flip_evaluator.evaluate(a, b, "LDR") (PyPI flip-evaluator 1.7, default
67.02 pixels per degree), writes OUTPUT_DIR/<name>.png (16-bit grey,
round(65535 * FLIP)) and prints the REFERENCE line for tests/flip.rs:
(name, the evaluator's mean, numpy.percentile(map, 95), map.max()).
Needs numpy, pillow and flip-evaluator (../shared/oracles/setup.sh installs them).
"""
import os
import sys

import numpy as np
from PIL import Image
import flip_evaluator as flip

src, dst = sys.argv[1], sys.argv[2]
os.makedirs(dst, exist_ok=True)
for line in open(os.path.join(src, "pairs.txt")):
    name, w, h = line.split()
    w, h = int(w), int(h)
    load = lambda s: np.ascontiguousarray(
        np.fromfile(os.path.join(src, f"{name}.{s}.f32"), dtype="<f4").reshape(h, w, 3))
    m, mean, _ = flip.evaluate(load("a"), load("b"), "LDR", applyMagma=False)
    m = np.asarray(m, np.float64).reshape(h, w)
    q = np.round(np.clip(m, 0, 1) * 65535).astype(np.uint16)
    Image.fromarray(q).save(os.path.join(dst, f"{name}.png"))
    print(f'    ("{name}", {mean!r}, {float(np.percentile(m, 95))!r}, {float(m.max())!r}),')

#!/usr/bin/env python3
"""Store an ONNX model's float32 weights as float16, each followed by a Cast back to float32, so
the file is half the size and the graph still computes in float32 (ONNX Runtime folds the casts
when it loads the model). Used by train_yolo.py on the exported detector; the figures in
docs/tracking.md are measured on the compacted file.

    .venv/bin/python training/track/compact_onnx.py IN.onnx OUT.onnx
"""
import sys

import numpy as np
import onnx
from onnx import helper, numpy_helper


def compact(src, dst, min_elements=16):
    m = onnx.load(src)
    g = m.graph
    keep, casts = [], []
    for init in g.initializer:
        a = numpy_helper.to_array(init)
        if a.dtype == np.float32 and a.size >= min_elements:
            half = init.name + "__fp16"
            keep.append(numpy_helper.from_array(a.astype(np.float16), half))
            casts.append(helper.make_node("Cast", [half], [init.name], to=onnx.TensorProto.FLOAT, name=init.name + "__cast"))
        else:
            keep.append(init)
    del g.initializer[:]
    g.initializer.extend(keep)
    # graph inputs that shadow initializers (old IR versions) would no longer match
    names = {c.output[0] for c in casts}
    inputs = [i for i in g.input if i.name not in names]
    del g.input[:]
    g.input.extend(inputs)
    nodes = list(g.node)
    del g.node[:]
    g.node.extend(casts + nodes)
    onnx.checker.check_model(m)
    onnx.save(m, dst)


if __name__ == "__main__":
    compact(sys.argv[1], sys.argv[2])

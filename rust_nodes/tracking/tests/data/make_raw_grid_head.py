#!/usr/bin/env python3
"""Writes raw_grid_head.onnx: a stand-in for YOLOv5's older raw-grid export (one level,
[1, 3, 4, 4, 6]: 3 anchors on a 4x4 grid, 5 + 1 values) from a [1, 3, 32, 32] input.
Run with the project's venv: .venv/bin/python rust_nodes/tracking/tests/data/make_raw_grid_head.py"""
import os

import numpy as np
import onnx
from onnx import TensorProto, helper, numpy_helper

inp = helper.make_tensor_value_info("images", TensorProto.FLOAT, [1, 3, 32, 32])
out = helper.make_tensor_value_info("output", TensorProto.FLOAT, [1, 3, 4, 4, 6])
pool = helper.make_node("AveragePool", ["images"], ["p"], kernel_shape=[8, 8], strides=[8, 8])
shape = numpy_helper.from_array(np.array([1, 3, 4, 4, 1], dtype=np.int64), "s")
rs = helper.make_node("Reshape", ["p", "s"], ["r"])
reps = numpy_helper.from_array(np.array([1, 1, 1, 1, 6], dtype=np.int64), "reps")
tile = helper.make_node("Tile", ["r", "reps"], ["output"])
g = helper.make_graph([pool, rs, tile], "raw_grid_head", [inp], [out], initializer=[shape, reps])
m = helper.make_model(g, opset_imports=[helper.make_opsetid("", 17)], producer_name="snow_nav test")
m.ir_version = 8
onnx.checker.check_model(m)
onnx.save(m, os.path.join(os.path.dirname(os.path.abspath(__file__)), "raw_grid_head.onnx"))

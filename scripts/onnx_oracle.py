#!/usr/bin/env python3
"""The ONNX reference for hint2's tests: onnxruntime (CPU, one thread).

    onnx_oracle.py run     < request.json > reply.json
        request: {"cases": [{"model": "a.onnx", "inputs": {"x": {"shape": [2, 3], "data": [...]}}}]}
        reply:   {"results": [{"outputs": {"y": {"shape": [...], "data": [...]}}} | {"error": "..."}]}
    onnx_oracle.py make DIR
        writes third-party-style models (built with the `onnx` package, in the
        node patterns PyTorch's exporter emits) into DIR, and DIR/models.json
        listing each file with its input names and shapes ("batch" = free).
"""
import json
import os
import sys

import numpy as np


def run():
    import onnxruntime as ort
    req = json.load(sys.stdin)
    so = ort.SessionOptions()
    so.intra_op_num_threads = 1
    so.inter_op_num_threads = 1
    so.log_severity_level = 3
    out = []
    for case in req["cases"]:
        try:
            s = ort.InferenceSession(case["model"], so, providers=["CPUExecutionProvider"])
            feeds = {k: np.asarray(v["data"], dtype=np.float32).reshape(v["shape"]) for k, v in case["inputs"].items()}
            names = [o.name for o in s.get_outputs()]
            vals = s.run(names, feeds)
            out.append({"outputs": {n: {"shape": list(v.shape), "data": v.astype(np.float64).ravel().tolist()} for n, v in zip(names, vals)}})
        except Exception as e:  # report every failure to the test
            out.append({"error": f"{type(e).__name__}: {e}"})
    json.dump({"results": out}, sys.stdout)


def make(d):
    import onnx
    from onnx import TensorProto, helper, numpy_helper

    rng = np.random.default_rng(7)
    os.makedirs(d, exist_ok=True)
    listing = []

    def w(*shape):
        return (rng.standard_normal(shape) * 0.4).astype(np.float32)

    def save(name, nodes, inputs, outputs, inits, opset):
        g = helper.make_graph(nodes, name,
                              [helper.make_tensor_value_info(n, TensorProto.FLOAT, s) for n, s in inputs],
                              [helper.make_tensor_value_info(n, TensorProto.FLOAT, s) for n, s in outputs],
                              inits)
        m = helper.make_model(g, opset_imports=[helper.make_opsetid("", opset)], producer_name="onnx.helper")
        m.ir_version = 8
        onnx.checker.check_model(m, full_check=True)
        onnx.save(m, os.path.join(d, name + ".onnx"))
        listing.append({"file": name + ".onnx", "inputs": [{"name": n, "shape": s} for n, s in inputs]})

    # A diffusion-policy noise MLP as PyTorch exports it at opset 17: Mish as
    # Softplus -> Tanh -> Mul, Unsqueeze with an axes input, Flatten, Concat.
    inits = [numpy_helper.from_array(np.array([1], np.int64), "ax1"),
             numpy_helper.from_array(np.exp(-np.log(10000) * np.arange(8) / 7).astype(np.float32).reshape(1, 8), "freqs"),
             numpy_helper.from_array(w(32, 6 + 16 + 16), "W0"), numpy_helper.from_array(w(32), "b0"),
             numpy_helper.from_array(w(32, 32), "W1"), numpy_helper.from_array(w(32), "b1"),
             numpy_helper.from_array(w(8, 32), "W2"), numpy_helper.from_array(w(8), "b2"),
             numpy_helper.from_array(np.array([-1, 4, 2], np.int64), "outshape")]
    nodes = [helper.make_node("Flatten", ["obs"], ["obs_f"], axis=1),
             helper.make_node("Flatten", ["sample"], ["s_f"], axis=1),
             helper.make_node("Unsqueeze", ["timestep", "ax1"], ["t2"]),
             helper.make_node("Mul", ["t2", "freqs"], ["arg"]),
             helper.make_node("Sin", ["arg"], ["sin"]),
             helper.make_node("Cos", ["arg"], ["cos"]),
             helper.make_node("Concat", ["obs_f", "sin", "cos", "s_f"], ["x"], axis=1),
             helper.make_node("Gemm", ["x", "W0", "b0"], ["h0"], transB=1),
             helper.make_node("Softplus", ["h0"], ["sp0"]),
             helper.make_node("Tanh", ["sp0"], ["th0"]),
             helper.make_node("Mul", ["h0", "th0"], ["a0"]),
             helper.make_node("Gemm", ["a0", "W1", "b1"], ["h1"], transB=1),
             helper.make_node("Relu", ["h1"], ["a1"]),
             helper.make_node("Gemm", ["a1", "W2", "b2"], ["h2"], transB=1),
             helper.make_node("Reshape", ["h2", "outshape"], ["noise"])]
    save("torch_style_noise_mlp", nodes,
         [("obs", ["batch", 2, 3]), ("sample", ["batch", 8, 2]), ("timestep", ["batch"])],
         [("noise", ["batch", 4, 2])], inits, 17)

    # Opset 11: Unsqueeze/Squeeze with axes attributes, Dropout, Constant nodes,
    # MatMul + Add instead of Gemm, LeakyRelu, Sigmoid, Sub, Div, Neg, Abs, Exp, Log, Sqrt.
    nodes = [helper.make_node("Constant", [], ["c2"], value=numpy_helper.from_array(np.array(2.0, np.float32))),
             helper.make_node("Constant", [], ["W"], value=numpy_helper.from_array(w(5, 6))),
             helper.make_node("MatMul", ["x", "W"], ["m"]),
             helper.make_node("Add", ["m", "bias"], ["mb"]),
             helper.make_node("LeakyRelu", ["mb"], ["lr"], alpha=0.1),
             helper.make_node("Dropout", ["lr"], ["dr"]),
             helper.make_node("Sigmoid", ["dr"], ["sg"]),
             helper.make_node("Sub", ["sg", "c2"], ["sb"]),
             helper.make_node("Div", ["sb", "c2"], ["dv"]),
             helper.make_node("Neg", ["dv"], ["ng"]),
             helper.make_node("Abs", ["ng"], ["ab"]),
             helper.make_node("Exp", ["ab"], ["ex"]),
             helper.make_node("Log", ["ex"], ["lg"]),
             helper.make_node("Sqrt", ["ex"], ["sq"]),
             helper.make_node("Mul", ["lg", "sq"], ["pr"]),
             helper.make_node("Unsqueeze", ["pr"], ["u"], axes=[1]),
             helper.make_node("Squeeze", ["u"], ["y"], axes=[1])]
    save("opset11_mixed", nodes, [("x", ["batch", 5])], [("y", ["batch", 6])],
         [numpy_helper.from_array(w(6), "bias")], 11)

    # A batched MatMul, Transpose with a permutation, Tanh, Identity, native Mish (opset 18).
    nodes = [helper.make_node("Transpose", ["a"], ["at"], perm=[0, 2, 1]),
             helper.make_node("MatMul", ["at", "b"], ["p"]),
             helper.make_node("Mish", ["p"], ["mi"]),
             helper.make_node("Tanh", ["mi"], ["th"]),
             helper.make_node("Identity", ["th"], ["y"])]
    save("batched_transpose_mish", nodes, [("a", ["batch", 4, 3]), ("b", ["batch", 4, 5])],
         [("y", ["batch", 3, 5])], [], 18)

    with open(os.path.join(d, "models.json"), "w") as f:
        json.dump(listing, f, indent=1)
    json.dump({"models": len(listing)}, sys.stdout)


if __name__ == "__main__":
    if len(sys.argv) >= 2 and sys.argv[1] == "run":
        run()
    elif len(sys.argv) == 3 and sys.argv[1] == "make":
        make(sys.argv[2])
    else:
        sys.exit(__doc__)

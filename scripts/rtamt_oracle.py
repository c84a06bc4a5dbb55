#!/usr/bin/env python3
"""The STL reference for hint2's tests: RTAMT's discrete-time offline robustness.

Reads JSON on stdin:
    {"vars": ["x", "y"],
     "cases": [{"formula": "always[0:2](x < 0.5)",
                "traces": [{"x": [..], "y": [..]}, ...]}, ...]}
and writes JSON on stdout: {"results": [case, ...]} where each case is either
{"values": [[r(0), r(1), ...] per trace]} (infinities and NaN as the strings
"inf", "-inf" and "nan") or {"error": "..."} when RTAMT refuses the formula. Steps are one time
unit apart, so RTAMT's time bounds are hint2's step bounds.
"""
import json
import math
import sys

import rtamt


def encode(v):
    if math.isnan(v):
        return "nan"
    if math.isinf(v):
        return "inf" if v > 0 else "-inf"
    return v


def main():
    req = json.load(sys.stdin)
    out = []
    for case in req["cases"]:
        try:
            spec = rtamt.StlDiscreteTimeSpecification()
            for v in req["vars"]:
                spec.declare_var(v, "float")
            spec.spec = case["formula"]
            spec.parse()
            values = []
            for tr in case["traces"]:
                n = len(tr[req["vars"][0]])
                data = {"time": list(range(n))}
                data.update(tr)
                values.append([encode(r) for _, r in spec.evaluate(data)])
            out.append({"values": values})
        except Exception as e:  # RTAMT raises many kinds; report them all
            out.append({"error": f"{type(e).__name__}: {e}"})
    json.dump({"results": out}, sys.stdout)


if __name__ == "__main__":
    main()

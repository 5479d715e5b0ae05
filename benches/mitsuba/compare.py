#!/usr/bin/env python3
"""Compare two linear RGB EXR images of the same size: A (test) against B (reference).

    python benches/mitsuba/compare.py A.exr B.exr [--json]

Prints, over all pixels and the R, G, B channels:
  relMSE = mean( (a - b)^2 / (b^2 + 1e-2) )   relative MSE; the 1e-2 keeps dark pixels from dominating
  RMSE   = sqrt( mean( (a - b)^2 ) )
  mean ratio per channel = mean(A_c) / mean(B_c)   (1 = no overall bias/brightness mismatch)
and the number of non-finite values in each image (they are set to 0 before the metrics).
"""
import argparse
import json
import os
import sys

import numpy as np

EPS = 1e-2


def read_exr(path):
    """HxWx3 float64 array of an EXR's RGB channels (via mitsuba's Bitmap; alpha dropped)."""
    import mitsuba as mi
    if mi.variant() is None:
        mi.set_variant("scalar_rgb")
    bmp = mi.Bitmap(path)
    arr = np.array(bmp, copy=True).astype(np.float64)
    if arr.ndim == 2:
        arr = arr[:, :, None]
    if arr.shape[2] == 1:
        arr = np.repeat(arr, 3, axis=2)
    return arr[:, :, :3]


def metrics(a, b):
    if a.shape != b.shape:
        raise ValueError(f"image sizes differ: {a.shape} vs {b.shape}")
    bad_a = int(np.count_nonzero(~np.isfinite(a)))
    bad_b = int(np.count_nonzero(~np.isfinite(b)))
    a = np.where(np.isfinite(a), a, 0.0)
    b = np.where(np.isfinite(b), b, 0.0)
    d2 = (a - b) ** 2
    mb = b.reshape(-1, 3).mean(axis=0)
    ma = a.reshape(-1, 3).mean(axis=0)
    return {
        "relmse": float(np.mean(d2 / (b * b + EPS))),
        "rmse": float(np.sqrt(np.mean(d2))),
        "mean_ratio": [float(x) for x in np.where(mb != 0, ma / np.where(mb != 0, mb, 1), np.nan)],
        "mean_a": [float(x) for x in ma],
        "mean_b": [float(x) for x in mb],
        "nonfinite_a": bad_a,
        "nonfinite_b": bad_b,
    }


def compare_files(pa, pb):
    return metrics(read_exr(pa), read_exr(pb))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("a", help="test image (EXR)")
    ap.add_argument("b", help="reference image (EXR)")
    ap.add_argument("--json", action="store_true", help="print one JSON object instead")
    args = ap.parse_args(argv)
    for p in (args.a, args.b):
        if not os.path.exists(p):
            sys.exit(f"compare.py: {p}: no such file")
    m = compare_files(args.a, args.b)
    if args.json:
        print(json.dumps(m))
        return
    r = m["mean_ratio"]
    print(f"relMSE {m['relmse']:.6g}")
    print(f"RMSE   {m['rmse']:.6g}")
    print(f"mean ratio A/B  R {r[0]:.4f}  G {r[1]:.4f}  B {r[2]:.4f}")
    if m["nonfinite_a"] or m["nonfinite_b"]:
        print(f"non-finite values: A {m['nonfinite_a']}  B {m['nonfinite_b']}")


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Region-wise bias check of a test EXR against a reference: block means and their ratio.

    python benches/mitsuba/regions.py TEST.exr REF.exr [--block 32] [--control CONTROL.exr] [--top 8]

Splits the image into BLOCK x BLOCK tiles and, per tile and channel, compares mean(test) with
mean(ref). Prints the tiles whose luminance ratio deviates most from 1 (only tiles with reference
luminance > 0.02 are ranked), the max |a-b| pixel, and the largest-value pixels of the test (fireflies).
With --control (e.g. a Mitsuba render at the same spp, another seed) it prints the same statistics for
the control, so noise and bias can be told apart: a tile far outside the control's spread is bias.
"""
import argparse
import numpy as np
import compare

W = np.array([0.2126, 0.7152, 0.0722])


def tiles(img, b):
    h, w, _ = img.shape
    h2, w2 = h // b * b, w // b * b
    return img[:h2, :w2].reshape(h2 // b, b, w2 // b, b, 3).mean(axis=(1, 3))


def report(name, a, ref, b, top):
    ta, tr = tiles(a, b), tiles(ref, b)
    la, lr = ta @ W, tr @ W
    mask = lr > 0.02
    ratio = np.where(mask, la / np.where(mask, lr, 1), np.nan)
    dev = np.abs(ratio - 1)
    print(f"{name}: tiles {b}x{b}, ranked {mask.sum()} / {mask.size}; luminance ratio "
          f"median {np.nanmedian(ratio):.4f}, std {np.nanstd(ratio):.4f}, "
          f"min {np.nanmin(ratio):.4f}, max {np.nanmax(ratio):.4f}")
    order = np.argsort(np.where(mask, dev, -1).ravel())[::-1][:top]
    for k in order:
        i, j = divmod(k, ratio.shape[1])
        rgb = ta[i, j] / np.maximum(tr[i, j], 1e-12)
        print(f"   tile row {i*b:3d}-{i*b+b-1:3d} col {j*b:3d}-{j*b+b-1:3d}: ref lum {lr[i,j]:.4f} "
              f"ratio {ratio[i,j]:.4f}  (R {rgb[0]:.3f} G {rgb[1]:.3f} B {rgb[2]:.3f})")
    d = np.abs(a - ref).max(axis=2)
    y, x = np.unravel_index(np.argmax(d), d.shape)
    print(f"   max |a-b| {d[y, x]:.4f} at (row {y}, col {x}); a {a[y, x].round(4)} ref {ref[y, x].round(4)}")
    l = a @ W
    ys, xs = np.unravel_index(np.argsort(l.ravel())[::-1][:3], l.shape)
    print("   brightest test pixels: " + ", ".join(
        f"(r{yy},c{xx}) {l[yy, xx]:.3g} vs ref {(ref[yy, xx] @ W):.3g}" for yy, xx in zip(ys, xs)))
    print(f"   non-finite values: {int(np.count_nonzero(~np.isfinite(a)))}")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("test")
    ap.add_argument("ref")
    ap.add_argument("--block", type=int, default=32)
    ap.add_argument("--control", default=None)
    ap.add_argument("--top", type=int, default=8)
    a = ap.parse_args()
    ref = compare.read_exr(a.ref)
    report("test", compare.read_exr(a.test), ref, a.block, a.top)
    if a.control:
        report("control", compare.read_exr(a.control), ref, a.block, a.top)


if __name__ == "__main__":
    main()

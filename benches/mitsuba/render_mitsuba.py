#!/usr/bin/env python3
"""Render a Mitsuba 3 twin of a Lustre scene to a linear float RGB EXR.

    python benches/mitsuba/render_mitsuba.py spheres --spp 64 --variant llvm_ad_rgb --seed 1 -o out.exr

Prints the phase timings (import, load, render, write) and the in-process total on stdout; the
whole-process time (interpreter start-up included) is for the caller to measure.
"""
import argparse
import os
import sys
import time

T0 = time.perf_counter()

DEFAULT_LLVM = "/usr/lib/x86_64-linux-gnu/libLLVM-19.so"
if "DRJIT_LIBLLVM_PATH" not in os.environ and os.path.exists(DEFAULT_LLVM):
    os.environ["DRJIT_LIBLLVM_PATH"] = DEFAULT_LLVM

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import twins  # noqa: E402

# Above this many samples (pixels x spp) in one wavefront, split the render into passes so the
# LLVM backend's memory stays bounded (each lane keeps its path state in memory).
MAX_LANES = 1 << 24


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("scene", choices=sorted(twins.SCENES))
    ap.add_argument("--spp", type=int, default=None, help="samples per pixel (default: the scene's)")
    ap.add_argument("--variant", default="llvm_ad_rgb", choices=["scalar_rgb", "llvm_ad_rgb"])
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--sampler", default="independent", choices=twins.SAMPLERS)
    ap.add_argument("--width", type=int, default=None)
    ap.add_argument("--height", type=int, default=None)
    ap.add_argument("--max-depth", type=int, default=None)
    ap.add_argument("--spp-per-pass", type=int, default=None,
                    help="samples per pass (default: all in one pass unless pixels*spp > 2^24)")
    ap.add_argument("--threads", type=int, default=None, help="Dr.Jit thread count (default: all cores)")
    ap.add_argument("-o", "--output", required=True, help="output .exr (linear float RGB)")
    ap.add_argument("--quiet", action="store_true", help="print only the total seconds")
    a = ap.parse_args(argv)

    import drjit as dr
    import mitsuba as mi
    mi.set_variant(a.variant)
    if a.threads:
        dr.set_thread_count(a.threads)
    t_import = time.perf_counter()

    film = twins.SCENES[a.scene]["film"]
    spp = a.spp or film["spp"]
    w, h = a.width or film["width"], a.height or film["height"]
    spp_pass = a.spp_per_pass
    if spp_pass is None and a.variant.startswith("llvm") and w * h * spp > MAX_LANES:
        spp_pass = max(1, MAX_LANES // (w * h))
        while spp % spp_pass:          # Mitsuba wants spp to be a multiple of samples_per_pass
            spp_pass -= 1
    scene = twins.load(a.scene, spp=spp, sampler=a.sampler, width=a.width, height=a.height,
                       seed=a.seed, max_depth=a.max_depth, samples_per_pass=spp_pass)
    t_load = time.perf_counter()
    eff = scene.sensors()[0].sampler().sample_count()
    if eff != spp:   # ldsampler rounds up to a power of 4, stratified/multijitter to a product of two
        print(f"render_mitsuba.py: note: sampler {a.sampler} uses {eff} spp, not {spp}", file=sys.stderr)

    img = mi.render(scene, spp=spp, seed=a.seed)
    dr.eval(img)
    dr.sync_thread()
    t_render = time.perf_counter()

    out = os.path.abspath(a.output)
    os.makedirs(os.path.dirname(out), exist_ok=True)
    tmp = out + ".tmp.exr"               # write then rename: never leave a half-written image
    mi.Bitmap(img, pixel_format=mi.Bitmap.PixelFormat.RGB).write(tmp)
    os.replace(tmp, out)
    t_end = time.perf_counter()

    if a.quiet:
        print(f"{t_end - T0:.3f}")
    else:
        print(f"scene={a.scene} variant={a.variant} sampler={a.sampler} spp={spp} "
              f"(effective {eff}) size={w}x{h} seed={a.seed} spp_per_pass={spp_pass or spp} -> {out}")
        print(f"seconds: import={t_import - T0:.3f} load={t_load - t_import:.3f} "
              f"render={t_render - t_load:.3f} write={t_end - t_render:.3f} total={t_end - T0:.3f}")


if __name__ == "__main__":
    main()

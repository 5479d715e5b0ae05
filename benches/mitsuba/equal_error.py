#!/usr/bin/env python3
"""Speed at equal error: Lustre against Mitsuba 3 (llvm_ad_rgb) on one scene.

    python benches/mitsuba/equal_error.py spheres [--spp 4,8,16,32,64,128,256] [--at 64]
           [--mitsuba-spp 16,...] [--lustre-spp 4,...] [--sampler independent,ldsampler,...]
           [--lustre target/release/lustre] [--lustre-threads T] [--ref-spp 4096] [--repeats 2]
           [--skip-mitsuba] [--skip-lustre] [--csv out.csv]

1. A high-spp Mitsuba reference is rendered once and cached as benches/mitsuba/out/NAME_ref.exr
   (delete it, or pass --rebuild-ref, to render it again; its seed differs from the test seeds).
2. For each spp: Mitsuba whole-process (`python render_mitsuba.py NAME --spp N --variant llvm_ad_rgb`)
   and Lustre whole-process (`lustre render scenes/NAME.lua --spp N -o OUT.exr --quiet --seed K`),
   each timed around the subprocess (wall clock, best of --repeats; the first run of a new spp also
   warms Dr.Jit's kernel cache, so with --repeats >= 2 Mitsuba is timed warm), and the RMSE of each
   image against the reference.
3. A table and a CSV (benches/mitsuba/out/NAME_equal_error.csv by default), then for each spp X in
   --at: the time Lustre needs to reach Mitsuba's RMSE at X (log-log interpolation in Lustre's
   (seconds, RMSE) points, a power-law fit when outside them) and the ratio
   speedup = t_Mitsuba(X) / t_Lustre(RMSE_Mitsuba(X))   (> 1: Lustre is faster at equal error).

The Lustre binary is looked up at --lustre, else $LUSTRE_BIN, else <repo>/target/release/lustre; when
missing (or when it fails) Lustre's rows are skipped and only Mitsuba's are reported.
--sampler takes a comma-separated list of Mitsuba samplers; each is measured (tool name
"mitsuba-SAMPLER" unless it is the only one and is `independent`) and compared against Lustre.
Every row records the 1-minute load average before and after it and the children's CPU time
(user+sys) of its fastest run; Lustre's stderr is kept in out/ee_lustre_SPP.stderr and any line
mentioning NaN/inf/warn is echoed. --skip-mitsuba / --skip-lustre re-use the rows of that tool from
an existing CSV (the --csv path), so one tool can be re-measured alone.
Note: the reference's own noise adds (about ref-spp/spp times smaller) to every measured MSE, equally for
both tools; keep the largest test spp well below --ref-spp.
"""
import argparse
import csv
import math
import os
import resource
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", ".."))
OUT = os.path.join(HERE, "out")
sys.path.insert(0, HERE)

import compare  # noqa: E402

REF_SEED = 987654


def run_timed(cmd, cwd=None, env=None):
    """(wall seconds, CompletedProcess, children's user+sys CPU seconds) of one subprocess."""
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    p = subprocess.run(cmd, cwd=cwd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    dt = time.perf_counter() - t0
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
    return dt, p, cpu


def mitsuba_cmd(scene, spp, seed, out, variant="llvm_ad_rgb", sampler="independent"):
    return [sys.executable, os.path.join(HERE, "render_mitsuba.py"), scene, "--spp", str(spp),
            "--variant", variant, "--sampler", sampler, "--seed", str(seed), "-o", out, "--quiet"]


def lustre_cmd(binary, scene, spp, seed, out, threads=None):
    cmd = [binary, "render", os.path.join(ROOT, "scenes", scene + ".lua"), "--spp", str(spp),
           "-o", out, "--quiet", "--seed", str(seed)]
    if threads:
        cmd += ["--threads", str(threads)]
    return cmd


def ensure_reference(scene, ref_spp, rebuild):
    ref = os.path.join(OUT, f"{scene}_ref.exr")
    if os.path.exists(ref) and not rebuild:
        print(f"reference: {ref} (cached)")
        return ref
    print(f"reference: rendering {ref} at {ref_spp} spp (llvm_ad_rgb) ...", flush=True)
    cmd = mitsuba_cmd(scene, ref_spp, REF_SEED, ref)
    cmd.remove("--quiet")
    dt, p, _ = run_timed(cmd)
    if p.returncode != 0:
        sys.exit(f"reference render failed:\n{p.stderr}")
    print(p.stdout.strip())
    print(f"reference: {dt:.1f} s")
    return ref


def measure(tool, make_cmd, spps, repeats, ref, cwd=None, scene=""):
    rows = []
    for i, spp in enumerate(spps):
        out = os.path.join(OUT, f"ee_{scene}_{tool}_{spp}.exr")
        times, cpus = [], []
        load_before = os.getloadavg()[0]
        for r in range(repeats):
            seed = 1 + i * 1000 + r         # never the reference's seed
            dt, p, cpu = run_timed(make_cmd(spp, seed, out), cwd=cwd)
            if p.returncode != 0:
                print(f"{tool} spp={spp} failed (exit {p.returncode}):\n{p.stderr.strip()[-2000:]}")
                return rows
            times.append(dt)
            cpus.append(cpu)
            if tool == "lustre":
                with open(os.path.splitext(out)[0] + ".stderr", "a") as f:
                    f.write(f"# seed {seed}\n{p.stderr}")
                for line in p.stderr.splitlines():
                    if any(k in line.lower() for k in ("nan", "inf", "warn", "error")):
                        print(f"  lustre spp={spp} seed={seed} stderr: {line.strip()}")
        load_after = os.getloadavg()[0]
        try:
            m = compare.compare_files(out, ref)   # image of the last repeat
        except Exception as e:                    # missing output, other size, unreadable file
            print(f"{tool} spp={spp}: cannot compare {out} with the reference: {e}")
            return rows
        best = min(range(len(times)), key=lambda k: times[k])
        rows.append({"tool": tool, "spp": spp, "seconds": times[best], "seconds_first": times[0],
                     "seconds_all": " ".join(f"{t:.3f}" for t in times), "cpu_seconds": cpus[best],
                     "load1_before": load_before, "load1_after": load_after,
                     "rmse": m["rmse"], "relmse": m["relmse"],
                     "mean_ratio_r": m["mean_ratio"][0], "mean_ratio_g": m["mean_ratio"][1],
                     "mean_ratio_b": m["mean_ratio"][2], "nonfinite": m["nonfinite_a"]})
        print(f"  {tool:8s} spp {spp:6d}  {times[best]:8.3f} s (all {rows[-1]['seconds_all']}; cpu "
              f"{cpus[best]:.2f} s; load {load_before:.2f}->{load_after:.2f})  RMSE {m['rmse']:.5g}",
              flush=True)
    return rows


def time_for_error(rows, target, key="seconds"):
    """Seconds at which a tool reaches RMSE `target`, from its (rows[key], RMSE) rows, interpolated in
    log-log space. Returns (seconds, how) with how in {'interpolated', 'extrapolated'}."""
    pts = sorted((r[key], r["rmse"]) for r in rows if r["rmse"] > 0 and r[key] > 0)
    if len(pts) < 2:
        return None, "too few points"
    lt = [math.log(t) for t, _ in pts]
    le = [math.log(e) for _, e in pts]
    lx = math.log(target)
    for k in range(len(pts) - 1):
        e0, e1 = le[k], le[k + 1]
        if min(e0, e1) <= lx <= max(e0, e1) and e0 != e1:
            f = (lx - e0) / (e1 - e0)
            return math.exp(lt[k] + f * (lt[k + 1] - lt[k])), "interpolated"
    # outside the measured range: least-squares power law log t = a + b log e
    n = len(pts)
    me, mt = sum(le) / n, sum(lt) / n
    var = sum((e - me) ** 2 for e in le)
    if var == 0:
        return None, "flat"
    b = sum((e - me) * (t - mt) for e, t in zip(le, lt)) / var
    a = mt - b * me
    return math.exp(a + b * lx), "extrapolated"


FIELDS = ["tool", "spp", "seconds", "seconds_first", "seconds_all", "cpu_seconds", "load1_before",
          "load1_after", "rmse", "relmse", "mean_ratio_r", "mean_ratio_g", "mean_ratio_b", "nonfinite"]


def read_rows(path, keep):
    if not os.path.exists(path):
        return []
    rows = []
    with open(path) as f:
        for r in csv.DictReader(f):
            if not keep(r["tool"]):
                continue
            for k in FIELDS:
                if k in ("tool", "seconds_all"):
                    continue
                if r.get(k) not in (None, ""):
                    r[k] = int(r[k]) if k in ("spp", "nonfinite") else float(r[k])
            rows.append(r)
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("scene")
    ap.add_argument("--spp", default="4,8,16,32,64,128,256", help="comma-separated spp list (both tools)")
    ap.add_argument("--mitsuba-spp", default=None, help="Mitsuba's spp list (default --spp)")
    ap.add_argument("--lustre-spp", default=None, help="Lustre's spp list (default --spp)")
    ap.add_argument("--sampler", default="independent", help="comma-separated Mitsuba samplers")
    ap.add_argument("--at", default=None, help="spp values of Mitsuba to compare at (default: all)")
    ap.add_argument("--ref-spp", type=int, default=4096)
    ap.add_argument("--rebuild-ref", action="store_true")
    ap.add_argument("--lustre", default=None, help="Lustre binary (default $LUSTRE_BIN or target/release/lustre)")
    ap.add_argument("--lustre-threads", type=int, default=None, help="Lustre --threads (default: its own)")
    ap.add_argument("--repeats", type=int, default=2, help="runs per point; the fastest is kept")
    ap.add_argument("--skip-mitsuba", action="store_true", help="re-use Mitsuba rows from --csv")
    ap.add_argument("--skip-lustre", action="store_true", help="re-use Lustre rows from --csv")
    ap.add_argument("--csv", default=None)
    ap.add_argument("--reuse-csv", default=None, help="CSV the --skip-* rows come from (default --csv)")
    a = ap.parse_args(argv)

    os.makedirs(OUT, exist_ok=True)
    lst = lambda s: [int(x) for x in s.split(",") if x.strip()]
    mspps = lst(a.mitsuba_spp or a.spp)
    lspps = lst(a.lustre_spp or a.spp)
    samplers = [s.strip() for s in a.sampler.split(",") if s.strip()]
    at = lst(a.at) if a.at else mspps
    path = a.csv or os.path.join(OUT, f"{a.scene}_equal_error.csv")
    reuse = a.reuse_csv or path
    if not os.path.exists(os.path.join(ROOT, "scenes", a.scene + ".lua")):
        print(f"note: {ROOT}/scenes/{a.scene}.lua not found (Lustre needs it)")
    ref = ensure_reference(a.scene, a.ref_spp, a.rebuild_ref)
    load1 = os.getloadavg()
    print(f"load average before timing: {load1[0]:.2f} {load1[1]:.2f} {load1[2]:.2f} on {os.cpu_count()} cores")
    if load1[0] > 0.5 * (os.cpu_count() or 1):
        print("warning: the machine is busy; timings will be inflated and noisy")

    def mname(s):
        return "mitsuba" if samplers == ["independent"] else f"mitsuba-{s}"

    rows = []
    if a.skip_mitsuba:
        rows += read_rows(reuse, lambda t: t.startswith("mitsuba"))
        print(f"Mitsuba: re-using {len(rows)} rows from {reuse}")
    else:
        for s in samplers:
            print(f"Mitsuba 3 llvm_ad_rgb, sampler {s} (whole process):")
            rows += measure(mname(s), lambda spp, seed, out, s=s: mitsuba_cmd(a.scene, spp, seed, out, sampler=s),
                            mspps, a.repeats, ref, scene=a.scene)

    binary = a.lustre or os.environ.get("LUSTRE_BIN") or os.path.join(ROOT, "target", "release", "lustre")
    binary = os.path.abspath(binary)
    lrows = []
    if a.skip_lustre:
        lrows = read_rows(reuse, lambda t: t == "lustre")
        print(f"Lustre: re-using {len(lrows)} rows from {reuse}")
    elif os.path.isfile(binary) and os.access(binary, os.X_OK):
        print(f"Lustre {binary} (whole process):")
        lrows = measure("lustre", lambda spp, seed, out: lustre_cmd(binary, a.scene, spp, seed, out,
                                                                    a.lustre_threads),
                        lspps, a.repeats, ref, cwd=ROOT, scene=a.scene)
    else:
        print(f"Lustre: {binary} not found — skipping its rows (build it with cargo build --release)")
    rows += lrows

    print()
    print(f"{'tool':22s} {'spp':>6s} {'seconds':>9s} {'cpu s':>7s} {'load':>5s} {'RMSE':>10s} {'relMSE':>10s}  mean ratio R/G/B")
    for r in rows:
        print(f"{r['tool']:22s} {r['spp']:6d} {r['seconds']:9.3f} {r['cpu_seconds']:7.2f} {r['load1_before']:5.2f} "
              f"{r['rmse']:10.5g} {r['relmse']:10.4g}  "
              f"{r['mean_ratio_r']:.3f}/{r['mean_ratio_g']:.3f}/{r['mean_ratio_b']:.3f}")

    ratios = []
    if lrows:
        for tool in sorted({r["tool"] for r in rows if r["tool"].startswith("mitsuba")}):
            mrows = {r["spp"]: r for r in rows if r["tool"] == tool}
            print()
            print(f"time for Lustre to reach {tool}'s RMSE at spp X:")
            for x in at:
                if x not in mrows:
                    continue
                m = mrows[x]
                t, how = time_for_error(lrows, m["rmse"])
                if t is None:
                    print(f"  X={x}: {how}")
                    continue
                tc, _ = time_for_error(lrows, m["rmse"], key="cpu_seconds")
                ratios.append({"mitsuba": tool, "spp": x, "mitsuba_seconds": m["seconds"],
                               "mitsuba_rmse": m["rmse"], "lustre_seconds": t,
                               "speedup": m["seconds"] / t, "how": how,
                               "mitsuba_cpu_seconds": m["cpu_seconds"], "lustre_cpu_seconds": tc,
                               "speedup_cpu": m["cpu_seconds"] / tc if tc else float("nan")})
                print(f"  X={x:5d}: Mitsuba {m['seconds']:.3f} s at RMSE {m['rmse']:.5g}; "
                      f"Lustre {t:.3f} s ({how}); speedup {m['seconds'] / t:.2f}x "
                      f"(CPU time: {m['cpu_seconds']:.2f} s vs {tc:.2f} s, {ratios[-1]['speedup_cpu']:.2f}x)")

    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=FIELDS, extrasaction="ignore")
        w.writeheader()
        w.writerows(rows)
    print(f"\nCSV: {path}")
    if ratios:
        rpath = os.path.splitext(path)[0] + "_ratios.csv"
        with open(rpath, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(ratios[0]))
            w.writeheader()
            w.writerows(ratios)
        print(f"ratios CSV: {rpath}")


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Edit-to-first-pass latency of `lustre watch` on scenes/fig6_weave.lua (512², as shipped).

    python3 benches/watch/latency.py [--lustre target/release/lustre] [--repeats 5]

Copies the scene to a temporary folder, starts `lustre watch` on it, and for each kind of edit
(camera, frame map, microsurface changed to one already tabulated in this session) writes the
file and measures the wall time from the write to the `preview` line (the first pass) and to
`pass 1` (the first full-resolution pass). Prints the median of --repeats.
"""
import argparse, os, re, shutil, statistics, subprocess, sys, tempfile, threading, time, queue

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))

def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--lustre", default=os.path.join(ROOT, "target", "release", "lustre"))
    ap.add_argument("--repeats", type=int, default=5)
    a = ap.parse_args()
    tmp = tempfile.mkdtemp()
    scene = os.path.join(tmp, "fig6.lua")
    src = open(os.path.join(ROOT, "scenes", "fig6_weave.lua")).read()
    open(scene, "w").write(src)
    env = dict(os.environ, LUSTRE_CACHE=os.path.join(tmp, "cache"))
    p = subprocess.Popen([a.lustre, "watch", scene, "-o", os.path.join(tmp, "out.png")],
                         stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True, env=env, cwd=ROOT)
    q = queue.Queue()
    threading.Thread(target=lambda: [q.put((time.perf_counter(), l.rstrip())) for l in p.stdout], daemon=True).start()

    def wait(pattern, timeout=60):
        end = time.perf_counter() + timeout
        while True:
            t, l = q.get(timeout=max(0.01, end - time.perf_counter()))
            if os.environ.get("DEBUG"): print(l, file=sys.stderr)
            if pattern in l:
                return t, l

    wait("done:", 900)
    edits = {
        "camera": ("origin = {0, 1.6, 4.2}", ["origin = {0, 1.7, 4.2}", "origin = {0, 1.6, 4.2}"]),
        "frame map": ('pattern = "twill", tiles = 24', ['pattern = "twill", tiles = 25', 'pattern = "twill", tiles = 24']),
        # Two variants alternate: the whole material is still held from two reloads ago.
        "microsurface (cached)": ("correlation = {25, 2.5}", ["correlation = {25, 3.0}", "correlation = {25, 2.5}"]),
        # Three variants cycle: the material is rebuilt and its table comes from the table cache.
        "microsurface (table cache)": ("correlation = {25, 2.5}", ["correlation = {25, 3.0}", "correlation = {25, 3.5}", "correlation = {25, 2.5}"]),
    }
    # Tabulate every microsurface variant once (then edits hit the caches).
    for alt in edits["microsurface (table cache)"][1]:
        text = open(scene).read()
        for o in ["correlation = {25, 2.5}", "correlation = {25, 3.0}", "correlation = {25, 3.5}"]:
            if o in text:
                text = text.replace(o, alt)
                break
        open(scene, "w").write(text)
        wait("done:", 900)
    cur = open(scene).read()
    print(f"fig6_weave.lua at 512², lustre watch, median of {a.repeats}")
    print("| edit | to preview (ms) | to first full pass (ms) | reload line | rebuilt (first repeat) |")
    print("| --- | ---: | ---: | --- | --- |")
    for name, (orig, alts) in edits.items():
        pre, full, line, rebuilt = [], [], "", ""
        for r in range(a.repeats):
            alt = alts[r % len(alts)]
            base = cur
            for o in [orig] + alts:
                if o in base:
                    new = base.replace(o, alt)
                    break
            wait_clear = time.perf_counter()
            while not q.empty():
                q.get()
            t0 = time.perf_counter()
            open(scene, "w").write(new)
            cur = new
            _, line = wait("loaded")
            _, r_line = wait("rebuilt:")
            if r == 0:
                rebuilt = r_line  # the first edit to a new value: what a real edit rebuilds
            t1, _ = wait("preview")
            t2, _ = wait("pass 1:")
            wait("done:", 900)
            pre.append((t1 - t0) * 1e3)
            full.append((t2 - t0) * 1e3)
        print(f"| {name} | {statistics.median(pre):.0f} | {statistics.median(full):.0f} | `{line[:120]}` | `{rebuilt[:100]}` |")
    p.kill()
    shutil.rmtree(tmp, ignore_errors=True)

if __name__ == "__main__":
    main()

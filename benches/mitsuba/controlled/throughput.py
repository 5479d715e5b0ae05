import os
#!/usr/bin/env python3
"""Samples/s at a fixed spp: in-process render time (Mitsuba: render_mitsuba.py's render phase incl.
dr.eval/sync; Lustre: --stats seconds.render) and whole-process wall time, best of 3, per thread count.
Waits for a quiet machine before each (tool, scene, threads) group like driver.py."""
import json, os, re, subprocess, sys, time
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
D = os.environ.get("EE_DIR", "/tmp/ee"); os.makedirs(D, exist_ok=True)
ROOT = os.path.abspath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..")); BIN = os.environ.get("LUSTRE_BIN", os.path.join(ROOT, "target", "release", "lustre")); SPP = int(sys.argv[1]) if len(sys.argv) > 1 else 64
ENV = dict(os.environ, DRJIT_LIBLLVM_PATH="/usr/lib/x86_64-linux-gnu/libLLVM-19.so")
HZ = os.sysconf("SC_CLK_TCK")
def stat():
    f = [int(x) for x in open("/proc/stat").readline().split()[1:]]
    return f[0] + f[1] + f[2] + f[5] + f[6]
def wait_quiet():
    t0 = time.time()
    while time.time() - t0 < 900:
        a = stat(); time.sleep(3); b = stat()
        if os.getloadavg()[0] < 1.0 and (b - a) / (3 * HZ * 2) < 0.03:
            return
res = []
for scene in ("spheres", "metal"):
    for threads in (2, 1):
        for tool in ("mitsuba-independent", "lustre"):
            for attempt in range(3):
                wait_quiet()
                best = None; s0 = stat(); r0 = os.times(); t_all = time.perf_counter()
                for rep in range(3):
                    pre = ["taskset", "-c", "1"] if threads == 1 else []
                    if tool == "lustre":
                        cmd = pre + [BIN, "render", f"scenes/{scene}.lua", "--spp", str(SPP), "-o", os.path.join(D, "tp.exr"),
                               "--quiet", "--seed", str(rep + 1), "--threads", str(threads), "--stats", os.path.join(D, "tp.json")]
                    else:
                        # Dr.Jit hangs when its pool would have 1 thread (--threads 1, or 1 CPU in the affinity
                        # mask); on one core it runs 2 threads time-sliced instead.
                        cmd = pre + [sys.executable, "benches/mitsuba/render_mitsuba.py", scene, "--spp", str(SPP),
                               "--seed", str(rep + 1), "--threads", "2", "-o", os.path.join(D, "tp.exr")]
                    t0 = time.perf_counter()
                    p = subprocess.run(cmd, cwd=ROOT, env=ENV, capture_output=True, text=True, check=True, timeout=300)
                    wall = time.perf_counter() - t0
                    if tool == "lustre":
                        render = json.load(open(os.path.join(D, "tp.json")))["seconds"]["render"]
                    else:
                        render = float(re.search(r"render=([0-9.]+)", p.stdout).group(1))
                    if best is None or render < best[0]:
                        best = (render, wall)
                r1 = os.times(); el = time.perf_counter() - t_all
                own = (r1.children_user - r0.children_user) + (r1.children_system - r0.children_system)
                ext = max(0.0, (stat() - s0) / HZ - own) / (el * 2)
                if ext <= 0.05:
                    break
            n = 512 * 384 * SPP
            row = dict(scene=scene, tool=tool, threads=threads, spp=SPP, render_s=round(best[0], 3),
                       wall_s=round(best[1], 3), msamples_per_s=round(n / best[0] / 1e6, 3), ext_frac=round(ext, 3))
            print(json.dumps(row), flush=True); res.append(row)
json.dump(res, open(os.path.join(D, f"throughput_{SPP}.json"), "w"), indent=1)

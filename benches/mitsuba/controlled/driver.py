import os
#!/usr/bin/env python3
"""Per-row driver around benches/mitsuba/equal_error.py: waits for a quiet machine before each row
(1-min load < 1.0 and < 3% system-wide CPU busy over 3 s), runs one (tool, sampler, spp) row with
--repeats 3, and measures CPU used by others during the row (system-wide /proc/stat busy + steal
minus this row's own children CPU). Rows with external CPU > 5% of the machine are re-run (up to 3x)."""
import csv, json, os, resource, subprocess, sys, time
ROOT = os.path.abspath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..")); EE = f"{ROOT}/benches/mitsuba/equal_error.py"; BIN = os.environ.get("LUSTRE_BIN", os.path.join(ROOT, "target", "release", "lustre"))
D = os.environ.get("EE_DIR", "/tmp/ee"); HZ = os.sysconf("SC_CLK_TCK"); NCPU = os.cpu_count()
ENV = dict(os.environ, DRJIT_LIBLLVM_PATH="/usr/lib/x86_64-linux-gnu/libLLVM-19.so", LUSTRE_BIN=BIN)
open(f"{D}/empty.csv", "w").close()

def stat():
    f = [int(x) for x in open("/proc/stat").readline().split()[1:]]
    # user nice system idle iowait irq softirq steal
    return f[0] + f[1] + f[2] + f[5] + f[6], f[3] + f[4], f[7]

def wait_quiet(limit=900):
    t0 = time.time()
    while True:
        a = stat(); time.sleep(3); b = stat()
        busy = (b[0] - a[0]) / (3 * HZ * NCPU)
        la = os.getloadavg()[0]
        if (la < 1.0 and busy < 0.03) or time.time() - t0 > limit:
            return la, busy, time.time() - t0

def run_row(scene, tool, sampler, spp):
    tag = f"{scene}_{tool}_{sampler}_{spp}"
    out = f"{D}/{tag}.csv"
    cmd = [sys.executable, EE, scene, "--repeats", "3", "--csv", out, "--reuse-csv", f"{D}/empty.csv"]
    if tool == "mitsuba":
        cmd += ["--skip-lustre", "--sampler", sampler, "--mitsuba-spp", str(spp), "--lustre-spp", "1"]
    else:
        cmd += ["--skip-mitsuba", "--lustre", BIN, "--lustre-spp", str(spp), "--mitsuba-spp", "1"]
    best = None
    for attempt in range(4):
        la, busy, waited = wait_quiet()
        s0 = stat(); r0 = resource.getrusage(resource.RUSAGE_CHILDREN); t0 = time.perf_counter()
        p = subprocess.run(cmd, cwd=ROOT, env=ENV, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        wall = time.perf_counter() - t0; s1 = stat(); r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
        own = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
        sysbusy = (s1[0] - s0[0]) / HZ; steal = (s1[2] - s0[2]) / HZ
        ext = max(0.0, sysbusy - own) + steal
        ext_frac = ext / (wall * NCPU)
        rows = list(csv.DictReader(open(out))) if os.path.exists(out) else []
        rows = [r for r in rows if (r["tool"] == "lustre") == (tool == "lustre")]
        if p.returncode != 0 or not rows:
            print(p.stdout); sys.exit(f"{tag} failed")
        r = rows[0]
        if tool == "mitsuba":
            r["tool"] = f"mitsuba-{sampler}"
        info = dict(tag=tag, attempt=attempt, wait_s=round(waited, 1), load_start=round(la, 2),
                    busy_start=round(busy, 3), wall=round(wall, 2), own_cpu=round(own, 2),
                    ext_cpu=round(ext, 2), ext_frac=round(ext_frac, 3), steal=steal,
                    seconds=r["seconds"], seconds_all=r["seconds_all"], rmse=r["rmse"],
                    load1_before=r["load1_before"], load1_after=r["load1_after"])
        for line in p.stdout.splitlines():
            if "stderr" in line or "warning" in line.lower():
                info.setdefault("notes", []).append(line.strip())
        info["row"] = dict(r)
        print(json.dumps(info), flush=True)
        with open(f"{D}/log.jsonl", "a") as f:
            f.write(json.dumps(info) + "\n")
        r["_ext_frac"] = ext_frac
        if best is None or ext_frac < best["_ext_frac"]:
            best = r
        if ext_frac <= 0.05 and float(r["load1_before"]) <= 1.0:
            break
    return best

def main():
    scene = sys.argv[1]
    plan = [tuple(x.split(":")) for x in sys.argv[2:]]   # tool:sampler:spp
    merged = f"{D}/{scene}_rows.csv"
    have = list(csv.DictReader(open(merged))) if os.path.exists(merged) else []
    for tool, sampler, spp in plan:
        r = run_row(scene, tool, sampler, int(spp))
        have = [h for h in have if not (h["tool"] == r["tool"] and int(h["spp"]) == int(spp))] + [r]
        fields = [k for k in r if not k.startswith("_")]
        with open(merged, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=fields, extrasaction="ignore"); w.writeheader(); w.writerows(have)

main()

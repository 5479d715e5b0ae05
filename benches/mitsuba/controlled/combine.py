import os
#!/usr/bin/env python3
"""Per (tool, spp): among all attempts in log.jsonl with ext_frac <= 0.05 and load1_before <= 1.0, keep
the fastest (best of all repeats); write benches/mitsuba/out/NAME_rows_best.csv for equal_error.py."""
import csv, json, sys, os
scene = sys.argv[1]
D = os.environ.get("EE_DIR", "/tmp/ee"); OUT = os.path.join(os.path.abspath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..")), "benches", "mitsuba", "out")
FIELDS = ["tool", "spp", "seconds", "seconds_first", "seconds_all", "cpu_seconds", "load1_before",
          "load1_after", "rmse", "relmse", "mean_ratio_r", "mean_ratio_g", "mean_ratio_b", "nonfinite"]
old = {}
if os.path.exists(f"{D}/{scene}_rows_pass1.csv"):
    for r in csv.DictReader(open(f"{D}/{scene}_rows_pass1.csv")):
        old[(r["tool"], int(r["spp"]), r["seconds"])] = r
cand = {}
for line in open(f"{D}/log.jsonl"):
    d = json.loads(line)
    if not d["tag"].startswith(scene + "_"):
        continue
    r = d.get("row")
    _, tool, sampler, spp = d["tag"].rsplit("_", 3) if d["tag"].count("_") >= 3 else (None,) * 4
    tname = "lustre" if tool == "lustre" else f"mitsuba-{sampler}"
    if r is None:
        r = old.get((tname, int(spp), d["seconds"]))
        if r is None:
            continue
    clean = d["ext_frac"] <= 0.05 and float(r["load1_before"]) <= 1.0
    cand.setdefault((tname, int(spp)), []).append((not clean, float(r["seconds"]), d["ext_frac"], r))
rows, report = [], []
for key in sorted(cand, key=lambda k: (k[0], k[1])):
    c = sorted(cand[key], key=lambda x: (x[0], x[1]))
    dirty, sec, ext, r = c[0]
    n_clean = sum(1 for x in c if not x[0])
    rows.append({k: r.get(k, "") for k in FIELDS})
    report.append(f"{key[0]:22s} {key[1]:4d}  best {sec:7.3f} s  cpu {float(r['cpu_seconds']):6.2f}  "
                  f"clean attempts {n_clean}/{len(c)}  all clean bests "
                  + " ".join(f"{x[1]:.3f}" for x in c if not x[0]) + ("  DIRTY" if dirty else ""))
path = f"{OUT}/{scene}_rows_best.csv"
with open(path, "w", newline="") as f:
    w = csv.DictWriter(f, fieldnames=FIELDS); w.writeheader(); w.writerows(rows)
print("\n".join(report)); print(path)

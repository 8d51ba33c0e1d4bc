#!/usr/bin/env python3
"""Fits the cost model of `thirdeye run --dry-run` (experiments/cost_model.cc)
to the job records and run metadata of committed runs, and prints the
constants as C++ for that file.

    python3 scripts/fit-cost-model.py results/quick results/middlebury \
        --bench results/bench/cost-800x600

Per matcher, the match time of a job (one thread) is fitted as
MP^e * (per_mp + per_mp_level * levels): for each exponent e on a grid, least
squares of time / MP^e against the disparity levels (max - min + 1, slope
clamped to >= 0), keeping the e with the smallest squared relative error. The
match time is the record's match_seconds, less what the job spent off the CPU
(wall_seconds - cpu_seconds), so records of a loaded machine count by CPU.
The rest of a job's recorded wall time is fitted as
fixed + per_mp_eval * MP * evaluations (primary prediction error plus
variants). What the records do not see, the worker process start, comes from
the run without renders (wall x slots - sum of record walls, per job). The
renderer's constants come from two timed renders (experiments/cost_model.cc
says which). --bench runs join only the per-matcher fit: they give the
resolution exponent (the other runs are all 0.1-0.17 MP). Only the standard
library: runs where numpy is absent.
"""
import glob
import json
import os
import sys


def records(run_dir):
    for path in sorted(glob.glob(os.path.join(run_dir, "jobs", "*", "*", "*.json"))):
        with open(path) as f:
            r = json.load(f)
        if r.get("status") == "ok":
            yield r


def run_meta(run_dir):
    metas = []
    for path in sorted(glob.glob(os.path.join(run_dir, "runs", "*.json"))):
        with open(path) as f:
            metas.append(json.load(f))
    if len(metas) != 1:
        sys.exit(f"{run_dir}/runs: expected the metadata of exactly one run, found {len(metas)}")
    return metas[0]


def line_fit(xs, ys):
    """Least squares y = a + b x; b clamped to >= 0."""
    n = len(xs)
    mx, my = sum(xs) / n, sum(ys) / n
    sxx = sum((x - mx) ** 2 for x in xs)
    b = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx if sxx > 0 else 0.0
    if b < 0:
        b = 0.0
    return my - b * mx, b


def match_cpu(r):
    return max(1e-4, r["match_seconds"] - max(0.0, r["wall_seconds"] - r["cpu_seconds"]))


def fit_matcher(mine):
    """(per_mp, per_mp_level, exponent) for [(mp, levels, seconds)]."""
    best = None
    for step in range(51):
        e = 1.0 + 0.02 * step
        a, b = line_fit([j[1] for j in mine], [j[2] / j[0] ** e for j in mine])
        if a < 0:  # keep both terms non-negative: all of it per level
            a, b = 0.0, sum(j[2] / j[0] ** e for j in mine) / sum(j[1] for j in mine)
        err = sum(((j[0] ** e * (a + b * j[1])) / j[2] - 1) ** 2 for j in mine)
        if best is None or err < best[0]:
            best = (err, a, b, e)
    return best[1:]


def main(run_dirs, bench_dirs):
    jobs = []  # (run, record, mp, levels, evaluations)
    runs = {}
    for d in run_dirs + bench_dirs:
        with open(os.path.join(d, "plan.json")) as f:
            plan = json.load(f)
        evaluations = 1 + len(plan["evaluation"]["variants"])
        runs[d] = {"meta": run_meta(d), "plan": plan, "jobs": []}
        for r in records(d):
            w, h = r["size"]
            lo, hi = r["disparity_range"]
            job = (d, r, w * h / 1e6, hi - lo + 1, evaluations)
            jobs.append(job)
            runs[d]["jobs"].append(job)

    print("// Fitted by scripts/fit-cost-model.py " + " ".join(sys.argv[1:]))
    matchers = list(dict.fromkeys(j[1]["matcher"] for j in jobs))  # as first seen (sorted paths)
    for m in matchers:
        a, b, e = fit_matcher([(j[2], j[3], match_cpu(j[1])) for j in jobs if j[1]["matcher"] == m])
        print(f'    {{"{m}", {{{a:.4g}, {b:.4g}, {e:.2f}}}}},')
    jobs = [j for j in jobs if j[0] in run_dirs]

    fixed, per_mp_eval = line_fit([j[2] * j[4] for j in jobs],
                                  [j[1]["wall_seconds"] - j[1]["match_seconds"] for j in jobs])
    print(f"job_fixed_s = {fixed:.4g}, eval_s_per_mp = {per_mp_eval:.4g}")

    no_render = [d for d in run_dirs if runs[d]["meta"]["frames_rendered"] == 0]
    if not no_render:
        sys.exit("need one run without renders (worker start)")

    def unexplained(d):
        meta = runs[d]["meta"]
        return meta["seconds"] * meta["concurrent_jobs"] - sum(j[1]["wall_seconds"] for j in runs[d]["jobs"])

    d = no_render[0]
    start = unexplained(d) / len(runs[d]["jobs"])
    print(f"worker_start_s = {start:.4g}   # from {d}")


if __name__ == "__main__":
    args = sys.argv[1:]
    bench = [args[i + 1] for i, a in enumerate(args) if a == "--bench" and i + 1 < len(args)]
    runs = [a for i, a in enumerate(args) if a != "--bench" and (i == 0 or args[i - 1] != "--bench")]
    if len(runs) < 2:
        sys.exit(__doc__)
    main(runs, bench)

#!/usr/bin/env python3
"""Fits the cost model of `thirdeye run --dry-run` (experiments/cost_model.cc)
to the job records and run metadata of committed runs, and prints the
constants as C++ for that file.

    python3 scripts/fit-cost-model.py results/quick results/middlebury

Per matcher, the match time of a job (its record's match_seconds, one thread)
is fitted as MP * (per_mp + per_mp_level * levels) by least squares on
match_seconds / MP against the disparity levels (max - min + 1); a negative
slope is clamped to zero. The rest of a job's recorded wall time is fitted as
fixed + per_mp_eval * MP * evaluations (primary prediction error plus
variants). What the records do not see, the worker process start, comes from
the run without renders (wall x slots - sum of record walls, per job), and the
renderer's cost from the run with renders (the remainder, per megapixel,
sample and view). Only the standard library: runs where numpy is absent.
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


def main(run_dirs):
    jobs = []  # (run, record, mp, levels, evaluations)
    runs = {}
    for d in run_dirs:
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

    print("// Fitted by scripts/fit-cost-model.py " + " ".join(run_dirs))
    matchers = list(dict.fromkeys(j[1]["matcher"] for j in jobs))  # as first seen (sorted paths)
    for m in matchers:
        mine = [j for j in jobs if j[1]["matcher"] == m]
        a, b = line_fit([j[3] for j in mine], [j[1]["match_seconds"] / j[2] for j in mine])
        if a < 0:  # keep both terms non-negative: all of it per level
            a, b = 0.0, sum(j[1]["match_seconds"] for j in mine) / sum(j[2] * j[3] for j in mine)
        print(f'    {{"{m}", {{{a:.4g}, {b:.4g}}}}},')

    fixed, per_mp_eval = line_fit([j[2] * j[4] for j in jobs],
                                  [j[1]["wall_seconds"] - j[1]["match_seconds"] for j in jobs])
    print(f"job_fixed_s = {fixed:.4g}, eval_s_per_mp = {per_mp_eval:.4g}")

    no_render = [d for d in run_dirs if runs[d]["meta"]["frames_rendered"] == 0]
    rendered = [d for d in run_dirs if runs[d]["meta"]["frames_rendered"] > 0]
    if not no_render or not rendered:
        sys.exit("need one run without renders (worker start) and one with (render cost)")

    def unexplained(d):
        meta = runs[d]["meta"]
        return meta["seconds"] * meta["concurrent_jobs"] - sum(j[1]["wall_seconds"] for j in runs[d]["jobs"])

    d = no_render[0]
    start = unexplained(d) / len(runs[d]["jobs"])
    print(f"worker_start_s = {start:.4g}   # from {d}")
    d = rendered[0]
    samples = 0.0
    for c in runs[d]["plan"]["cases"]:
        frames = len(c["frames"])
        mps = {(j[1]["size"][0] * j[1]["size"][1] / 1e6) for j in runs[d]["jobs"] if j[1]["case"] == c["name"]}
        spp = render_spp(d, c)
        samples += frames * max(mps) * spp * 3
    render = (unexplained(d) - start * len(runs[d]["jobs"])) / samples
    print(f"render_s_per_mp_sample = {render:.4g}   # from {d}")


def render_spp(run_dir, case):
    """samples_per_pixel of a rendered case: its overrides, else its render config."""
    for o in case.get("overrides", []):
        if o.startswith("quality.samples_per_pixel="):
            return float(o.split("=", 1)[1])
    path = case["render_config"]
    if not os.path.exists(path):  # recorded on another machine: the config of this checkout
        path = os.path.join("configs", "render", os.path.basename(path))
    with open(path) as f:
        for line in f:
            if line.strip().startswith("samples_per_pixel:"):
                return float(line.split(":", 1)[1].split("#")[0])
    sys.exit(f"{path}: no quality.samples_per_pixel")


if __name__ == "__main__":
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    main(sys.argv[1:])

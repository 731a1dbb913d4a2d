"""Benchmark: ``aeroservo demo`` and ``aeroservo run`` on the example cases, stage by stage,
for a baseline revision (checked out into a temporary git worktree) and for this working
tree, in the same run.

Each tree runs the demo cold (an empty ``AEROSERVO_CACHE_DIR``) and then warm (the same
cache directory again), in separate processes, the two trees interleaved so that the load of
a shared machine falls on both alike. Before that, each tree runs the demo once with a
throw-away cache (``--no-prime`` skips it), so that numba's compiled kernels are in the
tree's own on-disk cache and neither cold run pays for compiling them. The warm results of
the two trees are compared: the printed summary must be identical and every number of
``results.nc`` equal to 1e-9 relative.

    python benchmarks/demo.py [--baseline REV] [--mesh new|baseline] [--model uav]
                              [--no-cases] [--json]

The built-in UAV's mesh changed on purpose after the default baseline (#16: 12 / 7 / 8 to
36 / 21 / 24 chordwise boxes, 3.2 times the boxes). With ``--mesh new`` (the default) the
baseline's worktree gets the new tree's ``CHORD_BOXES`` before it runs, so that both pipelines
compute the same aircraft; the patch is named in the JSON (``baseline.patched``). The results
of two revisions are then still compared, but other deliberate changes since the baseline
(e.g. the p-k root ownership of #16) make them differ; ``--baseline HEAD --mesh baseline``
checks a change for identical results.

JSON: ``{"baseline": {"rev", "warm_s", "cold_s", "stages": {"cold": {...}, "warm": {...}},
"cases_s": {...}}, "new": {...}, "ratio_warm", "ratio_cold", "saved_warm_s", "saved_cold_s",
"cold_criterion_met", "results": {"summary_identical", "max_relative_difference",
"worst_variable", "variables", "not_comparable", "only_baseline", "only_new"}}``;
``cold_criterion_met``: the cold demo faster by at least the time saved warm (#19), i.e.
``saved_cold_s >= saved_warm_s``. The default baseline is the last revision before the
caches and the rest of this work on the demo's speed (``--baseline HEAD~1`` compares with the
previous commit).
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

#: the pipeline before the RFA, flutter, p-k and figure caches
DEFAULT_BASELINE = "3f6478d"
_STAGE = re.compile(r"^\s{2}(?P<label>[^:]+): (?P<s>[0-9.]+) s$")
ROOT = Path(__file__).resolve().parent.parent


def _git(*args: str) -> str:
    return subprocess.run(["git", "-C", str(ROOT), *args], check=True, capture_output=True,
                          text=True).stdout.strip()


def _run(tree: Path, args: list[str], cache: Path, cwd: Path) -> tuple[float, str]:
    env = dict(os.environ, PYTHONPATH=str(tree / "src"), AEROSERVO_CACHE_DIR=str(cache),
               COLUMNS="200")
    t0 = time.perf_counter()
    p = subprocess.run([sys.executable, "-m", "aeroservo.cli", *args], cwd=cwd, env=env,
                       capture_output=True, text=True)
    seconds = time.perf_counter() - t0
    if p.returncode != 0:
        raise SystemExit(f"{tree}: aeroservo {' '.join(args)} failed (exit {p.returncode}):\n"
                         f"{p.stdout[-2000:]}{p.stderr[-2000:]}")
    return seconds, p.stdout


def _stages(stdout: str) -> dict[str, float]:
    out = {}
    for line in stdout.splitlines():
        m = _STAGE.match(line)
        if m:
            out[m["label"].strip()] = float(m["s"])
    return out


def _summary(stdout: str) -> list[str]:
    """The summary lines after the ``total ...; report: PATH`` line (which names each run's
    own output folder and may wrap)."""
    lines = stdout.splitlines()
    i = next((j for j, s in enumerate(lines) if s.startswith("total ")), len(lines))
    return [s for s in lines[i + 1:] if "results.nc" not in s and "report.html" not in s]


def _compare(a: Path, b: Path) -> dict:
    """Largest relative difference over every numeric variable of the same shape that the two
    results files have in common; the variables of only one of them are counted (e.g.
    outputs added since the baseline) and their first names listed, and common ones that
    cannot be compared so (labels that differ, other shapes) are named."""
    import numpy as np
    import xarray as xr

    worst, worst_name, names, not_comparable = 0.0, None, [], []
    with xr.open_dataset(a) as da, xr.open_dataset(b) as db:
        only_a = sorted(set(da.data_vars) - set(db.data_vars))
        only_b = sorted(set(db.data_vars) - set(da.data_vars))
        extra = {"only_baseline": len(only_a), "only_new": len(only_b),
                 "only_new_first": only_b[:5], "only_baseline_first": only_a[:5]}
        for name in sorted(set(da.data_vars) & set(db.data_vars)):
            x, y = da[name].values, db[name].values
            if x.dtype.kind not in "fciub" or x.shape != y.shape:
                if x.shape != y.shape or not np.array_equal(x, y):
                    not_comparable.append(name)  # labels that differ, or other shapes
                continue
            x, y = x.astype(complex), y.astype(complex)
            both_nan = np.isnan(x) & np.isnan(y)
            scale = np.maximum(np.abs(x), np.abs(y))
            scale = np.where(scale > 0, scale, 1.0)
            d = np.where(both_nan, 0.0, np.abs(x - y) / scale)
            if d.size:
                here = float(np.nanmax(np.where(np.isnan(d), np.inf, d)))
                if here > worst:
                    worst, worst_name = here, name
            names.append(name)
    return {"max_relative_difference": worst, "worst_variable": worst_name,
            "variables": len(names), "not_comparable": not_comparable, **extra}


_CHORD_BOXES = re.compile(r"^CHORD_BOXES = \{.*\}$", re.M)
_MESH_FILE = Path("src/aeroservo/models/uav_aero.py")


def _same_mesh(base_tree: Path, new_tree: Path) -> str | None:
    """Give the baseline's worktree the new tree's built-in UAV mesh; returns the line
    written, or None if the two already agree."""
    new_line = _CHORD_BOXES.search((new_tree / _MESH_FILE).read_text(encoding="utf-8"))
    path = base_tree / _MESH_FILE
    text = path.read_text(encoding="utf-8")
    old_line = _CHORD_BOXES.search(text)
    if new_line is None or old_line is None:
        raise SystemExit(f"--mesh new: no 'CHORD_BOXES = {{...}}' line in {_MESH_FILE} of "
                         f"{'the new tree' if new_line is None else 'the baseline'}")
    if old_line[0] == new_line[0]:
        return None
    path.write_text(text.replace(old_line[0], new_line[0]), encoding="utf-8")
    return new_line[0]


def _cases(tree: Path, cache: Path, work: Path, tag: str) -> dict[str, float]:
    out = {}
    for case in sorted((ROOT / "examples").glob("*.toml")):
        text = case.read_text(encoding="utf-8")
        if "[flight]" not in text or re.search(r"^\[map\]", text, re.M):
            continue  # a model file or a map (``aeroservo lco map``), not a case
        dest = work / f"run-{tag}-{case.stem}"
        try:
            seconds, _ = _run(tree, ["run", str(case), "--out", str(dest)], cache, work)
        except SystemExit as exc:  # a case the baseline does not understand
            out[case.name] = None
            print(str(exc).splitlines()[0], file=sys.stderr)
            continue
        out[case.name] = round(seconds, 2)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--baseline", default=DEFAULT_BASELINE, help="git revision of the baseline")
    ap.add_argument("--new", default=None,
                    help="git revision of the new pipeline (default: this working tree)")
    ap.add_argument("--mesh", choices=("new", "baseline"), default="new",
                    help="the built-in UAV mesh of the baseline: the new tree's (default) or "
                         "its own")
    ap.add_argument("--model", default="uav")
    ap.add_argument("--no-prime", action="store_true", help="skip the numba warm-up runs")
    ap.add_argument("--no-cases", action="store_true", help="skip aeroservo run on examples/")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()

    rev = _git("rev-parse", "--short", args.baseline)
    work = Path(tempfile.mkdtemp(prefix="aeroservo-bench-"))
    base_tree = work / "baseline"
    _git("worktree", "add", "--detach", str(base_tree), rev)
    trees = {"baseline": base_tree, "new": ROOT}
    res: dict = {name: {"stages": {}} for name in trees}
    res["baseline"]["rev"] = rev
    if args.new is not None:
        trees["new"] = work / "new"
        res["new"]["rev"] = _git("rev-parse", "--short", args.new)
        _git("worktree", "add", "--detach", str(trees["new"]), res["new"]["rev"])
    else:
        res["new"]["rev"] = _git("rev-parse", "--short", "HEAD") + (
            "+changes" if _git("status", "--porcelain", "--untracked-files=no") else "")
    try:
        if args.mesh == "new":
            patched = _same_mesh(base_tree, trees["new"])
            if patched is not None:
                res["baseline"]["patched"] = f"{_MESH_FILE}: {patched}"
        if not args.no_prime:
            for name, tree in trees.items():
                _run(tree, ["demo", "--model", args.model, "--out", str(work / f"prime-{name}")],
                     work / f"prime-cache-{name}", work)
        outputs = {}
        for phase in ("cold", "warm"):
            for name, tree in trees.items():
                out = work / f"demo-{name}-{phase}"
                seconds, stdout = _run(tree, ["demo", "--model", args.model, "--out", str(out)],
                                       work / f"cache-{name}", work)
                res[name][f"{phase}_s"] = round(seconds, 2)
                res[name]["stages"][phase] = _stages(stdout)
                outputs[(name, phase)] = (out, stdout)
        if not args.no_cases:
            for name, tree in trees.items():
                res[name]["cases_s"] = _cases(tree, work / f"cache-{name}", work, name)
        (a, sa), (b, sb) = outputs[("baseline", "warm")], outputs[("new", "warm")]
        cmp = _compare(a / "results.nc", b / "results.nc")
        cmp["summary_identical"] = _summary(sa) == _summary(sb)
        if not cmp["summary_identical"]:
            cmp["summary"] = {"baseline": _summary(sa), "new": _summary(sb)}
        res["results"] = cmp
    finally:
        for tree in trees.values():
            if tree != ROOT:
                subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force",
                                str(tree)], capture_output=True)
        shutil.rmtree(work, ignore_errors=True)
    for phase in ("warm", "cold"):
        b, n = res["baseline"][f"{phase}_s"], res["new"][f"{phase}_s"]
        res[f"ratio_{phase}"] = round(b / n, 2)
        res[f"saved_{phase}_s"] = round(b - n, 2)
    res["cold_criterion_met"] = res["saved_cold_s"] >= res["saved_warm_s"]
    if args.json:
        print(json.dumps(res, indent=1))
        return
    for phase in ("cold", "warm"):
        print(f"{phase} demo: baseline {res['baseline'][f'{phase}_s']:.1f} s, new "
              f"{res['new'][f'{phase}_s']:.1f} s, ratio {res[f'ratio_{phase}']:.2f}")
        for label, s in res["new"]["stages"][phase].items():
            sb = res["baseline"]["stages"][phase].get(label)
            print(f"  {label:42s} {sb if sb is not None else float('nan'):7.1f} {s:7.1f}")
    print(f"cold demo faster by at least the time saved warm: {res['cold_criterion_met']} "
          f"(saved cold {res['saved_cold_s']:.1f} s, warm {res['saved_warm_s']:.1f} s)")
    if "patched" in res["baseline"]:
        print(f"baseline patched: {res['baseline']['patched']}")
    print(f"results: summary identical {res['results']['summary_identical']}, max relative "
          f"difference {res['results']['max_relative_difference']}")
    if not args.no_cases:
        for case, s in res["new"]["cases_s"].items():
            print(f"run {case}: baseline {res['baseline']['cases_s'].get(case)} s, new {s} s")


if __name__ == "__main__":
    main()

"""Experiments from Python: `run` (the CLI's `neuromod run`), `report` (tables as data, figures)
and `load_agent` (a trained curriculum agent that acts for a chosen task).
"""

from __future__ import annotations

import json
import os
import re
import sys
import tempfile
from typing import Any, Iterable

import numpy as np

from . import _neuromod
from .spaces import from_description

__all__ = ["run", "report", "load_agent", "Agent", "experiment_names", "method_names"]


def experiment_names() -> list[str]:
    """Built-in experiment names (ct8, mg10, ...)."""
    return list(_neuromod._experiment_names())


def method_names() -> list[str]:
    """Registered curriculum methods (ppo, ewc-mh, mask-blc, ...)."""
    return list(_neuromod._method_names())


def _override_args(overrides: dict | None) -> list[str]:
    args = []
    for key, value in (overrides or {}).items():
        if not isinstance(key, str) or not key:
            raise ValueError(f"overrides: keys must be dotted config keys, got {key!r}")
        if isinstance(value, np.generic):
            value = value.item()
        # JSON is YAML flow syntax: strings stay strings, lists/mappings keep their structure.
        args += ["--set", f"{key}={json.dumps(value)}"]
    return args


def _count(value, name: str, lo: int = 1) -> str:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or int(value) < lo:
        raise ValueError(f"{name} must be an integer >= {lo}, got {value!r}")
    return str(int(value))


def _print_progress(line: dict) -> None:
    """quiet=False's progress: one plain line per update on Python's sys.stderr."""
    sys.stderr.write(f"{line['label']}: {100 * line['fraction']:.1f}% {line['status']} "
                     f"(elapsed {line['elapsed']:.0f} s, ETA {line['eta']:.0f} s)\n")
    sys.stderr.flush()


def _run_statuses(out: str) -> list[dict]:
    """Every method/seed run under `out`: completed (summary.json) or the status.json it left."""
    runs = []
    if not os.path.isdir(out):
        return runs
    for method in sorted(os.listdir(out)):
        mdir = os.path.join(out, method)
        if not os.path.isdir(mdir) or method == "plots":
            continue
        for seed_dir in sorted(os.listdir(mdir)):
            m = re.fullmatch(r"seed(\d+)", seed_dir)
            if not m:
                continue
            d = os.path.join(mdir, seed_dir)
            entry = {"method": method, "seed": int(m.group(1)), "dir": d}
            status_file = os.path.join(d, "status.json")
            if os.path.exists(status_file):
                with open(status_file, encoding="utf-8") as f:
                    entry.update(json.load(f))
            elif os.path.exists(os.path.join(d, "summary.json")):
                entry["status"] = "completed"
            else:
                entry["status"] = "unknown"
            runs.append(entry)
    return runs


def run(experiment: str, methods: Iterable[str] | None = None, seeds: int | None = None,
        seed: int | None = None, out: str | os.PathLike | None = None,
        overrides: dict | None = None, threads: int | None = None, *, resume: bool = False,
        force: bool = False, quiet: bool = True, steps_per_task: int | None = None,
        iterations: int | None = None, generations: int | None = None,
        population: int | None = None, allow_config_change: bool = False,
        with_report: bool = True, progress=None) -> dict:
    """Runs an experiment exactly as `neuromod run` does (same run directory and outputs).

    `experiment` is a built-in name or a YAML file; `methods` the methods (or policies) to run;
    `seeds` runs seeds 0..N-1 (or `seed` one seed); `overrides` sets dotted config keys
    (`--set`); `threads` runs side by side. The GIL is released while it runs; Ctrl-C stops it
    cleanly (runs checkpoint) and raises KeyboardInterrupt, after which `resume=True` continues.
    Bad options raise ValueError before anything is written; failed runs raise RuntimeError
    naming what failed and what was kept. Returns {"out", "runs": [...], "report"}: each run's
    method, seed, dir and status, and (with `with_report`) `report(out, plots=False)`.

    Output: nothing is printed from C++. What `neuromod run` prints is returned as
    `result["output"]` (the report Markdown) and `result["log"]` (notes on failed or stopped
    runs); with `quiet=False` they are written to Python's `sys.stdout`/`sys.stderr` (so
    `contextlib.redirect_stdout` and notebooks see them) and progress lines go to `sys.stderr`.
    `progress` is a callable taking each progress line as a dict (`label`, `done`, `total`,
    `fraction`, `status`, `elapsed`, `eta`, `final`), e.g. to drive a tqdm bar; given, it is called
    whatever `quiet` says.
    """
    args = [os.fspath(experiment)]
    if methods is not None:
        if isinstance(methods, str):
            methods = [methods]
        methods = list(methods)
        if not methods or not all(isinstance(m, str) and m for m in methods):
            raise ValueError(f"methods must be a non-empty list of method names, got {methods!r}")
        args += ["--method", ",".join(methods)]
    if seeds is not None:
        args += ["--seeds", _count(seeds, "seeds")]
    if seed is not None:
        args += ["--seed", _count(seed, "seed", 0)]
    if out is None:
        raise ValueError("run: give out=<run directory> (the CLI's --out)")
    out = os.fspath(out)
    args += ["--out", out]
    if threads is not None:
        args += ["--threads", _count(threads, "threads")]
    for flag, value in (("--steps-per-task", steps_per_task), ("--iterations", iterations),
                        ("--generations", generations), ("--population", population)):
        if value is not None:
            args += [flag, _count(value, flag.lstrip("-").replace("-", "_"))]
    args += _override_args(overrides)
    if progress is None and not quiet:
        progress = _print_progress
    if progress is not None and not callable(progress):
        raise TypeError(f"progress must be a callable taking a dict, got {progress!r}")
    for flag, on in (("--resume", resume), ("--force", force),
                     ("--quiet", quiet and progress is None),
                     ("--allow-config-change", allow_config_change)):
        if on:
            args.append(flag)
    status, stop_signal, output, log = _neuromod._run(args, progress)
    if not quiet:
        sys.stdout.write(output)
        sys.stderr.write(log)
    runs = _run_statuses(out)
    if stop_signal or status in (130, 143):
        unfinished = "; ".join(f"{r['method']} seed {r['seed']}: {r.get('message', r['status'])}"
                               for r in runs if r["status"] != "completed")
        raise KeyboardInterrupt(
            f"neuromod.run stopped cleanly ({unfinished or 'every run had finished'}); continue "
            f"with neuromod.run(..., out={out!r}, resume=True)")
    if status != 0:
        failed = [f"{r['method']} seed {r['seed']}: {r.get('message', r['status'])}"
                  for r in runs if r["status"] != "completed"]
        raise RuntimeError("neuromod.run: some runs failed: " + "; ".join(failed))
    result = {"out": out, "runs": runs, "report": None, "output": output, "log": log}
    if with_report:
        result["report"] = report(out, plots=False)
    return result


_CELL = re.compile(r"^\s*(?P<mean>[-+]?[\d.]+(?:e[-+]?\d+)?|nan|inf)\s*±\s*"
                   r"(?P<ci>[-+]?[\d.]+(?:e[-+]?\d+)?|nan|inf|—)\s*(?P<mark>✓)?\s*$")


def _cell(text: str) -> Any:
    text = text.strip()
    m = _CELL.match(text)
    if m:
        ci = m.group("ci")
        return {"mean": float(m.group("mean")), "ci": None if ci == "—" else float(ci),
                **({"inside_thesis_interval": True} if m.group("mark") else {})}
    if text in ("—", "-", ""):
        return None
    try:
        return float(text)
    except ValueError:
        return text


def parse_markdown_tables(markdown: str) -> list[dict]:
    """Every Markdown table in `markdown` as {"columns": [...], "rows": [{column: value}]};
    "x ± y" cells become {"mean": x, "ci": y}, numbers floats, "—" None."""
    tables, lines = [], markdown.splitlines()
    i = 0
    while i < len(lines):
        if lines[i].startswith("|") and i + 1 < len(lines) and re.match(r"^\|[-|: ]+\|$", lines[i + 1].strip()):
            columns = [c.strip() for c in lines[i].strip().strip("|").split("|")]
            rows = []
            i += 2
            while i < len(lines) and lines[i].startswith("|"):
                cells = [c for c in lines[i].strip().strip("|").split("|")]
                rows.append({col: (_cell(v) if k else v.strip()) for k, (col, v) in
                             enumerate(zip(columns, cells))})
                i += 1
            tables.append({"columns": columns, "rows": rows})
        else:
            i += 1
    return tables


def report(dirs, against: str | None = None, plots: bool = True, *,
           forward_transfer: str | None = None, significance: str | None = None,
           resamples: int | None = None, bootstrap_seed: int | None = None) -> dict:
    """The report of finished runs (`neuromod report`): writes DIR/report.md (and DIR/plots/*.png
    when `plots`) and returns {"markdown", "tables", "plots", "summaries"} where `tables` are the
    report's tables as data and `summaries` maps method -> [summary.json of each seed]."""
    if isinstance(dirs, (str, os.PathLike)):
        dirs = [dirs]
    dirs = [os.fspath(d) for d in dirs]
    options = {}
    if forward_transfer is not None:
        if forward_transfer not in ("training", "evaluation"):
            raise ValueError("forward_transfer must be 'training' or 'evaluation'")
        options["forward_transfer"] = forward_transfer
    if significance is not None:
        if significance not in ("per-seed", "pooled"):
            raise ValueError("significance must be 'per-seed' or 'pooled'")
        options["significance"] = significance
    if resamples is not None:
        options["bootstrap_resamples"] = int(_count(resamples, "resamples", 100))
    if bootstrap_seed is not None:
        options["bootstrap_seed"] = int(_count(bootstrap_seed, "bootstrap_seed", 0))
    result = _neuromod._report(dirs, against or "", bool(plots), options)
    summaries: dict[str, list] = {}
    for d in dirs:
        for r in _run_statuses(d):
            path = os.path.join(r["dir"], "summary.json")
            if r["status"] == "completed" and os.path.exists(path):
                with open(path, encoding="utf-8") as f:
                    summaries.setdefault(r["method"], []).append(json.load(f))
    result["tables"] = parse_markdown_tables(result["markdown"])
    result["summaries"] = summaries
    return result


class Agent(_neuromod._Agent):
    """A trained curriculum agent (DIR/<method>/seed<k>), reloaded from its checkpoint.

    `act(obs, task=k, greedy=True)` takes one observation (-> an int, or a float32 vector for Box
    actions) or a batch (B, *shape) (-> an array); `greedy=False` samples with the agent's own
    seeded generator. `action_probabilities(obs, task=k)` -> float32 array (discrete actions).
    `task` may be left out only for a one-task agent (a ValueError otherwise).
    Pickling stores the agent's saved files (its reloaded checkpoint), not the run directory; the
    sampling generator of an unpickled agent starts afresh.
    """

    def __init__(self, run_dir):
        _neuromod._Agent.__init__(self, os.fspath(run_dir))
        self._init_spaces()

    def _init_spaces(self) -> None:
        self.observation_space = from_description(self._observation_space)
        self.action_space = from_description(self._action_space)

    def __reduce__(self):
        with tempfile.TemporaryDirectory(prefix="neuromod-agent-") as d:
            self._save_agent(d)
            files = {}
            for root, _, names in os.walk(d):
                for name in names:
                    path = os.path.join(root, name)
                    with open(path, "rb") as f:
                        files[os.path.relpath(path, d)] = f.read()
        return (_restore_agent, (self.run_dir, self._config, self._experiment, files,
                                 self.completed_tasks))

    def __repr__(self) -> str:
        return f"<neuromod.Agent {self.method} tasks={len(self.task_names)} from {self.run_dir}>"


def _restore_agent(run_dir, config, experiment, files, completed_tasks) -> Agent:
    agent = Agent.__new__(Agent)
    with tempfile.TemporaryDirectory(prefix="neuromod-agent-") as d:
        for rel, data in files.items():
            path = os.path.join(d, rel)
            os.makedirs(os.path.dirname(path), exist_ok=True)
            with open(path, "wb") as f:
                f.write(data)
        _neuromod._Agent.__init__(agent, run_dir, config, experiment, d, completed_tasks)
    agent._init_spaces()
    return agent


def load_agent(run_dir) -> Agent:
    """Reloads the trained agent of a curriculum run directory DIR/<method>/seed<k>."""
    return Agent(run_dir)

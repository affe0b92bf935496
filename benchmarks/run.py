"""``make bench``: the speed, memory and accuracy figures of issues 5, 16 and 24, measured side
by side in one run and written, with the machine, the load and the repeats, to
``benchmarks/results.md``.

All on the TLE rebuilt from the report's Table 6.1 (``cbers_srp.tle.load_tle()``) and the
CBERS-4A model (``cbers_srp.spacecraft.cbers4a()``), at a 10 s step: a year (3,153,600
epochs) and 30 days (259,200).

The anchor (A) is SGP4 alone, measured fairly: the raw ``Satrec.sgp4_array`` in the
pipeline's chunks (16,384 epochs) written into output arrays preallocated the way the
pipeline allocates its table (``orbit.fresh_empty``).  Beside it: the same on numpy's own
pages (which asks Linux for transparent huge pages), and ``orbit.sgp4_propagate`` on the
whole span (the anchor of issue 5).  Every run is one process (a run computes in its
caller's process, chunk by chunk), and every other time is given over A, its CPU time over
A's beside its wall time over A's; the targets of (1) and (3) are on CPU time (issue 24):

1. ``srp.torque_history`` (SGP4, Sun, conical shadow, attitude, tracking array, every
   facet, Fuming-Kuga): target <= 1.35 x A, for 30 days and for the year;
2. ``orbit.KeplerOrbit.propagate``: target <= 0.5 x A;
3. ``environment.environment_torques``, every torque on, the year: target <= 3 x A; its
   error against the evaluation at every epoch (``env_step_s=0``), for each torque,
   relative to its peak over the year: target <= 0.5 %;
4. chapter 05's year (``environment_torques`` at 120 s for 365 days): target < 3 s;
5. ``kepler.solve_kepler`` on 1e6 random (M, e): mean iterations <= 3 for e < 0.1, max <= 6;
6. a plain per-epoch Python loop doing (1)'s work (``benchmarks/plain_loop.py``) on one
   orbit: (1) >= 100 x faster per epoch, equal to 1e-12;
7. the peak memory of (1) over the year in a fresh interpreter (tracemalloc, and the rise
   of the peak RSS): <= 2 x the table;
8. ``make book`` from ``make clean`` (every notebook executed): target <= 45 s, with the
   execution time of each notebook from the build's log;
9. ``screen.screen`` on the shipped catalogue, one day at 60 s: <= 1.5 ms of CPU per
   satellite on one process, and >= 1.8 x the throughput on two jobs than on one.

The machine is shared, so the cases run interleaved (the order turned each round),
``--repeats`` times; each figure gives the best and the median and the 1-minute load
average before each run.  ``--skip-book`` and ``--days`` give a quick look.
"""

from __future__ import annotations

import argparse
import contextlib
import datetime as _dt
import gc
import json
import os
import platform
import re
import resource
import subprocess
import sys
import time
import warnings
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE))

YEAR_EPOCHS = 365 * 86400 // 10  # 3,153,600
STEP_S = 10.0
CHAPTER5_STEP_S = 120.0
DAY_S = 86400.0

TARGETS = {"srp": 1.35, "kepler": 0.5, "env": 3.0, "error": 0.005,
           "chapter5_s": 3.0, "memory": 2.0, "book_s": 45.0, "loop": 100.0,
           "screen_ms": 1.5, "screen_speedup": 1.8}
CATALOGUE = ROOT / "src" / "cbers_srp" / "data" / "tle" / "celestrak_active_20200122.tle"


def _setup(days=None):
    from cbers_srp.orbit import PropagationRangeWarning
    from cbers_srp.spacecraft import cbers4a
    from cbers_srp.tle import load_tle

    warnings.simplefilter("ignore", PropagationRangeWarning)  # a year from one TLE, on purpose
    n = YEAR_EPOCHS if days is None else int(days * DAY_S / STEP_S)
    return load_tle(), cbers4a(), np.arange(n) * STEP_S


def _cpu():
    """CPU seconds of this process and of its reaped children (``make book``'s)."""
    ch = resource.getrusage(resource.RUSAGE_CHILDREN)
    return time.process_time() + ch.ru_utime + ch.ru_stime


def _busy_s():
    """CPU seconds the whole machine has spent busy (not idle, not waiting), /proc/stat."""
    try:
        with open("/proc/stat") as f:
            v = [int(x) for x in f.readline().split()[1:]]
    except OSError:
        return float("nan")
    return (sum(v[:8]) - v[3] - v[4]) / os.sysconf("SC_CLK_TCK")


def _timed(fn, keep=False):
    """One run: wall and CPU time (this process and its reaped children), the 1-minute load
    average before it, and ``others``: the share of the machine's cores that other
    processes kept busy meanwhile (the machine's busy time less this run's CPU time)."""
    gc.collect()
    load = os.getloadavg()[0]
    b0, w0, c0 = _busy_s(), time.perf_counter(), _cpu()
    out = fn()
    w1 = time.perf_counter()
    c1, b1 = _cpu(), _busy_s()
    # Clock ticks (10 ms) make it coarse for runs of a few ticks: clipped to [0, 1].
    others = min(1.0, max(0.0, (b1 - b0) - (c1 - c0)) / ((w1 - w0) * (os.cpu_count() or 1)))
    return {"wall": w1 - w0, "cpu": c1 - c0, "load": load, "others": others,
            "out": out if keep else None}


# --- the anchor -------------------------------------------------------------------------

def fair_anchor(tle, t, chunk, empty=None):
    """SGP4 alone as the pipeline runs it: ``Satrec.sgp4_array`` on each chunk of seconds
    (the pipeline's own Julian-date split), the results written into (N, 3) arrays
    preallocated like its table (``orbit.fresh_empty``; ``empty``: another allocator)."""
    from cbers_srp.orbit import fresh_empty

    empty = empty or fresh_empty
    sat = tle.satrec()
    n = t.size
    e, r, v = np.empty(n, np.uint8), empty((n, 3)), empty((n, 3))
    for i0 in range(0, n, chunk):
        s = t[i0:i0 + chunk]
        jd = np.full(s.shape, sat.jdsatepoch)
        fr = sat.jdsatepochF + s / DAY_S
        ee, rr, vv = sat.sgp4_array(jd, fr)
        e[i0:i0 + chunk], r[i0:i0 + chunk], v[i0:i0 + chunk] = ee, rr, vv
    return e, r, v


# --- interleaved groups -----------------------------------------------------------------

def interleaved(cases, repeats, keep=()):
    """Each case ``repeats`` times, interleaved, the order turned each round: {name: [runs]}."""
    names = list(cases)
    runs = {k: [] for k in names}
    for rep in range(repeats):
        k = rep % len(names)
        for name in names[k:] + names[:k]:
            last = rep == repeats - 1
            runs[name].append(_timed(cases[name], keep=last and name in keep))
    return runs


def year_cases(tle, t, chunk, profiles):
    from cbers_srp.environment import environment_torques
    from cbers_srp.orbit import KeplerOrbit, sgp4_propagate
    from cbers_srp.srp import torque_history

    kepler = KeplerOrbit.from_tle(tle)

    def srp():
        prof = {}
        out = torque_history(tle, t, chunk_size=chunk, profile=prof)
        profiles.append(prof)
        return out

    return {
        "anchor": lambda: fair_anchor(tle, t, chunk),
        "anchor_numpy": lambda: fair_anchor(tle, t, chunk, np.empty),
        "sgp4_propagate": lambda: sgp4_propagate(tle, t),
        "srp": srp,
        "kepler": lambda: kepler.propagate(t),
        "env": lambda: environment_torques(tle, t),
    }


def best(runs, key="wall"):
    return min(r[key] for r in runs)


def median(runs, key="wall"):
    return float(np.median([r[key] for r in runs]))


def env_errors(fast, full):
    """Each torque's largest error over its peak, and the extra columns' over theirs."""
    from cbers_srp.torque_models import torque_models

    out = {}
    for m in torque_models(environmental=True):
        cols = [m.column(f"N{a}_Nm") for a in "xyz"]
        peak = float(full[m.column("N_norm_Nm")].max())
        out[m.name] = float(np.abs(fast[cols].to_numpy() - full[cols].to_numpy()).max() / peak)
    for c in ("albedo_reflected_N_norm_Nm", "albedo_ir_N_norm_Nm", "density_kg_m3", "B_norm_nT"):
        out[c] = float(np.abs(fast[c] - full[c]).max() / full[c].abs().max())
    return out


TEST_DAYS = (0.5, 96.5, 182.5, 282.5)  # the days tests/test_coarse.py checks (from the epoch, one day each)


def error_by_day(fast, full):
    """For each interpolated torque: its error / peak over the span, the day (from the
    epoch) of the worst epoch, and the worst over each of ``TEST_DAYS``: whether the test's
    two days stand for the year."""
    from cbers_srp.torque_models import torque_models

    out = {}
    for m in torque_models(environmental=True):
        if m.slow_inputs is None:
            continue
        cols = [m.column(f"N{a}_Nm") for a in "xyz"]
        peak = float(full[m.column("N_norm_Nm")].max())
        err = np.abs(fast[cols].to_numpy() - full[cols].to_numpy()).max(axis=1) / peak
        worst = int(np.argmax(err))
        days = {d: float(err[int(d * DAY_S / STEP_S):int((d + 1) * DAY_S / STEP_S)].max(initial=0.0))
                for d in TEST_DAYS}
        out[m.name] = {"year": float(err[worst]), "worst_day": worst * STEP_S / DAY_S,
                       "test_days": days}
    return out


# --- figures 5 and 6 ---------------------------------------------------------------------

def bench_kepler_solver(repeats, n=1_000_000, seed=5):
    from cbers_srp.kepler import solve_kepler

    rng = np.random.default_rng(seed)
    m = rng.uniform(-1000.0, 1000.0, n)  # M anywhere: many revolutions, both signs
    e = rng.uniform(0.0, 0.99, n)
    times = [_timed(lambda: solve_kepler(m, e, tol_rad=1e-12))["wall"] for _ in range(repeats)]
    big_e, it = solve_kepler(m, e, tol_rad=1e-12, return_iterations=True)
    k = np.round(m / (2 * np.pi))
    residual = np.abs((big_e - 2 * np.pi * k) - e * np.sin(big_e) - (m - 2 * np.pi * k))
    low = e < 0.1
    return {"ns_per_solve": min(times) / n * 1e9, "mean_it_low_e": float(it[low].mean()),
            "max_it_low_e": int(it[low].max()), "mean_it_all": float(it.mean()),
            "max_it_all": int(it.max()), "max_residual_rad": float(residual.max()), "n": n}


def bench_screen(repeats):
    """Figure 9: the shipped catalogue screened (``cbers_srp.screen``), one day at 60 s, on
    one process and on two jobs, interleaved (the CPU time counts the pool's processes,
    reaped when the call returns)."""
    from cbers_srp.catalogue import read_tles
    from cbers_srp.screen import screen

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the catalogue's skipped sets, its old epochs
        sets = read_tles(CATALOGUE, on_error="skip")
        screen(sets[:10], jobs=1)  # imports and first-call caches outside the timings
        runs = interleaved({"jobs_1": lambda: screen(sets, jobs=1),
                            "jobs_2": lambda: screen(sets, jobs=2)}, repeats)
    return {"n": len(sets), "runs": runs}


def screen_rows(scr):
    """Figure 9's rows: CPU per satellite on one process, two jobs' throughput over one."""
    one, two, n = scr["runs"]["jobs_1"], scr["runs"]["jobs_2"], scr["n"]
    per = best(one, "cpu") / n * 1e3
    speedup = best(one) / best(two)
    return [("9. screen, the catalogue, 1 day at 60 s, one process",
             f"{per:.2f} ms CPU per satellite ({n} satellites; best {best(one):.2f} s wall, "
             f"median {median(one):.2f} s; load {_loads(one)})",
             f"<= {TARGETS['screen_ms']} ms", _verdict(per <= TARGETS["screen_ms"])),
            ("9'. screen, two jobs' throughput / one's",
             f"{speedup:.2f} x (two jobs best {best(two):.2f} s wall, "
             f"{best(two, 'cpu') / n * 1e3:.2f} ms CPU per satellite; load {_loads(two)})",
             f">= {TARGETS['screen_speedup']} x", _verdict(speedup >= TARGETS["screen_speedup"]))]


def bench_plain_loop(tle, sc, repeats, chunk):
    from plain_loop import compare, plain_torque_history

    from cbers_srp.srp import torque_history

    t = np.arange(0.0, tle.period_s, STEP_S)  # one orbit
    vec = torque_history(tle, t, sc, chunk_size=chunk).to_numpy()
    times = []
    for _ in range(max(1, min(repeats, 3))):
        gc.collect()
        w0 = time.perf_counter()
        plain = plain_torque_history(tle, t, sc)
        times.append(time.perf_counter() - w0)
    dev, col = compare(plain, vec)
    return {"epochs": t.size, "s_per_epoch": min(times) / t.size, "max_rel_dev": dev,
            "worst_column": col}


# --- figure 7: memory ---------------------------------------------------------------------

def _rss_bytes() -> int:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * resource.getpagesize()


def _reset_peak_rss() -> bool:
    try:
        with open("/proc/self/clear_refs", "w") as f:
            f.write("5")  # resets VmHWM to the current RSS (Linux 4.0+)
        return True
    except OSError:
        return False


def _peak_rss_bytes() -> int:
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) * 1024
    raise OSError("no VmHWM in /proc/self/status")


def memory_child(mode: str, chunk_size: int, days):
    """Run in a fresh interpreter: one torque_history over the span, print JSON."""
    from cbers_srp.srp import torque_history

    tle, sc, t = _setup(days)
    torque_history(tle, t[:1000], sc)  # imports and first-call caches outside the peak
    gc.collect()
    if mode == "tracemalloc":
        import tracemalloc

        tracemalloc.start()
        base, _ = tracemalloc.get_traced_memory()
        table = torque_history(tle, t, sc, chunk_size=chunk_size)
        _, peak = tracemalloc.get_traced_memory()
        tracemalloc.stop()
        rise = peak - base
    else:
        # The peak RSS from now on: ru_maxrss would keep the parent's from before exec (a
        # large bench process), so the kernel's high-water mark is reset and read instead.
        reset = _reset_peak_rss()
        before = _rss_bytes()
        table = torque_history(tle, t, sc, chunk_size=chunk_size)
        peak = (_peak_rss_bytes() if reset
                else resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024)
        rise = peak - before  # the peak during the call over the RSS before it
    size = int(table.memory_usage(deep=True).sum())
    print(json.dumps({"mode": mode, "peak_rise_bytes": int(rise), "table_bytes": size}), flush=True)


def bench_memory(chunk_size, days):
    out = {}
    for mode in ("tracemalloc", "rss"):
        cmd = [sys.executable, str(Path(__file__).resolve()), "--memory-child", mode,
               "--chunk-size", str(chunk_size)] + (["--days", str(days)] if days else [])
        res = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT, check=True)
        out[mode] = json.loads(res.stdout.strip().splitlines()[-1])
    return out


# --- figure 8: the book ------------------------------------------------------------------

def _book_once(log):
    with open(log, "w") as f:
        # A warm environment (.venv built) but no built book: Sphinx would otherwise rebuild
        # only the pages that changed, and execute no notebook at all.
        subprocess.call(["make", "clean"], cwd=ROOT, stdout=f, stderr=subprocess.STDOUT)
        f.flush()
        run = _timed(lambda: subprocess.call(["make", "book"], cwd=ROOT, stdout=f,
                                             stderr=subprocess.STDOUT), keep=True)
    run["rc"] = run.pop("out")
    text = log.read_text()
    run["pages"] = [(os.path.relpath(p, ROOT), float(s)) for p, s in re.findall(
        r"(\S+\.(?:ipynb|md)): Executed notebook in ([0-9.]+) seconds", text)]
    # book/_ext/preexecute.py: the notebooks run several at a time before Sphinx reads them.
    pre = re.search(r"(\d+) notebooks executed (\d+) at a time in ([0-9.]+) s", text)
    run["preexecuted"] = None if pre is None else (int(pre[1]), int(pre[2]), float(pre[3]))
    cached = re.search(r"preexecuted: (\d+) of (\d+) notebooks taken from the cache", text)
    run["cached"] = None if cached is None else (int(cached[1]), int(cached[2]))
    return run


def bench_book(repeats):
    """Figure 8: ``make clean`` then ``make book``, ``repeats`` times; the best run's pages."""
    import tempfile

    log = Path(tempfile.gettempdir()) / "cbers-srp-bench-make-book.log"
    runs = [_book_once(log) for _ in range(repeats)]
    fastest = min(runs, key=lambda r: r["wall"])
    return {"runs": runs, "seconds": fastest["wall"], "rc": max(r["rc"] for r in runs),
            "log": str(log), "pages": fastest["pages"], "preexecuted": fastest["preexecuted"],
            "cached": fastest["cached"]}


# --- the report ---------------------------------------------------------------------------

def _machine():
    cpu = platform.processor() or "unknown"
    with contextlib.suppress(OSError), open("/proc/cpuinfo") as f:
        for line in f:
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    import pandas
    import sgp4

    from cbers_srp.workers import usable_cores

    return {
        "date": _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%d %H:%M UTC"),
        "cpu": cpu, "cores": os.cpu_count(), "usable cores": usable_cores(),
        "python": platform.python_version(), "numpy": np.__version__,
        "sgp4": sgp4.__version__, "pandas": pandas.__version__, "platform": platform.platform(),
        "OPENBLAS_CORETYPE": os.environ.get("OPENBLAS_CORETYPE", "(unset)"),
        "load average at start": "{:.2f} {:.2f} {:.2f}".format(*os.getloadavg()),
    }


def _loads(runs):
    """The range of the 1-minute load average before the runs, and the largest share of the
    cores that other processes used during one."""
    loads = [r["load"] for r in runs]
    return (f"{min(loads):.2f}-{max(loads):.2f}, others "
            f"{100 * max(r['others'] for r in runs):.0f} %")


LOADED = 0.10  # other processes busy on more than this share of the cores during a run


def load_sentence(groups):
    runs = [r for g in groups for rs in g.values() for r in rs]
    loads = [r["load"] for r in runs]
    others = [r["others"] for r in runs]
    busy = sum(x > LOADED for x in others)
    head = (f"The 1-minute load average before the timed runs ranged {min(loads):.2f}-"
            f"{max(loads):.2f} (the bench's own runs count in it). Other processes kept "
            f"{100 * min(others):.0f}-{100 * max(others):.0f} % of the cores busy during "
            f"them (median {100 * float(np.median(others)):.0f} %; /proc/stat's busy time less "
            f"the run's own CPU time); {busy} of {len(runs)} runs had more than "
            f"{100 * LOADED:.0f} %.")
    if busy > len(runs) // 4:
        return head + (" **The machine was loaded: other work shared its cores during these "
                       "runs, so the figures are noisy.**")
    return head


def _verdict(ok):
    return "pass" if ok else "FAIL"


def _spread(runs):
    """best / median / worst wall, and the 1-minute load average over the runs."""
    w = sorted(r["wall"] for r in runs)
    loads = [r["load"] for r in runs]
    return (f"best {w[0]:.3f} s, median {float(np.median(w)):.3f} s, worst {w[-1]:.3f} s; "
            f"load {min(loads):.2f}-{max(loads):.2f}")


def _table(heads, rows):
    w = [max(len(str(r[i])) for r in rows + [heads]) for i in range(len(heads))]
    lines = ["| " + " | ".join(str(h).ljust(w[i]) for i, h in enumerate(heads)) + " |",
             "|" + "|".join("-" * (x + 2) for x in w) + "|"]
    lines += ["| " + " | ".join(str(c).ljust(w[i]) for i, c in enumerate(r)) + " |" for r in rows]
    return "\n".join(lines)


def _ratio(runs, anchor, key="wall"):
    """best over best and median over median, against the anchor's runs."""
    return best(runs, key) / best(anchor, key), median(runs, key) / median(anchor, key)


def figure_rows(year, month, ch5, errors, full, ks, pl, mem, book, n):
    a, a30 = year["anchor"], month["anchor"]
    rows = []

    def add(name, runs, anchor, target, key="wall"):
        """The ratio to A in wall time and in CPU time; ``key``: the one judged."""
        rb, rm = _ratio(runs, anchor, "wall")
        cb, cm = _ratio(runs, anchor, "cpu")
        judged = rb if key == "wall" else cb
        ok = "-" if target is None else _verdict(judged <= target)
        rows.append((name, f"{rb:.2f} x wall (median {rm:.2f} x; best {best(runs):.3f} s), "
                     f"{cb:.2f} x CPU (median {cm:.2f} x); load {_loads(runs + anchor)}",
                     "-" if target is None else f"<= {target} x A ({key})", ok))

    rows.append(("A. fair anchor, year", f"{best(a):.3f} s ({best(a) / n * 1e9:.0f} ns/epoch; "
                 f"median {median(a):.3f} s)", "-", "-"))
    add("A'. on numpy's pages (THP asked for) / A", year["anchor_numpy"], a, None)
    add("A''. sgp4_propagate, whole span / A", year["sgp4_propagate"], a, None)
    add("1. SRP history, 30 days / A", month["srp"], a30, TARGETS["srp"], "cpu")
    add("1. SRP history, year / A", year["srp"], a, TARGETS["srp"], "cpu")
    add("2. KeplerOrbit.propagate / A", year["kepler"], a, TARGETS["kepler"])
    add("3. every torque, year / A", year["env"], a, TARGETS["env"], "cpu")
    worst = max(errors[k] for k in ("srp", "albedo", "gravity_gradient", "aero", "magnetic"))
    rows.append(("3'. each torque's error / its peak (year)",
                 ", ".join(f"{k} {100 * errors[k]:.3f} %" for k in
                           ("albedo", "aero", "magnetic", "gravity_gradient", "srp")),
                 "<= 0.5 %", _verdict(worst <= TARGETS["error"])))
    rows.append(("4. chapter 05's year (120 s, every torque)",
                 f"{best(ch5):.2f} s (median {median(ch5):.2f} s; load {_loads(ch5)})", "< 3 s",
                 _verdict(best(ch5) < TARGETS["chapter5_s"])))
    rows.append(("5. solve_kepler, 1e6 pairs, 1e-12 rad",
                 f"{ks['ns_per_solve']:.0f} ns/solve; iterations mean {ks['mean_it_low_e']:.2f} "
                 f"(e < 0.1), max {ks['max_it_all']} (e in [0, 0.99])",
                 "mean <= 3, max <= 6", _verdict(ks["mean_it_low_e"] <= 3 and ks["max_it_all"] <= 6)))
    per_epoch = best(year["srp"]) / n
    speedup = pl["s_per_epoch"] / per_epoch
    rows.append(("6. plain loop / (1), per epoch",
                 f"{speedup:,.0f} x ({pl['s_per_epoch'] * 1e6:.0f} us vs {per_epoch * 1e9:.0f} ns; "
                 f"max rel. deviation {pl['max_rel_dev']:.1e})", ">= 100 x, 1e-12",
                 _verdict(speedup >= TARGETS["loop"] and pl["max_rel_dev"] <= 1e-12)))
    table = mem["tracemalloc"]["table_bytes"]
    ratios = {k: mem[k]["peak_rise_bytes"] / table for k in mem}
    rows.append(("7. peak memory of (1) / table",
                 f"{ratios['tracemalloc']:.2f} x tracemalloc, {ratios['rss']:.2f} x RSS "
                 f"(table {table / 2**20:.0f} MiB)",
                 "<= 2 x", _verdict(max(ratios.values()) <= TARGETS["memory"])))
    if book is None:
        rows.append(("8. make book (clean)", "skipped (--skip-book)", "<= 45 s", "-"))
    else:
        rows.append(("8. make book (clean)", f"best {book['seconds']:.1f} s (median "
                     f"{median(book['runs']):.1f} s of {len(book['runs'])}; load "
                     f"{_loads(book['runs'])})"
                     + ("" if book["rc"] == 0 else f", exit {book['rc']}"), "<= 45 s",
                     _verdict(book["rc"] == 0 and book["seconds"] <= TARGETS["book_s"])))
    return rows


def profile_lines(profile, n):
    from cbers_srp.srp import PROFILE_STAGES

    total = sum(profile.values())
    lines = ["| stage | s | share | ns/epoch |", "|---|---|---|---|"]
    for s in (s for s in PROFILE_STAGES if s in profile):
        lines.append(f"| {s} | {profile[s]:.3f} | {100 * profile[s] / total:.1f} % | "
                     f"{profile[s] / n * 1e9:.0f} |")
    lines.append(f"| total | {total:.3f} | 100 % | {total / n * 1e9:.0f} |")
    return lines


def raw_lines(groups):
    lines = ["| span | case | wall s, each run (load; others' share of the cores) | "
             "CPU s, all processes, each run | spread |", "|---|---|---|---|---|"]
    for span, runs in groups:
        for name, rs in runs.items():
            walls = ", ".join(f"{r['wall']:.3f} ({r['load']:.2f}; {100 * r['others']:.0f} %)"
                              for r in rs)
            cpus = ", ".join(f"{r['cpu']:.3f}" for r in rs)
            lines.append(f"| {span} | {name} | {walls} | {cpus} | "
                         f"{max(r['wall'] for r in rs) / best(rs):.2f} x |")
    return lines


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--skip-book", action="store_true", help="leave out figure 8 (make book)")
    ap.add_argument("--repeats", type=int, default=5,
                    help="interleaved repeats over the year (30 days: twice as many; default 5)")
    ap.add_argument("--book-repeats", type=int, default=2,
                    help="clean make book runs for figure 8 (default 2)")
    ap.add_argument("--chunk-size", type=int, default=None,
                    help="the pipeline's chunk_size (default: srp.DEFAULT_CHUNK_SIZE)")
    ap.add_argument("--days", type=float, default=None,
                    help="a shorter 'year' for a quick look (default 365 days)")
    ap.add_argument("--output", default=str(HERE / "results.md"), help="the Markdown report")
    ap.add_argument("--memory-child", choices=("tracemalloc", "rss"), help=argparse.SUPPRESS)
    args = ap.parse_args(argv)

    from cbers_srp.environment import environment_torques
    from cbers_srp.srp import DEFAULT_CHUNK_SIZE
    from cbers_srp.torque_models import ALBEDO_STEP_S, DENSITY_STEP_S, FIELD_STEP_S

    chunk = args.chunk_size or DEFAULT_CHUNK_SIZE
    if args.memory_child:
        memory_child(args.memory_child, chunk, args.days)
        return 0
    machine = _machine()
    tle, sc, t = _setup(args.days)
    n = t.size
    t30 = t[:int(30 * DAY_S / STEP_S)]
    print(f"make bench: {n:,} epochs at {STEP_S:g} s, chunk_size {chunk}, {args.repeats} "
          f"interleaved repeats; {machine['cpu']}, {machine['cores']} cores", flush=True)
    environment_torques(tle, t[:20000])  # imports and first-call caches outside the timings
    profiles: list[dict] = []
    print("  the year: anchors, SRP history, Kepler, every torque ...", flush=True)
    year = interleaved(year_cases(tle, t, chunk, profiles), args.repeats, keep=("env",))
    fast = year["env"][-1].pop("out")
    print("  30 days: anchor, SRP history ...", flush=True)
    cases = year_cases(tle, t30, chunk, [])
    month = interleaved({k: cases[k] for k in ("anchor", "srp")}, 2 * args.repeats)
    print("  every torque at every epoch, for the errors ...", flush=True)
    full = _timed(lambda: environment_torques(tle, t, env_step_s=0), keep=True)
    full_table = full.pop("out")
    errors = env_errors(fast, full_table)
    errors_by_day = error_by_day(fast, full_table)
    del full_table
    del fast
    gc.collect()
    print("  chapter 05's year ...", flush=True)
    t5 = np.arange(0.0, 365 * DAY_S, CHAPTER5_STEP_S)
    ch5 = [_timed(lambda: environment_torques(tle, t5, solar_activity="mean"))
           for _ in range(3)]
    print("  solve_kepler, the plain loop, memory ...", flush=True)
    ks = bench_kepler_solver(min(args.repeats, 3))
    pl = bench_plain_loop(tle, sc, args.repeats, chunk)
    mem = bench_memory(chunk, args.days)
    print("  the catalogue screened, one and two jobs ...", flush=True)
    scr = bench_screen(min(args.repeats, 3))
    book = None
    if not args.skip_book:
        print("  make book ...", flush=True)
        book = bench_book(args.book_repeats)
    machine["load average at end"] = "{:.2f} {:.2f} {:.2f}".format(*os.getloadavg())
    rows = figure_rows(year, month, ch5, errors, full, ks, pl, mem, book, n) + screen_rows(scr)
    table = _table(("figure", "measured", "target", "result"), rows)
    print()
    print(table)
    profile = profiles[int(np.argmin([r["wall"] for r in year["srp"]]))]
    write_report(args, machine, n, chunk, table, profile, (year, month), ch5,
                 (errors, errors_by_day), full, mem, book, pl, ks,
                 (ALBEDO_STEP_S, FIELD_STEP_S, DENSITY_STEP_S))
    print(f"\nwritten: {os.path.relpath(args.output, ROOT)}")
    return 0


def cpu_lines(year, month):
    """The CPU view: each case's best CPU time over the anchor's.  Less disturbed by other
    work than the wall times: what the wall-time ratios of a quiet machine approach."""
    lines = ["| span | case | best CPU s | CPU / A's CPU |", "|---|---|---|---|"]
    for span, runs in (("year", year), ("30 days", month)):
        a = best(runs["anchor"], "cpu")
        for name, rs in runs.items():
            c = best(rs, "cpu")
            lines.append(f"| {span} | {name} | {c:.3f} | {c / a:.2f} x |")
    return lines


def madvise_sentence(year):
    """Whether this run's A' / A supports ``orbit.fresh_empty``'s madvise(MADV_NOHUGEPAGE)."""
    rb, rm = _ratio(year["anchor_numpy"], year["anchor"])
    cpu_b, _ = _ratio(year["anchor_numpy"], year["anchor"], "cpu")
    head = (f"Here A' / A is {rb:.2f} x best, {rm:.2f} x median ({cpu_b:.2f} x in CPU time): ")
    if min(rb, rm) > 1.05:
        return head + ("the advice (`orbit.fresh_empty`, madvise(MADV_NOHUGEPAGE) on the "
                       "one-process table) matters on this machine and stays, documented there.")
    return head + ("no clear gain from the advice on this run; it matters where the kernel "
                   "must compact memory for huge pages (issue 5's measurements, "
                   "`orbit.fresh_empty`).")


def write_report(args, machine, n, chunk, table, profile, groups, ch5, errors, full, mem,
                 book, pl, ks, steps):
    year, month = groups
    errors, by_day = errors
    md = [
        "# `make bench` results",
        "",
        "Written by `benchmarks/run.py` (issues 5, 16 and 24). The machine is shared: every case",
        f"ran interleaved with the others, {args.repeats} times over the year and "
        f"{2 * args.repeats} over 30 days, the",
        "order turned each round; each figure is the best run over the anchor's best run",
        "(the median over the median beside it), with the 1-minute load average before",
        "each run in the raw times below.",
        "",
        load_sentence(groups),
        "",
        "## Machine",
        "",
        *[f"- {k}: {v}" for k, v in machine.items()],
        "",
        f"Span: {n:,} epochs at {STEP_S:g} s from the epoch of the TLE rebuilt from Table 6.1 "
        f"(30 days: the first {int(30 * DAY_S / STEP_S):,}), CBERS-4A model, SGP4, conical "
        f"shadow, chunk_size {chunk}.",
        "",
        "## Figures",
        "",
        table,
        "",
        "A is the fair anchor: `Satrec.sgp4_array` on the pipeline's 16,384-epoch chunks, the",
        "results written into (N, 3) arrays preallocated as the pipeline preallocates its",
        "table (`orbit.fresh_empty`). A' is the same on numpy's own pages (numpy asks Linux",
        "for transparent huge pages): where the kernel must compact memory to find them the",
        "first touch costs more system time. " + madvise_sentence(year),
        "A'' is issue 5's anchor, `orbit.sgp4_propagate` on the whole span. Every run is",
        "one process: a run computes in its caller's process, chunk by chunk.",
        "",
        "The CPU times (raw times) are this process's (`time.process_time`). Other work on",
        "the machine stretches the wall times far more than the CPU times; the CPU view",
        "below (a run's CPU time over the anchor's, which the targets of (1) and (3) judge)",
        "shows what the wall-time ratios of a quiet machine would approach:",
        "",
        *cpu_lines(year, month),
        "",
        "## Every torque: the coarse grid and its error",
        "",
        f"The slowly varying inputs are evaluated every {steps[0]:g} s (the albedo's and the",
        f"infrared's torques), {steps[1]:g} s (the IGRF field) and {steps[2]:g} s (the NRLMSIS",
        "density, in log) and interpolated by the 4-point Lagrange cubic (`cbers_srp.coarse`).",
        "Against the evaluation at every epoch (`env_step_s=0`, "
        f"{full['wall']:.1f} s wall, {full['cpu']:.1f} s CPU, load {full['load']:.2f}) over the",
        "span, the largest error of each torque's components over the peak of its norm, and",
        "of the other interpolated columns over their peaks:",
        "",
        "| column | largest error / peak |",
        "|---|---|",
        *[f"| {k} | {100 * v:.4f} % |" for k, v in errors.items()],
        "",
        "Where in the span each torque's worst error falls, and the worst over each of the",
        "two days `tests/test_coarse.py` checks (days from the epoch; one day each at 10 s):",
        "",
        "| torque | worst / peak, span | on day | " + " | ".join(
            f"worst, test day {d:g}" for d in TEST_DAYS) + " |",
        "|---|---|---|" + "---|" * len(TEST_DAYS),
        *[f"| {k} | {100 * v['year']:.4f} % | {v['worst_day']:.1f} | " + " | ".join(
            f"{100 * v['test_days'][d]:.4f} %" for d in TEST_DAYS) + " |"
          for k, v in by_day.items()],
        "",
        f"Chapter 05's year (365 days at {CHAPTER5_STEP_S:g} s, every torque, mean activity), "
        "each run (load; others' share of the cores): " + ", ".join(
            f"{r['wall']:.2f} s ({r['load']:.2f}; {100 * r['others']:.0f} %)" for r in ch5) + ".",
        "",
        "## Memory",
        "",
        "tracemalloc (numpy reports its allocations to it) and the rise of the peak RSS",
        "(VmHWM, reset before the call), each in a fresh interpreter.",
        "",
        *[f"- {k}: peak rise {v['peak_rise_bytes'] / 2**20:.0f} MiB, table "
          f"{v['table_bytes'] / 2**20:.0f} MiB" for k, v in mem.items()],
        "",
    ]
    if book is not None:
        pages = sum(s for _, s in book["pages"])
        pre, cached = book["preexecuted"], book["cached"]
        if pre is None:
            how = (f"In the fastest the pages' execution, from the build's log, took {pages:.1f} s, "
                   "one notebook after another")
        else:
            how = (f"In the fastest the {pre[0]} notebooks ran {pre[1]} at a time before Sphinx "
                   f"read them (`book/_ext/preexecute.py`), in {pre[2]:.1f} s of wall time for "
                   f"{pages:.1f} s of kernels' time; Sphinx took "
                   f"{cached[0] if cached else 0} of {cached[1] if cached else '?'} from that "
                   "run's cache")
        md += ["## The book", "",
               "`make clean && make book`, each run (1-minute load before it; others' share of "
               "the cores during it): " + ", ".join(
                   f"{r['wall']:.1f} s ({r['load']:.2f}; {100 * r['others']:.0f} %)"
                   for r in book["runs"]) + f". {how}; the rest is Sphinx, the kernels' start "
               "and the build's own checks.", "",
               "| page | executed in |", "|---|---|",
               *[f"| {p} | {s:.2f} s |" for p, s in book["pages"]], ""]
    md += ["## Where the time of (1) goes", "",
           "Stage times from `torque_history(..., profile=dict)` in its fastest "
           "year run:", "", *profile_lines(profile, n), "",
           "## Raw times", "",
           *raw_lines((("year", year), ("30 days", month))), "",
           f"Notes: (5) times the solver on {ks['n']:,} pairs, M uniform in [-1000, 1000] rad, "
           "e uniform in [0, 0.99];", f"largest residual |E - e sin E - M| "
           f"{ks['max_residual_rad']:.1e} rad. (6) times `benchmarks/plain_loop.py` on one orbit "
           f"({pl['epochs']} epochs);", "its largest deviation from (1), relative to each "
           f"quantity's scale, is {pl['max_rel_dev']:.1e} (in {pl['worst_column']}).", ""]
    Path(args.output).write_text("\n".join(md))


if __name__ == "__main__":
    sys.exit(main())

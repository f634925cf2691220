#!/usr/bin/python3
"""Per-frame cost against problem size from a Google Benchmark JSON file, with fitted exponents.

    bench_scaling.py BENCH.json OUT.png [--x COUNTER] [--time cpu|real] [--extra COUNTER]

BENCH.json is what a benchmark writes with `--benchmark_out=BENCH.json --benchmark_out_format=json`
(for instance build/bench/bench_localmaps, docs/localmaps.md sec. 9). Every benchmark entry
(aggregates such as _mean/_median are skipped) is put in the series named by its label
(`SetLabel`, or the benchmark's family name without arguments when it has no label); its x value
is the counter given by --x for that series, by default the first of `closed_maps`, `features`,
`state_dim` that the entry has. Each series with at least two distinct x values gets the
least-squares line of log(time) on log(x), whose slope is the growth exponent: the cost grows as
x^exponent. The plot is log-log, one panel per x counter, and the exponents are also printed, one
line per series: `series<TAB>x counter<TAB>points<TAB>exponent`. `--extra COUNTER` adds, for
each entry that has that counter, a series `<label>_<COUNTER>` whose time is the counter's value
in microseconds (bench_localmaps' `local_us`, the local filter's share of each frame).

Exit codes: 0 written, 1 failure while drawing, 2 bad input (the message names the file and what
was expected). The PNG is drawn to a temporary name and renamed when complete.

Needs numpy and matplotlib (Agg backend); call it with /usr/bin/python3.
"""

import json
import math
import os
import sys

EXIT_OK, EXIT_FAILURE, EXIT_BAD_INPUT = 0, 1, 2
DEFAULT_X = ("closed_maps", "features", "state_dim")
TIME_UNITS = {"ns": 1e-3, "us": 1.0, "ms": 1e3, "s": 1e6}


class BadInput(Exception):
    pass


def read_series(path, x_counter=None, time_kind="cpu", extra=None):
    """{series: (x counter, [(x, time_us)])} from a Google Benchmark JSON file."""
    try:
        with open(path, encoding="utf-8") as f:
            doc = json.load(f)
    except OSError as e:
        raise BadInput(f"{path}: cannot read: {e.strerror}")
    except json.JSONDecodeError as e:
        raise BadInput(f"{path}: line {e.lineno}: not JSON ({e.msg})")
    if not isinstance(doc, dict) or not isinstance(doc.get("benchmarks"), list):
        raise BadInput(f"{path}: expected a Google Benchmark JSON object with a 'benchmarks' list")
    key = "cpu_time" if time_kind == "cpu" else "real_time"
    series = {}
    for i, b in enumerate(doc["benchmarks"]):
        where = f"{path}: benchmarks[{i}]"
        if not isinstance(b, dict) or "name" not in b:
            raise BadInput(f"{where}: expected an object with a 'name'")
        if b.get("run_type") == "aggregate" or b.get("error_occurred"):
            continue
        name = b.get("label") or str(b["name"]).split("/")[0]
        candidates = [x_counter] if x_counter else [c for c in DEFAULT_X if c in b]
        if not candidates or candidates[0] not in b:
            raise BadInput(f"{where} ({b['name']}): no counter "
                           f"{x_counter if x_counter else ' or '.join(DEFAULT_X)} for the x axis")
        xc = candidates[0]
        unit = b.get("time_unit", "ns")
        if unit not in TIME_UNITS:
            raise BadInput(f"{where}: unknown time_unit '{unit}' (expected one of {', '.join(TIME_UNITS)})")
        try:
            x = float(b[xc])
            t = float(b[key]) * TIME_UNITS[unit]
        except (KeyError, TypeError, ValueError):
            raise BadInput(f"{where}: expected numbers in '{xc}' and '{key}'")
        if not (x > 0 and t > 0 and math.isfinite(x) and math.isfinite(t)):
            raise BadInput(f"{where}: '{xc}' = {x} and '{key}' = {t}: both must be positive for a log-log fit")
        points = [(name, t)]
        if extra and extra in b:
            try:
                te = float(b[extra])
            except (TypeError, ValueError):
                raise BadInput(f"{where}: expected a number in '{extra}'")
            if not (te > 0 and math.isfinite(te)):
                raise BadInput(f"{where}: '{extra}' = {te}: must be positive for a log-log fit")
            points.append((f"{name}_{extra}", te))
        for sname, value in points:
            prev = series.setdefault(sname, (xc, []))
            if prev[0] != xc:
                raise BadInput(f"{where}: series '{sname}' mixes x counters '{prev[0]}' and '{xc}'")
            prev[1].append((x, value))
    if not series:
        raise BadInput(f"{path}: no benchmark entries to plot")
    return series


def exponent(points):
    """Least-squares slope of log t on log x, or None with fewer than two distinct x."""
    xs = [math.log(x) for x, _ in points]
    ys = [math.log(t) for _, t in points]
    n = len(xs)
    mx, my = sum(xs) / n, sum(ys) / n
    sxx = sum((a - mx) ** 2 for a in xs)
    if sxx <= 0:
        return None
    return sum((a - mx) * (b - my) for a, b in zip(xs, ys)) / sxx


def draw(series, out, time_kind):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    panels = sorted({xc for xc, _ in series.values()})
    fig, axes = plt.subplots(1, len(panels), figsize=(5.5 * len(panels), 4.2), squeeze=False)
    for ax, xc in zip(axes[0], panels):
        for name in sorted(series):
            sxc, pts = series[name]
            if sxc != xc:
                continue
            pts = sorted(pts)
            e = exponent(pts)
            label = name if e is None else f"{name} (exponent {e:.2f})"
            ax.loglog([p[0] for p in pts], [p[1] for p in pts], "o-", label=label)
        ax.set_xlabel(xc.replace("_", " "))
        ax.set_ylabel(f"{time_kind.upper()} time per iteration [us]")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    tmp = out + ".tmp.png"
    fig.savefig(tmp, dpi=110)
    plt.close(fig)
    os.replace(tmp, out)


def main(argv):
    args = list(argv)
    x_counter, time_kind, extra = None, "cpu", None
    for flag in ("--x", "--time", "--extra"):
        if flag in args:
            i = args.index(flag)
            if i + 1 >= len(args):
                print(f"bench_scaling.py: {flag} needs a value", file=sys.stderr)
                return EXIT_BAD_INPUT
            if flag == "--x":
                x_counter = args[i + 1]
            elif flag == "--time":
                time_kind = args[i + 1]
            else:
                extra = args[i + 1]
            del args[i:i + 2]
    if time_kind not in ("cpu", "real"):
        print(f"bench_scaling.py: --time {time_kind}: expected cpu or real", file=sys.stderr)
        return EXIT_BAD_INPUT
    if len(args) != 2:
        print(__doc__.strip().splitlines()[2].strip(), file=sys.stderr)
        return EXIT_BAD_INPUT
    src, out = args
    try:
        series = read_series(src, x_counter, time_kind, extra)
    except BadInput as e:
        print(f"bench_scaling.py: {e}", file=sys.stderr)
        return EXIT_BAD_INPUT
    for name in sorted(series):
        xc, pts = series[name]
        e = exponent(pts)
        print(f"{name}\t{xc}\t{len(pts)}\t{'n/a' if e is None else f'{e:.4f}'}")
    try:
        draw(series, out, time_kind)
    except Exception as e:  # drawing or writing failed: no PNG left behind
        print(f"bench_scaling.py: {out}: cannot draw: {e}", file=sys.stderr)
        try:
            os.remove(out + ".tmp.png")
        except OSError:
            pass
        return EXIT_FAILURE
    return EXIT_OK


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

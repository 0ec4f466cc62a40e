"""Command line: ``python -m model simulate ...``, ``python -m model modes ...`` and ``python -m model study spec.toml --out results.parquet``."""

from __future__ import annotations

import argparse
import csv
import json
import sys
from typing import Sequence

import numpy as np

from .parameters import TruckParameters
from .csv_format import format_rows
from .road import Bump, RandomRoad, axle_positions, load_road_csv, time_grid
from .nonlinear import simulate_nonlinear
from .solver import simulate
from .system import build_model
from .variants import VARIANT_NAMES


def _parse_sets(items: Sequence[str]) -> dict[str, float]:
    out = {}
    for item in items:
        name, sep, value = item.partition("=")
        if not sep:
            raise ValueError(f"--set expects NAME=VALUE, got {item!r}")
        try:
            out[name.strip()] = float(value)
        except ValueError:
            raise ValueError(f"--set {name}: {value!r} is not a number") from None
    return out


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m model", description="Half-truck ride models (Tatra T810).")
    sub = parser.add_subparsers(dest="command", required=True)

    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--variant", choices=VARIANT_NAMES, default="9dof")
    common.add_argument("--set", action="append", default=[], metavar="NAME=VALUE", help="override a parameter (SI units)")

    sim = sub.add_parser("simulate", parents=[common], help="time response to a bump or a road CSV, written as CSV")
    sim.add_argument("--speed", type=float, default=5.0, help="m/s")
    sim.add_argument("--bump-height", type=float, default=0.1, help="m")
    sim.add_argument("--ramp-length", type=float, default=1.0, help="m")
    sim.add_argument("--plateau-length", type=float, default=1.0, help="m")
    sim.add_argument("--start-time", type=float, default=1.0, help="s, when axle 1 meets the bump")
    sim.add_argument("--road-csv", help="road file instead of the bump (time,u1,u2,u3 or distance,height)")
    sim.add_argument("--iso-class", help="random ISO 8608 road of this class (A..H) instead of the bump")
    sim.add_argument("--seed", type=int, default=1, help="random road: seed of the profile")
    sim.add_argument("--duration", type=float, default=25.0, help="s")
    sim.add_argument("--dt", type=float, default=0.001, help="s")
    sim.add_argument("--nonlinear", action="store_true",
                     help="leaf and pivot friction, bump stops and tire lift-off (simulate_nonlinear)")
    sim.add_argument("--outputs", help="comma-separated output names (default: all)")
    sim.add_argument("--out", default="-", help="CSV file (default stdout)")
    sim.add_argument("--json", metavar="FILE", help="write metadata (parameters, variant, units) as JSON")

    modes = sub.add_parser("modes", parents=[common], help="print the mode table")
    modes.add_argument("--undamped", action="store_true", help="also list undamped natural frequencies")

    study = sub.add_parser("study", help="run a design study (a TOML spec) and write its table (Parquet or CSV)")
    study.add_argument("spec", help="study file, e.g. examples/study_beam.toml")
    study.add_argument("--out", required=True, help="results file: .parquet, or .csv (+ a .json with the study and analysis); "
                       "or a directory: a Parquet dataset the workers write chunk by chunk (a second run resumes it)")
    where = study.add_mutually_exclusive_group()
    where.add_argument("--scheduler", metavar="ADDRESS", help="run the chunks on this Dask scheduler (tcp://host:8786)")
    where.add_argument("--workers", type=int, metavar="N", help="run the chunks on a local Dask cluster of N workers")
    study.add_argument("--chunk-size", type=int, default=2000, help="designs per chunk (default 2000)")
    return parser


def _road(args, t):
    """The road object the arguments describe (one of model.road's kinds)."""
    if args.road_csv and args.iso_class:
        raise ValueError("give either --road-csv or --iso-class, not both")
    if args.road_csv:
        return load_road_csv(args.road_csv)
    if args.iso_class:
        # long enough for the whole run, with the rear axle on the profile at t = 0
        return RandomRoad(args.iso_class, args.seed, length=args.speed * float(t[-1]) + 40.0)
    return Bump(args.bump_height, args.ramp_length, args.plateau_length, start=args.speed * args.start_time)


def _simulate(args) -> int:
    p = TruckParameters(**_parse_sets(args.set))
    m = build_model(p, args.variant)
    t = time_grid(args.duration, args.dt)
    u = _road(args, t).inputs(t, args.speed, axle_positions(p))
    r = simulate_nonlinear(m, t, u) if args.nonlinear else simulate(m, t, u)
    names = list(r) if not args.outputs else [n.strip() for n in args.outputs.split(",")]
    data = np.column_stack([t, r.outputs(names)])
    fh = sys.stdout if args.out == "-" else open(args.out, "w", newline="")
    try:
        csv.writer(fh, lineterminator="\n").writerow(["t"] + names)
        fh.write(format_rows(data, digits=9).decode("ascii"))
    finally:
        if fh is not sys.stdout:
            fh.close()
    if args.json:
        meta = {
            "variant": args.variant,
            "model": "nonlinear" if args.nonlinear else "linear",
            "parameters": p.values(),
            "units": {"t": "s", **{n: r.units[n] for n in names}},
            "road": {"csv": args.road_csv} if args.road_csv else {"iso_class": args.iso_class, "seed": args.seed} if args.iso_class else {
                "bump_height_m": args.bump_height, "ramp_length_m": args.ramp_length,
                "plateau_length_m": args.plateau_length, "start_time_s": args.start_time,
            },
            "speed_mps": args.speed,
            "dt_s": args.dt,
            "duration_s": args.duration,
        }
        with open(args.json, "w") as fh:
            json.dump(meta, fh, indent=2)
    return 0


def _modes(args) -> int:
    p = TruckParameters(**_parse_sets(args.set))
    md = build_model(p, args.variant).modes()
    print(f"{args.variant}: modes")
    print(f"{'#':>3}  {'kind':<12}{'f [Hz]':>9}{'zeta':>8}  label")
    for i, row in enumerate(md.table(), start=1):
        print(f"{i:>3}  {row['kind']:<12}{row['frequency_hz']:>9.3f}{row['damping_ratio']:>8.3f}  {row['label']}")
    if args.undamped:
        print("\nundamped natural frequencies")
        for f, lab in zip(md.undamped_frequency_hz, md.undamped_labels):
            print(f"     {f:>9.3f} Hz  {lab}")
    return 0


def _study(args) -> int:
    from .study import load_study
    from .study_run import run_study, write_results

    study = load_study(args.spec)
    if args.workers is not None and not 1 <= args.workers <= 512:
        raise ValueError(f"--workers must be in [1, 512]; got {args.workers}")
    dataset = not args.out.endswith((".parquet", ".csv"))
    done = run_study(study, scheduler=args.scheduler, workers=args.workers, chunk_size=args.chunk_size,
                     progress=lambda k, n: print(f"\rchunk {k}/{n}", end="", file=sys.stderr, flush=True),
                     out=args.out if dataset else None)
    print(file=sys.stderr)
    if dataset:
        counts = done.results.attrs["dataset"]
        rows, failed = counts["rows"], counts["errors"]
        print(f"{rows} rows ({study.method}, {len(study.variants)} variant(s)) in the dataset {args.out}: chunks written "
              f"{counts['written']}, already there {counts['skipped']}; {failed} designs not evaluated")
    else:
        write_results(done, args.out)
        rows, failed = len(done.results), int((done.results["error"] != "").sum())
        print(f"{rows} rows ({study.method}, {len(study.variants)} variant(s)) written to {args.out}; {failed} designs not evaluated")
    if done.summary is not None:
        print(done.summary.to_string(index=False, max_rows=40))
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point; returns the exit code (2 and a message for bad input)."""
    args = _parser().parse_args(argv)
    commands = {"simulate": _simulate, "modes": _modes, "study": _study}
    try:
        return commands[args.command](args)
    except ValueError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2

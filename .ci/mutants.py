"""Mutation check: plausible one-line model bugs, each applied to a copy of the project, must fail a test.

Run: ``make mutants`` (or ``python .ci/mutants.py [--only ID ...] [--list]``).  Not part of ``.ci/run``;
run it before you stop when you change a model module.

Each mutant is one exact, unique text replacement in one file, with the test files that own that
physics.  The project (the files git knows, as they are in the working tree) is copied to a temporary
directory once; each mutant is applied there, its test files are run with ``pytest -x`` against the
copy (PYTHONPATH puts the copy's ``model`` ahead of the editable install), and the file is restored.
A baseline run of every owning file on the unmutated copy comes first: a mutant is only "caught" if the
same tests pass without it.  The exit status is 1 when a mutant survives or the baseline fails.
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


@dataclass(frozen=True)
class Mutant:
    id: str
    path: str
    old: str
    new: str
    tests: tuple[str, ...]
    bug: str


MUTANTS = (
    Mutant("tire-rate-sign", "model/assembly.py",
           "C_u[..., element.road] += np.asarray(c)[..., None] * J", "C_u[..., element.road] -= np.asarray(c)[..., None] * J",
           ("tests/test_model_response.py", "tests/test_model_matrices.py"), "the tire damper's road input with its sign flipped"),
    Mutant("tire-stiffness", "model/assembly.py",
           "k, c = _value(values, element.k), _value(values, element.c)", "k, c = 1.01 * _value(values, element.k), _value(values, element.c)",
           ("tests/test_model_matrices.py",), "the tire stiffness x 1.01"),
    Mutant("body-lever-sign", "model/elements.py",
           "lever = values[cg] - position(self.at, values)", "lever = position(self.at, values) - values[cg]",
           ("tests/test_model_matrices.py",), "a body point's pitch lever with its sign flipped"),
    Mutant("state-space-input", "model/system.py",
           "Minv @ (m.K_u - m.C @ Minv_C_u)", "Minv @ (m.K_u + m.C @ Minv_C_u)",
           ("tests/test_model_response.py",), "the state-space input matrix with the road-rate correction's sign flipped"),
    Mutant("wk-f5", "model/weighting.py",
           "0.63, 2.37, 0.91, 3.35", "0.63, 2.36, 0.91, 3.35",
           ("tests/test_comfort.py",), "the Wk constant f5 2.37 -> 2.36 Hz"),
    Mutant("gaussian-vdv", "model/stochastic.py",
           "a_w * (3.0 * duration) ** 0.25", "a_w * (3.3 * duration) ** 0.25",
           ("tests/test_stochastic.py",), "the Gaussian VDV factor 3 -> 3.3 (VDV +2.4 %)"),
    Mutant("iso8608-classes", "model/roughness.py",
           "16e-6 * 4.0**i", "16e-6 * 4.1**i",
           ("tests/test_roughness.py",), "the ISO 8608 classes' Gd(n0) growing x 4.1 per class, not x 4"),
    Mutant("golden-car-ks", "model/iri.py",
           '"k_s": 63.3', '"k_s": 63.0',
           ("tests/test_iri.py",), "the Golden Car's suspension stiffness k_s 63.3 -> 63.0"),
    Mutant("modal-damping", "model/modal.py",
           "damping_ratio=-lam_osc.real / np.abs(lam_osc)", "damping_ratio=-lam_osc.real / lam_osc.imag",
           ("tests/test_model_matrices.py", "tests/test_metrics.py"), "the damping ratio as -Re(λ)/Im(λ), not -Re(λ)/|λ|"),
    Mutant("tandem-mean-load", "model/loads.py",
           "s_bar = 0.5 * (S[1] + S[2])", "s_bar = 0.5 * (S[0] + S[2])",
           ("tests/test_loads.py",), "the tandem's mean static load taken over axles 1 and 3"),
    Mutant("bump-stop-gap", "model/_nonlinear_laws.py",
           "return p0 * (s - p1), p0, 0.0", "return p0 * s, p0, 0.0",
           ("tests/test_nonlinear.py",), "the compression bump stop's force from zero deflection, not from its gap"),
    Mutant("dahl-length", "model/_nonlinear_laws.py",
           "e = math.exp(-abs(d) * inv_beta)", "e = math.exp(-0.5 * abs(d) * inv_beta)",
           ("tests/test_nonlinear.py",), "the Dahl friction's transition length 2β, not β"),
)


def _copy_project(dest: Path) -> None:
    files = subprocess.run(["git", "ls-files", "--cached", "--others", "--exclude-standard", "-z"],
                           cwd=ROOT, check=True, capture_output=True).stdout.decode().split("\0")
    for name in filter(None, files):
        source = ROOT / name
        if source.is_file():
            (dest / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(source, dest / name)


def _pytest(copy: Path, tests: tuple[str, ...], env: dict[str, str], first_failure: bool) -> tuple[int, str]:
    command = [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", *(["-x"] if first_failure else []), *tests]
    run = subprocess.run(command, cwd=copy, env=env, capture_output=True, text=True)
    return run.returncode, run.stdout + run.stderr


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", nargs="+", metavar="ID", help="run these mutants only")
    parser.add_argument("--list", action="store_true", help="list the mutants and stop")
    args = parser.parse_args()
    mutants = [m for m in MUTANTS if not args.only or m.id in args.only]
    if args.list or not mutants:
        for m in MUTANTS:
            print(f"{m.id:18} {m.path:28} {m.bug}")
        return 0 if mutants or args.list else 2

    with tempfile.TemporaryDirectory(prefix="tandem-mutants-") as tmp:
        copy = Path(tmp)
        _copy_project(copy)
        env = {**os.environ, "PYTHONPATH": str(copy), "PYTHONDONTWRITEBYTECODE": "1", "NUMBA_CACHE_DIR": str(copy / ".numba" / "baseline")}
        where = subprocess.run([sys.executable, "-c", "import model; print(model.__file__)"],
                               cwd=copy, env=env, check=True, capture_output=True, text=True).stdout.strip()
        if not Path(where).resolve().is_relative_to(copy.resolve()):
            print(f"the copy's tests would import {where}, not the copy's model: stopping")
            return 1
        for m in mutants:  # every mutation must apply exactly once, before anything runs
            count = (copy / m.path).read_text(encoding="utf-8").count(m.old)
            if count != 1:
                print(f"{m.id}: the text to mutate occurs {count} times in {m.path}, not once: update MUTANTS")
                return 1

        owners = tuple(sorted({t for m in mutants for t in m.tests}))
        start = time.perf_counter()
        code, output = _pytest(copy, owners, env, first_failure=False)
        print(f"baseline: {len(owners)} test files, {'pass' if code == 0 else 'FAIL'} ({time.perf_counter() - start:.0f} s)")
        if code != 0:
            print(output[-3000:])
            return 1

        survivors = []
        for m in mutants:
            target = copy / m.path
            original = target.read_text(encoding="utf-8")
            target.write_text(original.replace(m.old, m.new), encoding="utf-8")
            start = time.perf_counter()
            # numba's cache keys a kernel on its own file: a mutated law inlined into it would be served stale
            mutant_env = {**env, "NUMBA_CACHE_DIR": str(copy / ".numba" / m.id)}
            try:
                code, output = _pytest(copy, m.tests, mutant_env, first_failure=True)
            finally:
                target.write_text(original, encoding="utf-8")
            failed = re.findall(r"^(?:FAILED|ERROR) (.+?)(?: - .*)?$", output, flags=re.MULTILINE)
            verdict = f"caught by {failed[0]}" if code != 0 and failed else ("SURVIVED" if code == 0 else f"pytest exit {code}")
            if code == 0:
                survivors.append(m)
            print(f"{m.id:18} {m.bug}: {verdict} ({time.perf_counter() - start:.0f} s)", flush=True)

    print(f"\n{len(mutants) - len(survivors)} of {len(mutants)} mutants caught" +
          (f"; surviving: {', '.join(m.id for m in survivors)}" if survivors else ""))
    return 1 if survivors else 0


if __name__ == "__main__":
    sys.exit(main())

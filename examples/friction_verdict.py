"""Does the walking beam help, with friction?  P(9dof better than 8dof) over the plausible trucks, linear and with friction.

Run: ``python examples/friction_verdict.py [--samples 4000] [--workers 2]``  (prints the Markdown table of
docs/studies.md; about 6 minutes on 2 cores).

A Monte Carlo on ISO 8608 class C at 5, 10, 15 and 25 m/s: the 16 estimates of
``examples/study_uncertainty.toml`` and the four friction parameters (F_f,
beta_f, T_piv, th_piv) drawn uniformly from their plausible ranges, the same
trucks for both models (seed 1).  ``model="linear"`` ignores the friction
parameters; ``model="friction"`` linearizes the leaf-spring and pivot friction
by Gaussian closure (docs/nonlinear.md).  Each cell is P(walking beam better)
± its standard error, over the designs both models evaluated.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from model import Study, StudyParameter, run_study  # noqa: E402

ESTIMATES = ("m_ch", "I_ch", "m_w2", "m_w3", "k_Ls", "c_Ls", "c_piv", "k_s2", "k_s3", "c_s2", "c_s3",
             "k_t2", "k_t3", "c_t2", "c_t3", "l_Ls")
FRICTION = ("F_f", "beta_f", "T_piv", "th_piv")
METRICS = {"a_w": "seat a_w", "road_stress": "road stress", "rear_wear": "tandem wear", "dlc_max": "worst DLC",
           "lsc_dynamic": "load sharing"}
SPEEDS = (5.0, 10.0, 15.0, 25.0)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=4000)
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args(argv)
    print("| speed | model | " + " | ".join(METRICS.values()) + " |")
    print("|---|---|" + "---|" * len(METRICS))
    for speed in SPEEDS:
        for model in ("linear", "friction"):
            study = Study([StudyParameter(n) for n in (*ESTIMATES, *FRICTION)], method="monte_carlo", samples=args.samples,
                          seed=1, metrics=tuple(METRICS), road_class="C", speed=speed, model=model)
            summary = run_study(study, workers=args.workers).summary.set_index("metric")
            cells = [f"{summary.loc[m, 'p_b_better']:.2f} ± {summary.loc[m, 'p_b_better_se']:.2f}" for m in METRICS]
            print(f"| {speed:g} m/s | {model} | " + " | ".join(cells) + " |", flush=True)


if __name__ == "__main__":
    main()

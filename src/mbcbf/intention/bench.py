"""Benchmark of the intention estimator at run time (one CPU thread): ``python -m mbcbf.intention.bench``.

Prints the median and 90th percentile of (a) one LSTM-DNN evaluation R(Gamma) of a full window,
(b) one Predictor.push (buffer + model + switching law) and (c) one feature step of the run-time path
the node and the learned selector run (IntentionEstimator.odometry: features + push), for
the shipped model.
Target: median <= 0.5 ms per step.  Figures only; nothing is asserted.
"""
import argparse
import sys
import time
from typing import List, Optional

import numpy as np


def _times(fn, n: int, warmup: int = 50) -> np.ndarray:
    for _ in range(warmup):
        fn()
    out = np.empty(n)
    for i in range(n):
        t0 = time.perf_counter()
        fn()
        out[i] = time.perf_counter() - t0
    return out


def main(argv: Optional[List[str]] = None) -> int:
    from .. import Obstacle
    from .model import DEFAULT_MODEL, load_model
    from .predictor import Predictor
    from .runtime import IntentionEstimator

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--model", default=DEFAULT_MODEL)
    ap.add_argument("--n", type=int, default=2000, help="timed calls per figure")
    args = ap.parse_args(argv if argv is not None else [])  # called from mbcbf.bench without arguments
    model = load_model(args.model, threads=1)
    rng = np.random.default_rng(0)
    spread = np.where(np.isfinite(model.std), model.std, 0.0)  # dead features (std inf) stay at their mean
    window = rng.normal(size=(model.window, 12)) * spread + model.mean
    t_model = _times(lambda: model.rewards(window), args.n)
    pred = Predictor(model)
    obstacles = [Obstacle(3.0, 0.5, radius=0.6)]
    for _ in range(model.window):
        pred.push(rng.normal(size=12))
    last = pred.buffer[-1].copy()
    t_step = _times(lambda: pred.push(last), args.n)

    est = IntentionEstimator(model)
    est.command(0.0, [0.5, 0.1])
    est.obstacles(0.0, obstacles)
    clock = [0.0]

    def full_step():
        clock[0] += 1.0 / model.dataset.rate  # a feature step is due at every call
        est.odometry(clock[0], [0.0, 0.0, 0.0, 0.1], [0.5, 0.0, 0.0, 0.0])

    t_full = _times(full_step, args.n)
    for name, t in (("R(Gamma) (model only)", t_model), ("Predictor.push (buffer + model + law)", t_step),
                    ("IntentionEstimator.odometry (features + push)", t_full)):
        print(f"intention {name:46s} median {np.median(t) * 1e3:.3f} ms   p90 {np.percentile(t, 90) * 1e3:.3f} ms")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

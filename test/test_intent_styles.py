"""Driver-style families (mbcbf.intention.training.styles): seeded, held-out styles outside the population,
arrival-ended plan legs, and the pooled held-out-style row of the family report."""
import numpy as np
import pytest

from mbcbf.intention.config import DatasetConfig, TrainConfig
from mbcbf.intention.training.data_families import HELD_OUT, HELD_OUT_STYLES, family_case, family_names
from mbcbf.intention.training.dataset import WindowSet
from mbcbf.intention.training.pipeline import family_report
from mbcbf.intention.training.styles import HELD_OUT_STYLE, sample_style
from mbcbf.intention.training.train import train
from mbcbf.sim import run_episode
from mbcbf.sim.config import DriverParams
from mbcbf.sim.driver_styles import DriverStyle


def test_style_families_are_seeded_and_named():
    assert family_names("styles") == list(HELD_OUT_STYLES) and not set(HELD_OUT_STYLES) & set(HELD_OUT)
    a, b = family_case("population", 3, 7), family_case("population", 3, 7)
    assert a.name == b.name and a.name.startswith("population/")
    assert a.make_driver().style == b.make_driver().style and a.scenario == b.scenario
    styles = {family_case("population", i, 7).make_driver().style for i in range(8)}
    assert len(styles) == 8  # drawn per episode
    assert family_case("style-tapper", 5, 7).make_driver().style == HELD_OUT_STYLE["style-tapper"]


def test_held_out_styles_lie_outside_the_population():
    pop = [sample_style(np.random.default_rng(i)) for i in range(3000)]
    lo = {k: min(getattr(s, k) for s in pop) for k in ("delay", "speed", "label_lag", "w_pulse", "pause_rate")}
    hi = {k: max(getattr(s, k) for s in pop) for k in lo}
    tapper, hesitant, brisk = (HELD_OUT_STYLE[f] for f in HELD_OUT_STYLES)
    assert tapper.w_pulse > hi["w_pulse"] and tapper.delay > hi["delay"] and tapper.label_lag > hi["label_lag"]
    assert hesitant.delay > hi["delay"] and hesitant.speed < lo["speed"] and hesitant.label_lag < lo["label_lag"]
    assert hesitant.pause_rate > hi["pause_rate"]
    assert brisk.speed > hi["speed"] and brisk.arrival_ended
    assert {s.steering for s in pop} == {"pulse", "continuous"}
    assert 0.2 < np.mean([s.arrival_ended for s in pop]) < 0.4
    assert all(s.k_heading is None for s in pop + [HELD_OUT_STYLE[f] for f in HELD_OUT_STYLES])  # the default gain


def test_a_style_sets_its_steering_gain_and_refuses_a_bad_one():
    base = DriverParams(k_heading=2.5, speed=0.7)
    assert DriverStyle(k_heading=3.5).params(base).k_heading == 3.5
    assert DriverStyle().params(base).k_heading == 2.5  # None: the inner driver's own
    assert family_case("population", 3, 7).make_driver().inner.params.k_heading == DriverParams().k_heading
    for bad in (0.0, -1.0, float("nan")):
        with pytest.raises(ValueError, match="k_heading"):
            DriverStyle(k_heading=bad)


def test_arrival_ended_plan_legs_drive_more_legs_than_their_durations_allow():
    case = family_case("style-brisk", 4, 60000)  # a random plan of five legs
    driver = case.make_driver()
    run_episode(case.scenario, driver=driver, selector="oracle", seed=60004)
    assert driver.inner.arrival_dwell == pytest.approx(0.5)
    assert driver.inner.pad.index + 1 > len(driver.inner.legs)  # looped: legs ended at arrival
    timed = family_case("style-tapper", 4, 60000).make_driver()
    assert timed.inner.arrival_dwell is None


def test_family_report_pools_the_held_out_styles():
    rng = np.random.default_rng(0)
    names = ["population/a-1-s1", "style-tapper/b-1-s1", "style-brisk/c-1-s1", "fast/d-1-s1"]
    n = 40 * len(names)
    y = rng.integers(0, 3, size=n)
    X = rng.normal(scale=0.3, size=(n, 15, 12)) + (np.array([1.0, 0.0, -1.0])[y][:, None] *
                                                   np.linspace(0, 3, 15))[:, :, None]
    ws = WindowSet(X.astype(np.float32), y, np.arange(n) // 40, names)
    model, _ = train(ws, ws, training=TrainConfig(epochs=1, batch_size=64), dataset=DatasetConfig(), progress=False)
    table, accs = family_report(model, ws)
    assert "| style-tapper | yes (driver style) |" in table and "| population | no |" in table
    pred = model.net(__import__("torch").from_numpy(model.normalise(X.astype(np.float32)))).argmax(1).numpy()
    styles = np.isin(np.arange(n) // 40, [1, 2])
    assert accs["held-out styles (pooled)"] == pytest.approx(np.mean(pred[styles] == y[styles]))
    assert accs["held-out (pooled)"] == pytest.approx(np.mean(pred[np.arange(n) // 40 == 3] == y[n - 40:]))

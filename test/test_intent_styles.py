"""Driver-style families (mbcbf.intention.training.styles): seeded, held-out styles outside the shipped model's
population and never drawn by the configured one (config/intention.yaml population:), the population's ranges as
data (recorded and regenerated), arrival-ended plan legs, and the pooled held-out-style row of the family report."""
from dataclasses import replace

import numpy as np
import pytest

from mbcbf.intention.config import DatasetConfig, TrainConfig, load_config
from mbcbf.intention.population import LEGACY, PopulationConfig, population_of
from mbcbf.intention.training.data_families import HELD_OUT, HELD_OUT_STYLES, family_case, family_names
from mbcbf.intention.training.dataset import WindowSet
from mbcbf.intention.training.fingerprint import _case
from mbcbf.intention.training.pipeline import family_report
from mbcbf.intention.training.styles import (
    HELD_OUT_STYLE,
    nearest_held_out,
    outside_ranges,
    sample_style,
    style_distance,
)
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


# the populations measured in session 9 (docs/intention.md, "Population ranges as data"): WIDER (speed 0.4-1.0 as
# well; not shipped) and the configured one (the shipped model's)
WIDER = PopulationConfig(delay=(0.1, 0.5), speed=(0.4, 1.0), pause_rate=(0.03, 0.25), pause_length=(0.3, 1.2),
                         label_lag=(-0.6, 0.6), exclusion=0.3)
WIDENED = replace(WIDER, speed=(0.6, 0.9))


def test_the_configured_population_is_the_shipped_models():
    """config/intention.yaml's population: is the one the shipped model's population part was drawn from, so that
    `mbcbf intent dataset --source families --families population` (docs/intention.md) rebuilds its data."""
    from mbcbf.intention.model import load_model
    from mbcbf.intention.training.selector import DEFAULT_MODEL

    parts = load_model(DEFAULT_MODEL).meta["data_info"]["parts"]
    assert [population_of(p) for p in parts if p["source"] == "families"] == [load_config().population]


@pytest.mark.parametrize("pop", [LEGACY, WIDENED, WIDER], ids=["legacy", "widened", "wider"])
def test_the_population_never_draws_a_held_out_style(pop):
    """No draw within the exclusion of any held-out style (the distance written out here, brute force; LEGACY has
    none and needs none: every held-out style lies outside its ranges, test_held_out_styles_lie_outside_...)."""
    rng = np.random.default_rng(1)
    nearest = np.inf
    for _ in range(20000):
        s = sample_style(rng, pop)
        for held in HELD_OUT_STYLE.values():
            if (s.steering, s.pause_rate > 0, s.arrival_ended) != (held.steering, held.pause_rate > 0,
                                                                   held.arrival_ended):
                continue
            names = ["delay", "speed", "label_lag"] + (["pulse_period", "w_pulse"] if held.steering == "pulse" else
                                                       []) + (["pause_rate", "pause_length"] if held.pause_rate else
                                                              []) + (["dwell"] if held.arrival_ended else [])
            d2 = sum(((getattr(s, n) - getattr(held, n)) / (getattr(pop, n)[1] - getattr(pop, n)[0])) ** 2
                     for n in names)
            nearest = min(nearest, np.sqrt(d2))
    assert nearest >= pop.exclusion and (pop.exclusion == 0 or nearest < pop.exclusion + 0.2)  # close, not closer


def test_which_held_out_parameters_lie_inside_the_ranges():
    """As the styles module docstring and docs/intention.md say."""
    tapper, hesitant, brisk = (HELD_OUT_STYLE[f] for f in HELD_OUT_STYLES)
    assert load_config().population == WIDENED
    assert outside_ranges(tapper, WIDENED) == ["w_pulse"]
    assert outside_ranges(hesitant, WIDENED) == ["speed"] and outside_ranges(brisk, WIDENED) == ["speed"]
    assert outside_ranges(tapper, WIDER) == ["w_pulse"]
    assert outside_ranges(hesitant, WIDER) == [] and outside_ranges(brisk, WIDER) == []
    assert outside_ranges(tapper) == ["delay", "label_lag", "w_pulse"]  # LEGACY
    assert outside_ranges(hesitant) == ["delay", "speed", "label_lag", "pause_rate", "pause_length"]
    assert outside_ranges(brisk) == ["speed"]


def test_the_exclusion_redraws_a_held_out_style_and_refuses_ranges_that_hold_nothing_else():
    hesitant = HELD_OUT_STYLE["style-hesitant"]
    point = {n: (getattr(hesitant, n), getattr(hesitant, n)) for n in ("delay", "speed", "label_lag", "pause_rate",
                                                                        "pause_length")}
    only = PopulationConfig(p_pulse=0.0, p_pauses=1.0, p_arrival=0.0, **point)
    drawn = sample_style(np.random.default_rng(0), only)
    assert style_distance(drawn, hesitant, only) == 0.0 and nearest_held_out(drawn, only) == ("style-hesitant", 0.0)
    with pytest.raises(ValueError, match="exclusion"):
        sample_style(np.random.default_rng(0), replace(only, exclusion=0.1))
    near = replace(only, delay=(0.5, 0.6), exclusion=0.5)  # only delays > 0.55 are far enough from 0.5
    assert all(sample_style(np.random.default_rng(i), near).delay > 0.55 for i in range(50))


def test_style_distance_is_normalised_by_the_ranges_and_infinite_across_habits():
    pop = PopulationConfig(delay=(0.1, 0.5), speed=(0.4, 1.0))
    a, b = DriverStyle(delay=0.2, speed=0.5), DriverStyle(delay=0.4, speed=0.8, label_lag=0.3)
    want = np.sqrt((0.2 / 0.4) ** 2 + (0.3 / 0.6) ** 2 + (0.3 / 0.6) ** 2)
    assert style_distance(a, b, pop) == pytest.approx(want) and style_distance(b, a, pop) == pytest.approx(want)
    assert style_distance(a, replace(a, steering="pulse"), pop) == np.inf
    assert style_distance(a, replace(a, pause_rate=0.1), pop) == np.inf
    assert style_distance(a, replace(a, arrival_ended=True), pop) == np.inf


def test_a_population_part_regenerates_from_its_recorded_ranges():
    wide = PopulationConfig(delay=(0.45, 0.5), speed=(0.4, 0.45))
    part = {"source": "families", "families": ["population"], "population": wide.to_dict(),
            "config": {"names": "population", "episodes": 4, "seed": 2000, "duration": 15.0}}
    case, seed, _ = _case({"parts": [part]}, "population/plan-2-s2002")
    style = case.make_driver().style
    assert seed == 2002 and 0.45 <= style.delay <= 0.5 and 0.4 <= style.speed <= 0.45
    assert population_of({}) == LEGACY and population_of(part) == wide
    old, _, _ = _case({"parts": [dict(part, population=None)]}, "population/plan-2-s2002")
    assert old.make_driver().style == family_case("population", 2, 2000).make_driver().style


@pytest.mark.parametrize("bad, match", [({"delay": (0.5, 0.1)}, "delay"), ({"speed": (0.0, 1.0)}, "speed"),
                                        ({"p_pulse": 1.5}, "p_pulse"), ({"exclusion": -0.1}, "exclusion"),
                                        ({"dwell": (1.0,)}, "dwell"), ({"noise": (0.5, float("nan"))}, "noise")])
def test_a_bad_population_is_refused_by_name(bad, match):
    with pytest.raises(ValueError, match=match):
        PopulationConfig(**bad)
    with pytest.raises(ValueError, match="unknown PopulationConfig"):
        PopulationConfig.from_dict({"delays": [0.1, 0.2]})

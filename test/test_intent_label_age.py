"""Accuracy by the time since the window's label last changed (mbcbf.intention.training.pipeline.label_age_report,
printed by `mbcbf intent eval` and written to the card's sections): errors right after a press against errors in
steady driving."""
import os
import shutil

import numpy as np
import pytest

from mbcbf.cli import main
from mbcbf.intention.model import load_model
from mbcbf.intention.training.dataset import make_windows
from mbcbf.intention.training.pipeline import label_age, label_age_report, load_config
from mbcbf.intention.training.selector import DEFAULT_MODEL
from mbcbf.intention.training.simdata import family_episodes


def test_label_age_counts_from_each_change_per_episode():
    y = np.array([0, 0, 1, 1, 1, 2, 0, 0, 0])
    ep = np.array([0, 0, 0, 0, 0, 0, 1, 1, 1])  # a new episode restarts the count at its start
    np.testing.assert_allclose(label_age(y, ep, 0.1), [0.0, 0.1, 0.0, 0.1, 0.2, 0.0, 0.0, 0.1, 0.2])


def test_the_report_tells_errors_after_a_press_from_steady_ones():
    """Labels change every 4 s (10 Hz windows); the predictions are wrong for the first 0.5 s after each change
    only: the first row scores 0 %, every later one 100 %."""
    step, y = 0.1, np.repeat([0, 1, 2, 0, 1], 40)
    age = label_age(y, np.zeros(len(y), int), step)
    pred = np.where(age < 0.5 - 1e-9, (y + 1) % 3, y)
    text = label_age_report(y, pred, np.zeros(len(y), int), step)
    rows = {line.split("|")[1].strip(): line for line in text.splitlines()[2:]}
    assert set(rows) == {"0-0.5 s", "0.5-1 s", "1-1.5 s", "1.5-2.5 s", ">= 2.5 s"}
    assert "| 25 | 12.5 % | 0.00 % |" in rows["0-0.5 s"]
    assert rows["0.5-1 s"].endswith("| 100.00 % |") and "| 75 |" in rows[">= 2.5 s"]
    assert sum(int(r.split("|")[2]) for r in rows.values()) == len(y)


@pytest.mark.skipif(not os.path.isfile(DEFAULT_MODEL), reason="no shipped model")
def test_intent_eval_prints_it_and_writes_it_to_the_card(tmp_path, capsys):
    model, cfg = load_model(DEFAULT_MODEL), load_config()
    eps = family_episodes(["style-hesitant"], 1, 50000, model.dataset, model.features, duration=8.0,
                          population=cfg.population)
    ws = make_windows(eps, model.dataset)
    ws.info = {"source": "families", "families": ["style-hesitant"]}
    ws.save(str(tmp_path / "w.npz"))
    card = tmp_path / "card.md"
    shutil.copy(os.path.splitext(DEFAULT_MODEL)[0] + ".md", card)
    capsys.readouterr()
    assert main(["intent", "eval", "--model", DEFAULT_MODEL, "--data", str(tmp_path / "w.npz"), "--card",
                 str(card)]) == 0
    out = capsys.readouterr().out
    assert "Accuracy by the time since the label changed" in out and "| >= 2.5 s |" in out
    text = card.read_text()
    section = text[text.index("## Accuracy by held-out driver style"):]
    assert "Accuracy by the time since the window's label last changed" in section and "| 0-0.5 s |" in section


def test_a_card_section_is_replaced_where_it_stands():
    from mbcbf.intention.training.pipeline import card_with_section

    card = "# card\n\n## A\n\nold a\n\n## B\n\nb\n"
    assert card_with_section(card, "## A", "new a") == "# card\n\n## A\n\nnew a\n\n## B\n\nb\n"
    assert card_with_section(card, "## B", "new b\n") == "# card\n\n## A\n\nold a\n\n## B\n\nnew b\n"
    assert card_with_section(card, "## C", "c") == card + "\n## C\n\nc\n"

"""Stop and fallback reasons as enums (issue 21, item 7): mbcbf.reasons is the one place that names them.

The values are the strings that logs, bags, episode files and SafetyStatus carried before the enums, so they
must not change; every producer and reader uses the members, which the source-tree checks below enforce.
"""
import ast
import json
import os
import re

import numpy as np
import pytest

from mbcbf.reasons import FALLBACKS, Fallback, StopReason, Unblock, qp_status_text

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
REASONS = os.path.join(ROOT, "src", "mbcbf", "reasons.py")
STOPS = {"NONE": "", "NO_ODOMETRY": "no_odometry", "STALE_ODOMETRY": "stale_odometry",
         "STALE_OBSTACLES": "stale_obstacles", "FILTER_ERROR": "filter_error"}
RULES = {"NONE": "", "NO_OBSTACLES": "no_obstacles", "OTHER_BACKUP": "other_backup", "BACKUP_INPUT": "backup_input",
         "RECOVER": "recover", "BEST_FLOW": "best_flow"}
MEMBERS = list(StopReason) + list(Fallback)


def test_the_values_are_the_names_logs_and_bags_carry():
    assert {m.name: m.value for m in StopReason} == STOPS
    assert {m.name: m.value for m in Fallback} == RULES
    assert FALLBACKS == (Fallback.OTHER_BACKUP, Fallback.BACKUP_INPUT, Fallback.RECOVER, Fallback.BEST_FLOW)


@pytest.mark.parametrize("member", MEMBERS, ids=str)
def test_a_member_is_its_string(member):
    value = member.value
    assert member == value and isinstance(member, str) and type(value) is str
    assert str(member) == value and f"{member}" == value
    assert format(member, "") == value and "{}".format(member) == value  # noqa: UP032
    assert json.dumps({"r": member}) == json.dumps({"r": value})
    assert bool(member) is (member.name != "NONE")  # NONE ("") is the one falsy member
    assert type(member)(value) is member
    assert np.array([member]).astype(str)[0] == value and np.asarray([member], dtype=object).astype(str)[0] == value


def test_every_member_is_documented():
    """Each member assignment in reasons.py is followed by its docstring (what triggers it, what u is)."""
    tree = ast.parse(open(REASONS).read())
    enums = ("StopReason", "Fallback", "Unblock")
    for cls in (n for n in tree.body if isinstance(n, ast.ClassDef) and n.name in enums):
        body = cls.body
        names = [b.targets[0].id for b in body if isinstance(b, ast.Assign)]
        assert set(names) == set(type_members(cls.name)), cls.name
        for i, stmt in enumerate(body):
            if isinstance(stmt, ast.Assign):
                doc = body[i + 1] if i + 1 < len(body) else None
                assert isinstance(doc, ast.Expr) and isinstance(doc.value, ast.Constant), stmt.targets[0].id
                assert len(doc.value.value.split()) >= 8, stmt.targets[0].id


def type_members(name):
    return [m.name for m in {"StopReason": StopReason, "Fallback": Fallback, "Unblock": Unblock}[name]]


# ------------------------------------------------------------------ the wire forms
@pytest.mark.parametrize("reason", [r for r in StopReason if r], ids=str)
def test_stop_text_parses_back(reason):
    assert reason.text() == reason.value and StopReason.parse(reason.text()) == (reason, "")
    text = reason.text("/obstacle_tracker silent for more than 1 s: really")
    assert text == f"{reason.value}: /obstacle_tracker silent for more than 1 s: really"
    assert StopReason.parse(text) == (reason, "/obstacle_tracker silent for more than 1 s: really")


def test_the_filter_running_is_the_empty_stop_reason():
    assert StopReason.NONE.text("ignored") == "" and StopReason.parse("") == (StopReason.NONE, "")


@pytest.mark.parametrize("text", ["best_flow", "bogus", "no odometry", ": detail", "STALE_ODOMETRY"])
def test_a_text_that_names_no_stop_reason_is_refused(text):
    with pytest.raises(ValueError, match="not a stop reason"):
        StopReason.parse(text)


def test_fallbacks_proper_are_the_requested_backup_not_used_as_asked():
    assert [f for f in Fallback if f.is_fallback] == list(FALLBACKS)
    assert not Fallback.NONE.is_fallback and not Fallback.NO_OBSTACLES.is_fallback
    marks = np.isin(np.array([Fallback.NONE, Fallback.BEST_FLOW, Fallback.NO_OBSTACLES, Fallback.OTHER_BACKUP]),
                    [f.value for f in FALLBACKS])
    assert marks.tolist() == [False, True, False, True]


@pytest.mark.parametrize("fallback, status, text", [
    (Fallback.NONE, "solved", "solved"),
    (Fallback.NONE, "solved+polished", "solved+polished"),
    (Fallback.NO_OBSTACLES, "unconstrained", "no_obstacles: unconstrained"),
    (Fallback.OTHER_BACKUP, "solved", "other_backup: solved"),
    (Fallback.BACKUP_INPUT, "backup_input", "backup_input"),
    (Fallback.RECOVER, "solved+polished", "recover: solved+polished"),
    (Fallback.BEST_FLOW, "best_flow", "best_flow"),
    ("", "box", "box"),  # the plain strings of older callers are members too
])
def test_qp_status_names_the_rule_and_reads_back(fallback, status, text):
    assert qp_status_text(fallback, status) == text and type(qp_status_text(fallback, status)) is str
    assert Fallback.from_status(text) is Fallback(fallback)


def test_an_unknown_qp_status_reads_as_no_fallback():
    assert Fallback.from_status("maximum iterations reached") is Fallback.NONE
    assert Fallback.from_status("") is Fallback.NONE
    with pytest.raises(ValueError):
        qp_status_text("bogus", "solved")


# ------------------------------------------------------------------ the source tree uses the members
def _source_files():
    for top in ("src", "nodes", "scripts", "test"):
        for root, _, files in os.walk(os.path.join(ROOT, top)):
            for f in files:
                path = os.path.join(root, f)
                if path in (REASONS, os.path.abspath(__file__)) or f.endswith((".pyc", ".pt", ".npz", ".bag")):
                    continue
                if f.endswith((".py", ".test", ".sh", ".launch", ".yaml")) or top == "nodes":
                    yield path


def test_no_bare_reason_string_outside_reasons_py():
    """The old names in quotes ("best_flow", 'stale_obstacles: ...') appear nowhere but in mbcbf/reasons.py."""
    names = sorted({m.value for m in MEMBERS if m.value})
    quoted = re.compile("[\"'](" + "|".join(names) + r")\b")
    hits = []
    for path in _source_files():
        for n, line in enumerate(open(path, errors="replace"), 1):
            if quoted.search(line):
                hits.append(f"{os.path.relpath(path, ROOT)}:{n}: {line.strip()}")
    assert not hits, "\n".join(hits)


def test_every_reason_the_core_and_the_loop_emit_is_a_member():
    """fallback=... in the core and the reasons the safety loop stops with are enum members, never strings."""
    bad = []
    for top in ("src", "nodes"):
        for root, _, files in os.walk(os.path.join(ROOT, top)):
            for f in files:
                path = os.path.join(root, f)
                if not (f.endswith(".py") or top == "nodes") or path == REASONS:
                    continue
                for node in ast.walk(ast.parse(open(path).read(), path)):
                    if not isinstance(node, ast.Call):
                        continue
                    args = [k.value for k in node.keywords if k.arg in ("fallback", "stop_reason")]
                    if getattr(node.func, "attr", getattr(node.func, "id", "")) == "_stop" and node.args:
                        args.append(node.args[0])
                    bad += [f"{os.path.relpath(path, ROOT)}:{a.lineno}" for a in args
                            if isinstance(a, (ast.Constant, ast.JoinedStr, ast.BinOp))]
    assert not bad, bad


# ------------------------------------------------------------------ FilterResult.unblocked
def test_unblock_values_are_the_strings_results_carried():
    assert {m.name: m.value for m in Unblock} == {"NONE": "", "SWITCH": "switch", "ASSIST": "assist", "NUDGE": "nudge",
                                                 "BACKOFF": "backoff"}
    assert Unblock.ASSIST == "assist" and f"{Unblock.SWITCH}" == "switch" and not Unblock.NONE
    assert "Unblock" in [n.name for n in ast.parse(open(REASONS).read()).body if isinstance(n, ast.ClassDef)]


def test_the_filter_result_defaults_to_no_unblock_and_the_law_sets_members():
    """FilterResult.unblocked is Unblock.NONE unless set, and no producer passes a bare string."""
    from dataclasses import fields

    from mbcbf.filter import FilterResult
    assert {f.name: f.default for f in fields(FilterResult)}["unblocked"] is Unblock.NONE
    bad = []
    for path in _source_files():
        if not path.endswith(".py"):
            continue
        for node in ast.walk(ast.parse(open(path).read(), path)):
            if isinstance(node, ast.Call):
                args = [k.value for k in node.keywords if k.arg in ("unblocked", "how")]
                if getattr(node.func, "attr", "") == "_unblocked" and len(node.args) >= 5:
                    args.append(node.args[4])
                bad += [f"{os.path.relpath(path, ROOT)}:{a.lineno}" for a in args if isinstance(a, ast.Constant)]
            if isinstance(node, ast.Compare) and getattr(node.left, "attr", None) == "unblocked":
                bad += [f"{os.path.relpath(path, ROOT)}:{node.lineno}" for c in node.comparators
                        if isinstance(c, ast.Constant) and isinstance(c.value, str)]
    assert not bad, bad

"""Refactoring leaves results alone: a fresh run against ``tests/data/reference.json``.

The reference was written before the redesign (``python -m tests.reference --write``); a change
meant to alter results rewrites it in the same commit and says why.
"""

from __future__ import annotations

import json

import pytest

from tests import reference

pytestmark = pytest.mark.slow


def test_results_match_the_reference() -> None:
    want = json.loads(reference.FILE.read_text())
    diff = reference.differences(want, reference.collect())
    assert not diff, "results changed:\n" + "\n".join(diff[:40])


def test_the_comparison_sees_a_changed_number() -> None:
    want = {"a": {"stopped": 3, "e": 0.25}, "b.simulated": 4}
    assert reference.differences(want, {"a": {"stopped": 3, "e": 0.25}, "b.simulated": 9}) == []
    assert reference.differences(want, {"a": {"stopped": 3, "e": 0.2500001}, "b.simulated": 4})
    assert reference.differences(want, {"a": {"stopped": 4, "e": 0.25}, "b.simulated": 4})
    assert reference.differences(want, {"a": {"e": 0.25}})  # a number that went missing
    assert not reference.differences(want, {"a": {"stopped": 3, "e": 0.25, "new": 1}})

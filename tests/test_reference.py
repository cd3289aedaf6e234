"""Refactoring leaves results alone: a fresh run against this machine's reference file.

See :mod:`tests.reference`: each kind of machine has its own file (floats differ across CPUs),
and a change meant to alter results rewrites it in the same commit and says why.
"""

from __future__ import annotations

import json

import pytest

from tests import reference

pytestmark = pytest.mark.slow


def test_results_match_the_reference() -> None:
    ref = reference.reference_file()
    want = json.loads(ref.read_text())
    diff = reference.differences(want, reference.collect())
    own = ref != reference.FILE
    assert not diff, (
        f"results changed from {ref.name}"
        + (
            ""
            if own
            else f" (no reference of this machine's own, {reference.machine()}: if this kind "
            "of machine rounds differently, write one with `python -m tests.reference --write` "
            "from a commit whose results are trusted)"
        )
        + ":\n"
        + "\n".join(diff[:40])
    )


def test_each_kind_of_machine_has_its_own_reference_file() -> None:
    name = reference.machine_file().name
    assert name.startswith("reference-") and name.endswith(".json")
    assert reference.machine() in name and "/" not in reference.machine()


def test_the_comparison_sees_a_changed_number() -> None:
    want = {"a": {"stopped": 3, "e": 0.25}, "b.simulated": 4}
    assert reference.differences(want, {"a": {"stopped": 3, "e": 0.25}, "b.simulated": 9}) == []
    assert reference.differences(want, {"a": {"stopped": 3, "e": 0.2500001}, "b.simulated": 4})
    assert reference.differences(want, {"a": {"stopped": 4, "e": 0.25}, "b.simulated": 4})
    assert reference.differences(want, {"a": {"e": 0.25}})  # a number that went missing
    assert not reference.differences(want, {"a": {"stopped": 3, "e": 0.25, "new": 1}})

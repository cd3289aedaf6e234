"""What issue 11 fixes: the robot, the simulators and the rules that judge a trial.

Issue 11 ("Recovery in every direction") asks for a controller that recovers from pushes in
every direction *with the robot as it is*: the Table I masses and lengths, today's joint ranges,
torque limits and collision radii, the backends' physics, the Stopped State thresholds and
dwell, the 0.65 m fall line, and every other threshold the end rules use. A recovery made easier
by changing any of them is not a result. These tests hash them; a failure means one changed.
If the change is a deliberate, reviewed fix that does not make recovery easier, update the
pinned value in its own commit and say why in its message.
"""

from __future__ import annotations

import ast
import hashlib
import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
from omegaconf import DictConfig, OmegaConf

ROOT = Path(__file__).resolve().parents[1]
CONF = ROOT / "conf"
OUTCOME = ROOT / "src" / "pushrec" / "outcome.py"

FIXED = (
    "fixed by issue 11: the robot, the backends and the outcome rules must not be changed to "
    "make recovery easier (see tests/test_pinned.py's docstring for a deliberate change)"
)

# sha256 (first 16 hex digits) of each file, bytes as committed.
FILES = {
    "backend/mujoco.yaml": "dfe03f380fa511ec",
    "backend/pybullet.yaml": "551fe4eec9e3cc86",
    "robot/table1.yaml": "70b42fa9475aa571",
    "test_backend/mujoco.yaml": "00611a56f6d0ed0f",
    "test_backend/pybullet.yaml": "c3775e63e69f2d09",
}
# sha256 (first 16 hex) of the composed default config's blocks, resolved, as sorted JSON.
BLOCKS = {
    "gravity": "5e496ae9693a449b",
    "robot": "bd4296712f8e442c",
    "backend": "c99b29c69766cad1",
    "trial": "b20a1b9d8069e253",  # trial.max_steps (default 1) added by issue 16
    "stopped": "75ace19c94d420b8",
    "measures": "e1da5a01e051a53c",
}
# What any other YAML file under conf/ sets of those blocks at the top level (the files of
# package _global_, the experiments; a group file's keys stay in its group).
OVERRIDES: dict[str, dict[str, Any]] = {
    "experiment/online.yaml": {"trial": {"fall_torso_height": 0.85}},
}
# The only float literals the end rules may hold: round-off tolerances, not thresholds (every
# threshold is read from the trial, stopped and measures blocks above).
OUTCOME_FLOATS = [1e-9, 1e-9]


def _digest(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()[:16]


def _block_digest(value: Any) -> str:
    return _digest(json.dumps(value, sort_keys=True, separators=(",", ":")).encode())


@pytest.fixture(scope="module")
def default(compose_cfg: Callable[..., DictConfig]) -> DictConfig:
    """The default composition (conf/config.yaml), composed once."""
    return compose_cfg()


def test_the_robot_and_backend_files_are_pinned() -> None:
    found = {
        str(p.relative_to(CONF)): _digest(p.read_bytes())
        for group in ("robot", "backend", "test_backend")
        for p in sorted((CONF / group).glob("*.yaml"))
    }
    assert found == FILES, FIXED


def test_the_composed_robot_physics_and_outcome_blocks_are_pinned(default: DictConfig) -> None:
    found = {
        key: _block_digest(OmegaConf.to_container(default, resolve=True)[key]) for key in BLOCKS
    }
    assert found == BLOCKS, FIXED


def test_no_other_config_file_overrides_them() -> None:
    found: dict[str, dict[str, Any]] = {}
    for path in sorted(CONF.rglob("*.yaml")):
        rel = str(path.relative_to(CONF))
        if rel.split("/")[0] in ("robot", "backend", "test_backend") or rel == "config.yaml":
            continue
        text = path.read_text()
        if "# @package _global_" not in text.splitlines()[:3]:
            continue
        node = OmegaConf.to_container(OmegaConf.create(text))
        if isinstance(node, dict):
            hit = {k: node[k] for k in BLOCKS if k in node}
            if hit:
                found[rel] = hit
    assert found == OVERRIDES, FIXED


def test_the_end_rules_hold_no_threshold_of_their_own() -> None:
    tree = ast.parse(OUTCOME.read_text())
    floats = [
        n.value for n in ast.walk(tree) if isinstance(n, ast.Constant) and type(n.value) is float
    ]
    assert sorted(floats) == sorted(OUTCOME_FLOATS), (
        f"pushrec/outcome.py's float literals are {sorted(floats)}: a threshold of the end rules "
        f"belongs in the trial, stopped or measures block; {FIXED}"
    )

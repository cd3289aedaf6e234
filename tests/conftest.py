"""Shared fixtures: composed configs and one settled simulation per test session."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from collections.abc import Callable, Iterator
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np
import pytest
from hydra import compose, initialize_config_dir
from omegaconf import DictConfig

from pushrec.backends.base import FootState, RobotState
from pushrec.config import register
from pushrec.trial import Simulation

CONF = Path(__file__).resolve().parents[1] / "conf"
register()


def robot_state(
    *,
    time: float,
    com: tuple[float, float, float],
    com_vel: tuple[float, float, float],
    feet: dict[str, tuple[tuple[float, float, float], float]],
) -> RobotState:
    """A state built by hand: level feet at rest (side → (sole centre, normal force N), the CoP
    at the sole centre), an upright torso at rest, joints at zero, no other contact."""
    zero = np.zeros(3)

    def foot(pos: tuple[float, float, float], force: float) -> FootState:
        return FootState(np.array(pos, float), np.eye(3), zero, zero, force, np.array(pos, float))

    return RobotState(
        time=time,
        com=np.array(com, float),
        com_vel=np.array(com_vel, float),
        com_acc=zero,
        angmom=zero,
        angmom_rate=zero,
        base_pos=zero,
        base_rot=np.eye(3),
        base_lin_vel=zero,
        base_ang_vel=zero,
        q=np.zeros(12),
        qd=np.zeros(12),
        feet={side: foot(pos, force) for side, (pos, force) in feet.items()},
        other_contact=False,
    )


@pytest.fixture(scope="session")
def compose_cfg() -> Callable[..., DictConfig]:
    """Compose ``conf/config.yaml`` with overrides, as the CLI would."""

    def _compose(*overrides: str) -> DictConfig:
        with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
            return compose(config_name="config", overrides=list(overrides))

    return _compose


BACKENDS = ("mujoco", "pybullet")
_SIMS: dict[str, Simulation] = {}


def simulation(compose_cfg: Callable[..., DictConfig], backend: str) -> Simulation:
    """A settled simulation per backend, built once per session."""
    if backend not in _SIMS:
        _SIMS[backend] = Simulation(compose_cfg(f"backend={backend}"))
    return _SIMS[backend]


@pytest.fixture(scope="session")
def sim(compose_cfg: Callable[..., DictConfig]) -> Iterator[Simulation]:
    """The default MuJoCo simulation, settled once for the whole session."""
    yield simulation(compose_cfg, "mujoco")


@pytest.fixture(scope="session", params=BACKENDS)
def backend_sim(
    request: pytest.FixtureRequest, compose_cfg: Callable[..., DictConfig]
) -> Simulation:
    """The same test body on every backend."""
    return simulation(compose_cfg, request.param)


def pytest_sessionfinish(session: pytest.Session, exitstatus: int) -> None:
    """Release the simulators."""
    for s in _SIMS.values():
        s.close()
    _SIMS.clear()


def pushrec(*args: str, check: bool = True) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "pushrec.cli", *args], capture_output=True, text=True, check=check
    )


def run_dir(proc: subprocess.CompletedProcess[str]) -> Path:
    return Path(proc.stdout.strip().splitlines()[-1])


def summary_of(proc: subprocess.CompletedProcess[str]) -> dict:
    return json.loads((run_dir(proc) / "summary.json").read_text())


@pytest.fixture(scope="session")
def mlflow_uri(tmp_path_factory: pytest.TempPathFactory) -> tuple[str, Path]:
    """One MLflow store for the whole session (creating one takes seconds)."""
    d = tmp_path_factory.mktemp("mlflow")
    return f"sqlite:///{d / 'mlflow.db'}", d / "artifacts"

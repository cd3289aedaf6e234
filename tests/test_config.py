"""Every config option composes and builds; bad input fails early and says why."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import pytest
from hydra.errors import ConfigCompositionException
from hydra.utils import instantiate
from omegaconf import DictConfig, OmegaConf

from pushrec import robot as rb
from pushrec.config import RobotConfig
from pushrec.learners.base import Learner, build
from pushrec.trial import Simulation

CONF = Path(__file__).resolve().parents[1] / "conf"


def options(group: str) -> list[str]:
    return sorted(p.stem for p in (CONF / group).glob("*.yaml"))


@pytest.mark.slow  # composes every option of every group: seconds
@pytest.mark.parametrize(
    "group", ["backend", "robot", "controller", "learner", "push", "experiment"]
)
def test_every_option_of_every_group_composes(
    compose_cfg: Callable[..., DictConfig], group: str
) -> None:
    assert options(group), f"conf/{group} is empty"
    for name in options(group):
        cfg = compose_cfg(f"{group}={name}")
        OmegaConf.to_container(cfg, resolve=True, throw_on_missing=True)


@pytest.mark.slow  # composes and builds every learner
@pytest.mark.parametrize("name", options("learner"))
def test_every_learner_instantiates(compose_cfg: Callable[..., DictConfig], name: str) -> None:
    learner = build(compose_cfg(f"learner={name}").learner)
    assert isinstance(learner, Learner)


@pytest.mark.parametrize("name", options("backend"))
def test_every_backend_instantiates(compose_cfg: Callable[..., DictConfig], name: str) -> None:
    cfg = compose_cfg(f"backend={name}")
    robot_cfg = OmegaConf.to_object(cfg.robot)
    assert isinstance(robot_cfg, RobotConfig)
    backend = instantiate(cfg.backend, _partial_=True)(robot=rb.describe(robot_cfg))
    try:
        assert backend.timestep > 0
        assert len(backend.torque_limits) == 12
    finally:
        backend.close()


def test_misspelt_key_names_the_key(compose_cfg: Callable[..., DictConfig]) -> None:
    with pytest.raises(ConfigCompositionException) as err:
        compose_cfg("push.forse=550")
    assert "forse" in str(err.value.__cause__ or err.value)


def test_unknown_group_option_lists_the_choices(compose_cfg: Callable[..., DictConfig]) -> None:
    with pytest.raises(Exception, match="learner/cubicc") as err:
        compose_cfg("learner=cubicc")
    assert "none" in str(err.value)  # the available options are listed


def test_bad_query_mode_fails_before_any_trial(compose_cfg: Callable[..., DictConfig]) -> None:
    with pytest.raises(ValueError, match=r"step.query='sometimes'.*once.*continuous"):
        Simulation(compose_cfg("step.query=sometimes", "trial.settle_time=0.1"))


def test_control_rate_must_divide_the_physics_rate(compose_cfg: Callable[..., DictConfig]) -> None:
    with pytest.raises(ValueError, match=r"control_hz=300.*1000"):
        Simulation(compose_cfg("controller.control_hz=300"))


def test_robot_masses_must_add_up(compose_cfg: Callable[..., DictConfig]) -> None:
    cfg = compose_cfg("robot.link_masses.thigh=3.5")
    robot_cfg = OmegaConf.to_object(cfg.robot)
    with pytest.raises(ValueError, match="link_masses add up to"):
        rb.describe(robot_cfg)  # type: ignore[arg-type]


def test_a_yaml_value_changes_the_compiled_robot(compose_cfg: Callable[..., DictConfig]) -> None:
    cfg = compose_cfg("robot.foot_length=0.25", "robot.joints.knee.torque_limit=120")
    robot_cfg = OmegaConf.to_object(cfg.robot)
    backend = instantiate(cfg.backend, _partial_=True)(robot=rb.describe(robot_cfg))  # type: ignore[arg-type]
    m = backend.model
    foot = next(i for i in range(m.ngeom) if m.geom(i).name == "left_foot_g0")
    assert m.geom_size[foot][0] == pytest.approx(0.125)
    assert backend.torque_limits[3] == pytest.approx(120.0)
    backend.close()


def test_bad_swing_times_name_the_key_and_what_is_expected(
    compose_cfg: Callable[..., DictConfig],
) -> None:
    from pushrec.config import ConfigError, validate

    with pytest.raises(ConfigError, match=r"controller.swing.short_duration=-1.0: expected a fin"):
        validate(compose_cfg("controller.swing.short_duration=-1"))
    with pytest.raises(ConfigError, match=r"short_travel=0.6 >= long_travel=0.5: expected short"):
        validate(compose_cfg("controller.swing.short_travel=0.6"))
    with pytest.raises(ConfigError, match=r"tandem_x_fraction_behind=1.5: expected null \(tan"):
        validate(compose_cfg("controller.swing.tandem_x_fraction_behind=1.5"))
    validate(compose_cfg("controller.swing.short_duration=0.2"))  # a good value passes
    validate(compose_cfg("controller.swing.tandem_x_fraction_behind=null"))


@pytest.mark.parametrize(
    ("override", "message"),
    [
        ("controller.stepping.hop.push_time=0", r"hop.push_time=0.0: expected a finite number > 0"),
        ("controller.stepping.hop.flight_time=-0.1", r"hop.flight_time=-0.1: expected a finite"),
        ("controller.stepping.hop.clearance=-0.01", r"hop.clearance=-0.01: expected a finite"),
        ("controller.stepping.hop.rise_fraction=1.5", r"hop.rise_fraction=1.5: expected a frac"),
        ("controller.stepping.hop.max_ahead=-0.1", r"hop.max_ahead=-0.1: expected null \(no"),
        ("controller.stepping.hop.directions=[120,60]", r"hop.directions=\[120.0, 60.0\]: exp"),
        ("controller.stepping.hop.directions=[50]", r"hop.directions=\[50.0\]: expected null"),
        (
            "controller.stepping.hop.down_fraction=0.3",
            r"down_fraction=0.3 < rise_fraction=0.4: expected the descent",
        ),
    ],
)
def test_bad_hop_values_name_the_key_and_what_is_expected(
    compose_cfg: Callable[..., DictConfig], override: str, message: str
) -> None:
    from pushrec.config import ConfigError, validate

    with pytest.raises(ConfigError, match=message):
        validate(compose_cfg(override))
    validate(compose_cfg("controller.stepping.hop.flight_time=0.14"))  # a good value passes

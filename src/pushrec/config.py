"""Structured configs: the schema of every Hydra group.

Values live in YAML under ``conf/``; these dataclasses only say which keys exist and their
types, so a misspelt key fails at start with its name. Fields have no defaults on purpose
(``MISSING``): every number is defined once, in YAML.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Optional, TypeVar

from hydra.core.config_store import ConfigStore
from omegaconf import MISSING

# conf/ sits at the repository root, beside src/ (install with ``pip install -e .``).
CONF_DIR = Path(__file__).resolve().parents[2] / "conf"

T = TypeVar("T")


@dataclass
class JointConfig:
    """One joint type (mirrored on both legs)."""

    range_deg: list[float] = MISSING  # [lower, upper] for the left leg, degrees
    torque_limit: float = MISSING  # N·m, enforced by the actuator
    damping: float = MISSING  # N·m·s/rad, passive joint damping
    armature: float = MISSING  # kg·m², reflected rotor inertia


@dataclass
class LinkMasses:
    """Mass of each link of one leg (kg); they must add up to ``leg_mass``."""

    hip_yaw: float = MISSING
    hip_roll: float = MISSING
    thigh: float = MISSING
    shin: float = MISSING
    ankle: float = MISSING
    foot: float = MISSING


@dataclass
class JointsConfig:
    """Per joint type settings."""

    hip_yaw: JointConfig = field(default_factory=JointConfig)
    hip_roll: JointConfig = field(default_factory=JointConfig)
    hip_pitch: JointConfig = field(default_factory=JointConfig)
    knee: JointConfig = field(default_factory=JointConfig)
    ankle_pitch: JointConfig = field(default_factory=JointConfig)
    ankle_roll: JointConfig = field(default_factory=JointConfig)


@dataclass
class RobotConfig:
    """The parametric humanoid (paper Table I plus the geometry the table leaves open)."""

    name: str = MISSING
    total_mass: float = MISSING  # kg
    body_mass: float = MISSING  # kg
    leg_mass: float = MISSING  # kg, each leg
    leg_length: float = MISSING  # m, hip joint to sole with the leg straight
    standing_com_height: float = MISSING  # m, both legs straight
    foot_width: float = MISSING  # m
    foot_length: float = MISSING  # m
    foot_thickness: float = MISSING  # m, the sole box
    ankle_height: float = MISSING  # m, ankle axes above the sole
    hip_width: float = MISSING  # m, between the two hip joint centres
    thigh_length: float = MISSING  # m, hip to knee
    thigh_radius: float = MISSING  # m
    shin_radius: float = MISSING  # m
    link_com_fraction: float = MISSING  # thigh/shin CoM position along the segment from its top
    torso_size: list[float] = MISSING  # m, [depth x, width y, height z] of the torso box
    friction: float = MISSING  # sliding friction of the soles (the floor gets the same)
    link_masses: LinkMasses = field(default_factory=LinkMasses)
    joints: JointsConfig = field(default_factory=JointsConfig)


@dataclass
class BalanceConfig:
    """Gains of the support-foot balance law (:mod:`pushrec.controllers.balance`)."""

    height_kp: float = MISSING  # 1/s², CoM height PD
    height_kd: float = MISSING  # 1/s
    orient_kp: float = MISSING  # N·m/rad, torso orientation PD (as a moment about the CoM)
    orient_kd: float = MISSING  # N·m·s/rad
    yaw_kp: float = MISSING  # N·m/rad, heading PD
    yaw_kd: float = MISSING  # N·m·s/rad
    friction: float = MISSING  # friction coefficient the controller assumes
    yaw_friction_radius: float = MISSING  # m, torsional friction = friction · f_z · radius
    cop_margin: float = MISSING  # m, kept between the CoP and the sole edge
    min_normal_force: float = MISSING  # fraction of the weight
    max_normal_force: float = MISSING  # multiple of the weight
    contact_damping: float = MISSING  # 1/s, removes residual support-foot velocity
    regularization: float = MISSING  # Tikhonov weight of the inverse-dynamics solve
    reach: float = MISSING  # fraction of the leg length a leg may extend to


@dataclass
class FootTaskConfig:
    """PD gains of a free foot (swing or trailing) about its desired trajectory."""

    kp: float = MISSING  # 1/s²
    kd: float = MISSING  # 1/s
    rot_kp: float = MISSING  # 1/s²
    rot_kd: float = MISSING  # 1/s


@dataclass
class SwingConfig:
    """The capture step's swing."""

    duration: float = MISSING  # s, decision event to planned touchdown
    clearance: float = MISSING  # m, peak sole height above its start
    depth: float = MISSING  # m, the path ends this far below the floor
    rise_fraction: float = MISSING  # of the duration, to reach the peak
    travel_fraction: float = MISSING  # of the duration, to reach the target horizontally
    touchdown_force: float = MISSING  # N, normal force that counts as touchdown
    min_touchdown_fraction: float = MISSING  # of the duration, earliest touchdown accepted
    foot_clearance: float = MISSING  # m, kept between the swing and the support sole edges
    crossing_distance: float = MISSING  # m along x from the support sole before crossing over
    crossing_x_fraction: float = MISSING  # of the travel time, for the x motion of a crossing
    retarget_tolerance: float = MISSING  # m, smaller target changes do not re-plan the path
    max_step: float = MISSING  # m, farthest landing spot from the support sole centre


@dataclass
class SteppingConfig:
    """Stepping Control System π_step."""

    trigger_speed: float = MISSING  # m/s, CoM speed that starts the capture step
    com_height: float = MISSING  # m, CoM height above the support sole
    balance_cop_gain: float = MISSING  # β of p = c + β(ξ − c) while balancing
    step_distance: float = MISSING  # m, the support CoP steers ξ at touchdown this far out
    swing_cop_gain_range: list[float] = MISSING  # [min, max] of β during the swing
    foot: FootTaskConfig = field(default_factory=FootTaskConfig)


@dataclass
class StoppingConfig:
    """Stopping Control System π_stop."""

    com_height: float = MISSING  # m, CoM height above the new support sole
    cop_gain: float = MISSING  # β of p = c + β(ξ − c), c the sole centre
    lift_time: float = MISSING  # s, to lift the trailing leg
    liftoff_timeout: float = MISSING  # s, the trailing foot must have left the floor by then
    liftoff_height: float = MISSING  # m, sole height that counts as lifted off
    lift_height: float = MISSING  # m the trailing sole rises (in the torso frame)
    joint_limit_margin: float = MISSING  # rad kept from the joint limits by the lifted pose
    joint_kp: float = MISSING  # 1/s², trailing-leg joint PD
    joint_kd: float = MISSING  # 1/s
    brace_after: float = MISSING  # s the new support foot may be off the floor before bracing
    brace_kp: float = MISSING  # 1/s², joint PD of the braced posture
    brace_kd: float = MISSING  # 1/s


@dataclass
class ControllerConfig:
    """Both control systems and what they share."""

    name: str = MISSING
    control_hz: float = MISSING  # Hz, torque updates (physics runs at the backend timestep)
    gravity: float = MISSING  # m/s² the controllers assume
    balance: BalanceConfig = field(default_factory=BalanceConfig)
    swing: SwingConfig = field(default_factory=SwingConfig)
    stepping: SteppingConfig = field(default_factory=SteppingConfig)
    stopping: StoppingConfig = field(default_factory=StoppingConfig)


@dataclass
class PushConfig:
    """One push (see :class:`pushrec.trial.PushSpec`)."""

    force: float = MISSING  # N
    angle_deg: float = MISSING  # degrees from the forward axis, counter-clockwise from above
    duration: float = MISSING  # s
    point: list[float] = MISSING  # m, torso frame relative to the torso CoM


@dataclass
class GridConfig:
    """An offset grid around the LIPM point."""

    n: int = MISSING  # points per axis
    span: float = MISSING  # m


@dataclass
class RangeConfig:
    """``count`` evenly spaced values from ``min`` to ``max`` inclusive."""

    min: float = MISSING
    max: float = MISSING
    count: int = MISSING


@dataclass
class PushGridConfig:
    """Pushes on a grid: forces × directions (evenly over a circle or an arc)."""

    forces: RangeConfig = field(default_factory=RangeConfig)  # N
    directions: int = MISSING  # evenly spaced over [first_direction, first_direction + 360)
    first_direction: float = MISSING  # degrees


@dataclass
class OfflineProtocolConfig:
    """The paper's off-line protocol (§IV-B).

    A training grid of pushes with an offset grid per push, and a finer test grid.
    """

    duration: float = MISSING  # s
    point: list[float] = MISSING  # m, torso frame, relative to the torso CoM
    train: PushGridConfig = field(default_factory=PushGridConfig)
    offsets: GridConfig = field(default_factory=lambda: GridConfig())
    test: PushGridConfig = field(default_factory=PushGridConfig)


@dataclass
class SpanConfig:
    """An interval [min, max]."""

    min: float = MISSING
    max: float = MISSING


@dataclass
class OnlineProtocolConfig:
    """The paper's on-line stream of random pushes (§IV-C)."""

    duration: float = MISSING  # s
    point: list[float] = MISSING  # m, torso frame, relative to the torso CoM
    seed: int = MISSING  # the stream's seed
    forces: SpanConfig = field(default_factory=SpanConfig)  # N, uniform
    directions: SpanConfig = field(default_factory=SpanConfig)  # degrees, uniform


@dataclass
class PhasesConfig:
    """Trials per phase of the on-line stream."""

    pre: int = MISSING  # learning off (its pushes are re-used by the post phase)
    learn: int = MISSING  # learning on, sequential
    post: int = MISSING  # learning off, the pre phase's pushes


@dataclass
class OnlineConfig:
    """The on-line experiment's phases and figures."""

    phases: PhasesConfig = field(default_factory=PhasesConfig)
    snapshots: list[int] = MISSING  # learning-phase trials after which the memory is drawn
    average_window: int = MISSING  # trials per point of Fig. 5
    running_window: int = MISSING  # forward/reverse running average of Fig. 5


@dataclass
class TrialConfig:
    """Initial state, push timing and end conditions of a trial."""

    com_height: float = MISSING  # m, initial CoM height above the support sole
    lift_height: float = MISSING  # m, raised sole above the floor
    settle_time: float = MISSING  # s
    push_start: float = MISSING  # s after the trial starts
    duration: float = MISSING  # s, time limit
    fall_com_height: float = MISSING  # m
    fall_torso_height: Optional[float] = MISSING  # noqa: UP045 - m, torso CoM; null: off
    max_com_speed: float = MISSING  # m/s; faster is a numerical blow-up (outcome error)


@dataclass
class StoppedConfig:
    """Stopped State thresholds (paper §II)."""

    com_speed: float = MISSING  # m/s
    angular_momentum: float = MISSING  # kg·m²/s
    com_acceleration: float = MISSING  # m/s²
    angular_momentum_rate: float = MISSING  # N·m
    dwell: float = MISSING  # s


@dataclass
class MeasuresConfig:
    """Constants of the paper's measures."""

    lipm_height: float = MISSING  # m, l of Eq. 1


@dataclass
class StepConfig:
    """Desired Step Location Calculator."""

    query: str = MISSING  # once | continuous
    predict: str = MISSING  # none | touchdown
    freeze: float = MISSING  # s before the planned touchdown
    offset: Optional[list[float]] = MISSING  # noqa: UP045 - OmegaConf needs Optional


@dataclass
class CameraConfig:
    """A free camera that looks at the robot."""

    distance: float = MISSING  # m
    azimuth: float = MISSING  # degrees
    elevation: float = MISSING  # degrees
    lookat_height: float = MISSING  # m, the camera follows the CoM at this height


@dataclass
class FilmstripConfig:
    """The film strip of ``render=true`` (paper Fig. 1)."""

    frame_interval: float = MISSING  # s
    frames: int = MISSING
    columns: int = MISSING
    width: int = MISSING  # px
    height: int = MISSING  # px
    camera: CameraConfig = field(default_factory=CameraConfig)


@dataclass
class ExperimentConfig:
    """Which experiment runs."""

    name: str = MISSING
    _target_: str = MISSING


@dataclass
class ParallelConfig:
    """joblib settings (``parallel=local``)."""

    _target_: str = MISSING  # the engine, pushrec.cluster.LocalEngine or DaskEngine
    n_jobs: int = MISSING  # processes, -1 for all cores
    batch_size: int = MISSING  # trials per task


@dataclass
class DaskParallelConfig(ParallelConfig):
    """joblib's Dask backend (``parallel=dask``)."""

    address: Optional[str] = MISSING  # noqa: UP045 - tcp://host:8786; null: a LocalCluster
    n_workers: int = MISSING  # LocalCluster worker processes, one thread each
    wait_for_workers: float = MISSING  # s to wait for the first worker


@dataclass
class TrackingConfig:
    """MLflow tracking."""

    enabled: bool = MISSING
    uri: str = MISSING  # tracking URI
    artifact_root: str = MISSING  # folder for the artifacts of a new MLflow experiment
    experiment: str = MISSING  # MLflow experiment name


@dataclass
class CacheConfig:
    """The shared results store."""

    enabled: bool = MISSING
    dir: str = MISSING  # folder of trials.sqlite


@dataclass
class OracleGridConfig:
    """The oracle's offset grid; a null field takes the training grid's value."""

    n: Optional[int] = MISSING  # noqa: UP045 - OmegaConf needs Optional
    span: Optional[float] = MISSING  # noqa: UP045


@dataclass
class EvaluateConfig:
    """Test-time options of the learning experiments."""

    oracle: bool = MISSING
    oracle_grid: OracleGridConfig = field(default_factory=lambda: OracleGridConfig())
    figure_push: list[float] = MISSING  # [force N, direction deg] of the push in Fig. 2
    test_backend: Optional[str] = MISSING  # noqa: UP045 - test on another simulator (null: same)


@dataclass
class Config:
    """The whole composed config."""

    backend: Any = MISSING
    robot: RobotConfig = MISSING
    controller: ControllerConfig = MISSING
    learner: Any = MISSING
    push: Any = MISSING  # PushConfig or a protocol (each YAML names its schema)
    experiment: ExperimentConfig = MISSING
    parallel: Any = MISSING  # ParallelConfig or DaskParallelConfig (each YAML names its schema)
    tracking: TrackingConfig = MISSING
    grid: Optional[GridConfig] = None  # noqa: UP045 - set by experiment=grid
    online: Optional[OnlineConfig] = None  # noqa: UP045 - set by experiment=online
    record: bool = MISSING
    render: bool = MISSING
    trial: TrialConfig = field(default_factory=TrialConfig)
    stopped: StoppedConfig = field(default_factory=StoppedConfig)
    measures: MeasuresConfig = field(default_factory=MeasuresConfig)
    step: StepConfig = field(default_factory=StepConfig)
    filmstrip: FilmstripConfig = field(default_factory=FilmstripConfig)
    cache: CacheConfig = field(default_factory=CacheConfig)
    evaluate: EvaluateConfig = field(default_factory=EvaluateConfig)


def register() -> ConfigStore:
    """Store every schema under ``base_<group>`` so YAML files can start from it."""
    cs = ConfigStore.instance()
    cs.store(group="robot", name="base_robot", node=RobotConfig)
    cs.store(group="controller", name="base_controller", node=ControllerConfig)
    cs.store(group="push", name="base_push", node=PushConfig)
    cs.store(group="push", name="base_offline", node=OfflineProtocolConfig)
    cs.store(group="push", name="base_online", node=OnlineProtocolConfig)
    cs.store(group="parallel", name="base_local", node=ParallelConfig)
    cs.store(group="parallel", name="base_dask", node=DaskParallelConfig)
    cs.store(name="base_config", node=Config)
    return cs


def to_schema(node: Any, schema: type[T]) -> T:
    """A config node (structured or plain) as an instance of its schema dataclass."""
    from omegaconf import OmegaConf

    obj = OmegaConf.to_object(OmegaConf.merge(OmegaConf.structured(schema), node))
    assert isinstance(obj, schema)
    return obj

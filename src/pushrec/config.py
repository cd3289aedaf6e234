"""Structured configs: the schema of every Hydra group.

Values live in YAML under ``conf/``; these dataclasses only say which keys exist and their
types, so a misspelt key fails at start with its name. Fields have no defaults on purpose
(``MISSING``): every number is defined once, in YAML.
"""

from __future__ import annotations

import math
from collections.abc import Callable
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
    spin_friction: float = MISSING  # torsional friction (MuJoCo), m
    roll_friction: float = MISSING  # rolling friction (MuJoCo), m
    joint_velocity_limit: float = MISSING  # rad/s, the URDF's joint limit (not enforced)
    link_masses: LinkMasses = field(default_factory=LinkMasses)
    joints: JointsConfig = field(default_factory=JointsConfig)


@dataclass
class CmpConfig:
    """The stopping stance's capture before attitude (:mod:`pushrec.controllers.balance`, 3.)."""

    enabled: bool = MISSING  # the torso PD may not pull the CMP back from a clamped CoP goal
    max_offset: float = MISSING  # m the CMP may lie beyond the sole edge, toward the goal
    max_tilt: float = MISSING  # degrees of torso tilt beyond which the PD has its way again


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

    duration: float = MISSING  # s, decision event to planned touchdown (a long step's)
    short_duration: float = MISSING  # s, the same for a step of short_travel or less
    short_travel: float = MISSING  # m the swing foot travels: up to here short_duration
    long_travel: float = MISSING  # m: from here on duration; linear in between
    follow_up_duration: float | None = MISSING  # s, a follow-up step's (None: as the first's)
    clearance: float = MISSING  # m, peak sole height above its start
    depth: float = MISSING  # m, the path ends this far below the floor
    rise_fraction: float = MISSING  # of the duration, to reach the peak
    travel_fraction: float = MISSING  # of the duration, to reach the target horizontally
    touchdown_force: float = MISSING  # N, normal force that counts as touchdown
    min_touchdown_fraction: float = MISSING  # of the duration, earliest touchdown accepted
    foot_clearance: float = MISSING  # m, kept between the swing and the support sole edges
    crossing_distance: float = MISSING  # m along x from the support sole before crossing over
    tandem_x_fraction: float = MISSING  # of the travel time, for the x motion of a tandem step
    tandem_x_fraction_behind: float | None = MISSING  # the same behind the support foot (None: =)
    crossing_duration: float = MISSING  # s, decision event to planned touchdown of a crossing
    crossing_clearance: float = MISSING  # m, sole height above the floor while crossing over
    crossing_lift_fraction: float = MISSING  # of crossing_duration: risen and clear along x
    crossing_over_fraction: float = MISSING  # of crossing_duration: across, starts down
    retarget_tolerance: float = MISSING  # m, smaller target changes do not re-plan the path
    max_step: float = MISSING  # m, farthest landing spot from the support sole centre
    max_step_behind: float | None = MISSING  # m, the same straight behind it (None: max_step)


@dataclass
class YawGainsConfig:
    """Heading law of the balance law (``balance.yaw_*``), replaced during a crossing step."""

    kp: float = MISSING  # N·m/rad
    kd: float = MISSING  # N·m·s/rad
    friction_radius: float = MISSING  # m, torsional-friction estimate that caps the yaw moment


@dataclass
class HopConfig:
    """A hop on the support foot for a push toward the support side (controllers/hop.py)."""

    enabled: bool = MISSING  # such a push gets a hop instead of a crossing (or tandem) step
    follow_up: bool = MISSING  # a follow-up step (trial.max_steps > 1) may be a hop too
    max_ahead: float | None = MISSING  # m: no hop where the LIPM point is farther ahead (None: any)
    max_behind: float | None = MISSING  # m: no hop where it is farther behind (None: any)
    # [min, max] degrees: the CoM velocity's direction, from the heading toward the support
    # side, within which a push may get a hop (None: any)
    directions: list[float] | None = MISSING
    window: float = MISSING  # s after the decision event a later query may still start a hop
    push_time: float = MISSING  # s of push-off
    push_acc: float = MISSING  # m/s², upward CoM acceleration asked for in the push-off
    flight_time: float = MISSING  # s, takeoff to the end of the landing path
    flight_time_forward: float = MISSING  # s added per m the sole travels forward (≥ 0)
    clearance: float = MISSING  # m the sole rises above the floor
    rise_fraction: float = MISSING  # of flight_time: risen
    down_fraction: float = MISSING  # of flight_time: the descent starts
    depth: float = MISSING  # m below the floor at the end of the path
    hold_kp: float = MISSING  # 1/s², joint PD of the free leg during the flight
    hold_kd: float = MISSING  # 1/s
    free_lift: float = MISSING  # m the flight raises the free sole (relative to the torso)
    # the push-off's queries predict the capture point at the planned floor contact with a
    # ballistic flight (no CoP in the air); False: the LIPM on the push-off's CoP to the path's end
    predict_flight: bool = MISSING


@dataclass
class SteppingConfig:
    """Stepping Control System π_step."""

    _target_: str = MISSING  # the class (pushrec.controllers.stepping.SteppingControlSystem)
    trigger_speed: float = MISSING  # m/s, CoM speed that starts the capture step
    com_height: float = MISSING  # m, CoM height above the support sole
    balance_cop_gain: float = MISSING  # β of p = c + β(ξ − c) while balancing
    step_distance: float = MISSING  # m, the support CoP steers ξ at touchdown this far out
    crossing: bool = MISSING  # a push toward the support side gets a crossing step (else tandem)
    crossing_window: float = MISSING  # s after the decision event a step may become a crossing one
    crossing_turn: float = MISSING  # degrees the torso turns during a crossing step
    far_side_turn: bool = MISSING  # a step whose spot moves past the support sole turns too
    far_side_turn_time: float = MISSING  # s over which that turn is made
    crossing_yaw: YawGainsConfig = MISSING  # heading law while a crossing step turns the torso
    crossing_landing: list[float] = MISSING  # m [ahead, across] of the support sole: ξ's goal
    swing_cop_gain_range: list[float] = MISSING  # [min, max] of β during the swing
    track_step: bool = MISSING  # during the swing the support CoP sends ξ onto the desired step
    task_scaling: bool = MISSING  # the swing foot's task yields where it would pass a torque limit
    hop: HopConfig = field(default_factory=HopConfig)
    foot: FootTaskConfig = field(default_factory=FootTaskConfig)


@dataclass
class DoubleStanceConfig:
    """The stopping stance on both feet after a follow-up step (``next_step.stance=double``)."""

    _target_: str = MISSING  # the class (pushrec.controllers.double_stance.DoubleSupportStance)
    cop_gain: float = MISSING  # β of p = c + β(ξ − c), c the midpoint of the sole centres


@dataclass
class NextStepConfig:
    """When a stopping stance gives up and steps again (``trial.max_steps`` > 1 only)."""

    margin: float = MISSING  # m: the LIPM capture point this far outside the sole's CoP range
    after: float = MISSING  # s after touchdown before the rule may fire (impact transient)
    stance: str = MISSING  # the stance after a follow-up step: single | double | auto
    auto_margin: float = 0.0  # m, stance=auto: ξ this far outside both soles still takes both
    lift_height: float | None = None  # m the trailing sole rises in a stance that may still
    # hand over (not the last one allowed); None: stopping.lift_height
    lift_time: float | None = None  # s to lift the trailing leg in such a stance; None:
    # stopping.lift_time
    double: DoubleStanceConfig = field(default_factory=DoubleStanceConfig)


@dataclass
class StoppingConfig:
    """Stopping Control System π_stop."""

    _target_: str = MISSING  # the class (pushrec.controllers.stopping.StoppingControlSystem)
    com_height: float = MISSING  # m, CoM height above the new support sole
    cop_gain: float = MISSING  # β of p = c + β(ξ − c), c the sole centre
    cmp: CmpConfig = field(default_factory=CmpConfig)
    lift_time: float = MISSING  # s, to lift the trailing leg
    lift_height: float = MISSING  # m the trailing sole rises (in the torso frame)
    joint_limit_margin: float = MISSING  # rad kept from the joint limits by the lifted pose
    joint_kp: float = MISSING  # 1/s², trailing-leg joint PD
    joint_kd: float = MISSING  # 1/s
    brace_after: float = MISSING  # s the new support foot may be off the floor before bracing
    brace_kp: float = MISSING  # 1/s², joint PD of the braced posture
    brace_kd: float = MISSING  # 1/s
    next_step: NextStepConfig = field(default_factory=NextStepConfig)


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
class RandomTestConfig:
    """A random test set beside the test grid: forces and directions uniform over its ranges."""

    enabled: bool = MISSING
    count: int = MISSING  # pushes
    seed: int = MISSING  # its own seed (numpy SeedSequence)


@dataclass
class OfflineTestConfig(PushGridConfig):
    """The off-line test grid, and the random test set drawn over the same ranges."""

    random: RandomTestConfig = field(default_factory=RandomTestConfig)


@dataclass
class TargetConfig:
    """How a training push's capture region becomes its learning target."""

    rule: str = MISSING  # centroid (paper §IV-B) | reachable | deepest (evaluation.capture_target)
    tolerance: float = MISSING  # m: a touchdown this near the desired step counts as reached
    fallback: str = MISSING  # none | least_error: a push with no target by the rule (evaluation)


@dataclass
class OfflineProtocolConfig:
    """The paper's off-line protocol (§IV-B).

    A training grid of pushes with an offset grid per push, and a finer test grid.
    """

    duration: float = MISSING  # s
    point: list[float] = MISSING  # m, torso frame, relative to the torso CoM
    train: PushGridConfig = field(default_factory=PushGridConfig)
    offsets: GridConfig = field(default_factory=lambda: GridConfig())
    target: TargetConfig = field(default_factory=lambda: TargetConfig())
    test: OfflineTestConfig = field(default_factory=OfflineTestConfig)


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
class SecondStepConfig:
    """When the trailing foot coming down again ends a trial as ``stepped``."""

    force: float = MISSING  # N, normal force on the trailing foot that counts as a step
    liftoff_height: float = MISSING  # m above the support sole that counts as lifted off
    liftoff_timeout: float = MISSING  # s after touchdown: by then it must have lifted off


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
    max_steps: int = MISSING  # capture steps a trial may take (1: the paper's one-step trial)
    second_step: SecondStepConfig = field(default_factory=SecondStepConfig)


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
    follow_up: str = MISSING  # learner | lipm: the offset of the steps after the first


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
class VideoConfig:
    """The video of ``render=video``: real time, then the push in slow motion."""

    fps: int = MISSING  # frames per second of the file
    slow_motion: int = MISSING  # the slow part plays this many times slower
    slow_start: float = MISSING  # s after the push starts (negative: before it)
    slow_duration: float = MISSING  # s of trial time shown slowed down
    width: int = MISSING  # px, a multiple of 16 (the encoder's block)
    height: int = MISSING  # px, a multiple of 16


@dataclass
class Fig1Config:
    """``experiment=fig1``: where the default learner is looked for."""

    runs: str = MISSING  # folder of run directories; the latest off-line run's learner is used


@dataclass
class GridSheetConfig:
    """``experiment=grid_sheet``: one push force, the capture regions of several directions."""

    directions: list[float] = MISSING  # degrees, one panel each
    columns: int = MISSING  # panels per row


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
class OracleWideConfig:
    """With the oracle: one sector's pushes that have no capture point, on a wider grid."""

    sector: Optional[str] = MISSING  # noqa: UP045 - a name of evaluate.sectors; null: off
    n: int = MISSING  # offsets per axis
    span: float = MISSING  # m, ± around each push's LIPM point
    columns: int = MISSING  # panels per row of the sheet


@dataclass
class SectorConfig:
    """A sector of push directions: the closed arc from ``start`` counter-clockwise to ``end``."""

    name: str = MISSING
    start: float = MISSING  # degrees from the forward axis
    end: float = MISSING  # degrees


@dataclass
class ForceBandConfig:
    """A band of push forces, [min, max] inclusive."""

    name: str = MISSING
    min: float = MISSING  # N
    max: float = MISSING  # N


@dataclass
class EvaluateConfig:
    """Test-time options of the learning experiments."""

    oracle: bool = MISSING
    oracle_grid: OracleGridConfig = field(default_factory=lambda: OracleGridConfig())
    oracle_wide: OracleWideConfig = field(default_factory=lambda: OracleWideConfig())
    figure_push: list[float] = MISSING  # [force N, direction deg] of the push in Fig. 2
    sectors: list[SectorConfig] = MISSING  # a direction on an edge goes to the first listed
    force_bands: list[ForceBandConfig] = MISSING  # a push may be in several bands, or none
    support_lost_after: float = MISSING  # s off the floor in a swing: the support was lost


@dataclass
class Config:
    """The whole composed config."""

    gravity: float = MISSING  # m/s², for the simulators and the controllers' model
    backend: Any = MISSING
    test_backend: Any = None  # the off-line test's simulator (conf/test_backend/); null: backend
    robot: RobotConfig = MISSING
    controller: ControllerConfig = MISSING
    learner: Any = MISSING
    margin: Any = MISSING  # capturability margin (conf/margin/): none | gp
    push: Any = MISSING  # PushConfig or a protocol (each YAML names its schema)
    experiment: ExperimentConfig = MISSING
    parallel: Any = MISSING  # ParallelConfig or DaskParallelConfig (each YAML names its schema)
    tracking: TrackingConfig = MISSING
    grid: Optional[GridConfig] = None  # noqa: UP045 - set by experiment=grid
    online: Optional[OnlineConfig] = None  # noqa: UP045 - set by experiment=online
    fig1: Optional[Fig1Config] = None  # noqa: UP045 - set by experiment=fig1
    grid_sheet: Optional[GridSheetConfig] = None  # noqa: UP045 - set by experiment=grid_sheet
    record: bool = MISSING
    render: Any = MISSING  # false | true (film strip) | video (OmegaConf has no bool|str union)
    objective: Optional[str] = MISSING  # noqa: UP045 - summary key returned to a sweeper
    trial: TrialConfig = field(default_factory=TrialConfig)
    stopped: StoppedConfig = field(default_factory=StoppedConfig)
    measures: MeasuresConfig = field(default_factory=MeasuresConfig)
    step: StepConfig = field(default_factory=StepConfig)
    filmstrip: FilmstripConfig = field(default_factory=FilmstripConfig)
    video: VideoConfig = field(default_factory=VideoConfig)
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
    """A config node (structured or plain) as an instance of its schema dataclass.

    Interpolations (``${gravity}``) are resolved against the node's own config first.
    """
    from omegaconf import DictConfig, OmegaConf

    if isinstance(node, DictConfig):
        node = OmegaConf.to_container(node, resolve=True)
    obj = OmegaConf.to_object(OmegaConf.merge(OmegaConf.structured(schema), node))
    assert isinstance(obj, schema)
    return obj


def _is_number(x: Any) -> bool:
    return isinstance(x, int | float) and not isinstance(x, bool) and math.isfinite(x)


# (key, test, what is allowed): checked on the composed config before any trial runs. Keys
# that a config does not have (a protocol key under a single push, say) are skipped.
_RULES: tuple[tuple[str, Callable[[Any], bool], str], ...] = (
    ("push.force", lambda x: _is_number(x) and x >= 0, "a finite number of newtons >= 0"),
    ("push.angle_deg", _is_number, "a finite number of degrees"),
    ("push.duration", lambda x: _is_number(x) and x > 0, "a finite number of seconds > 0"),
    ("push.point", lambda x: len(x) == 3 and all(map(_is_number, x)), "three finite numbers (m)"),
    *(
        rule
        for grid in ("train", "test")
        for rule in (
            (
                f"push.{grid}.forces.min",
                lambda x: _is_number(x) and x >= 0,
                "a finite number of newtons >= 0",
            ),
            (
                f"push.{grid}.forces.max",
                lambda x: _is_number(x) and x >= 0,
                "a finite number of newtons >= 0",
            ),
            (f"push.{grid}.forces.count", lambda x: x >= 1, "a whole number >= 1"),
            (f"push.{grid}.directions", lambda x: x >= 1, "a whole number >= 1"),
            (f"push.{grid}.first_direction", _is_number, "a finite number of degrees"),
        )
    ),
    ("trial.max_steps", lambda x: isinstance(x, int) and x >= 1, "a whole number of steps >= 1"),
    *(
        (f"controller.swing.{key}", lambda x: _is_number(x) and x > 0, "a finite number > 0")
        for key in ("duration", "short_duration", "long_travel")
    ),
    ("controller.swing.short_travel", lambda x: _is_number(x) and x >= 0, "a finite number >= 0"),
    (
        "controller.swing.tandem_x_fraction",
        lambda x: _is_number(x) and 0 < x <= 1,
        "a fraction of the travel time in (0, 1]",
    ),
    (
        "controller.swing.tandem_x_fraction_behind",
        lambda x: x is None or (_is_number(x) and 0 < x <= 1),
        "null (tandem_x_fraction) or a fraction of the travel time in (0, 1]",
    ),
    (
        "controller.swing.follow_up_duration",
        lambda x: x is None or (_is_number(x) and x > 0),
        "null (the first step's rule) or a finite number of seconds > 0",
    ),
    (
        "controller.swing.max_step_behind",
        lambda x: x is None or (_is_number(x) and x > 0),
        "null (max_step) or a finite number of metres > 0",
    ),
    (
        "controller.stopping.next_step.stance",
        lambda x: x in ("single", "double", "auto"),
        "'single' (the trailing foot lifted, as after the first step), 'double' (both feet down)"
        " or 'auto' (both where the two soles hold the capture point and the new one does not)",
    ),
    (
        "controller.stopping.next_step.auto_margin",
        lambda x: _is_number(x) and x >= 0,
        "a finite number of metres >= 0",
    ),
    (
        "push.target.rule",
        lambda x: x in ("centroid", "reachable", "deepest"),
        "'centroid' (the paper's), 'reachable' or 'deepest' (evaluation.capture_target)",
    ),
    ("push.target.tolerance", lambda x: _is_number(x) and x >= 0, "a finite number of metres >= 0"),
    (
        "push.target.fallback",
        lambda x: x in ("none", "least_error"),
        "'none' (a push with no capture region teaches nothing) or 'least_error'",
    ),
    (
        "controller.stepping.crossing_window",
        lambda x: _is_number(x) and x >= 0,
        "a finite number of seconds >= 0 (0: off)",
    ),
    (
        "controller.stepping.far_side_turn_time",
        lambda x: _is_number(x) and x > 0,
        "a finite number of seconds > 0",
    ),
    *(
        (f"controller.stepping.hop.{key}", lambda x: _is_number(x) and x > 0, "a finite number > 0")
        for key in ("push_time", "flight_time", "hold_kp", "hold_kd")
    ),
    *(
        (
            f"controller.stepping.hop.{key}",
            lambda x: _is_number(x) and x >= 0,
            "a finite number >= 0",
        )
        for key in ("window", "push_acc", "clearance", "depth", "free_lift", "flight_time_forward")
    ),
    *(
        (
            f"controller.stepping.hop.{key}",
            lambda x: x is None or (_is_number(x) and x >= 0),
            "null (no limit) or a finite number of metres >= 0",
        )
        for key in ("max_ahead", "max_behind")
    ),
    (
        "controller.stepping.hop.directions",
        lambda x: (
            x is None or (len(x) == 2 and all(map(_is_number, x)) and -180 <= x[0] <= x[1] <= 180)
        ),
        "null (any direction) or [min, max] degrees with -180 <= min <= max <= 180",
    ),
    *(
        (
            f"controller.stepping.hop.{key}",
            lambda x: _is_number(x) and 0 < x <= 1,
            "a fraction of the flight time in (0, 1]",
        )
        for key in ("rise_fraction", "down_fraction")
    ),
    (
        "controller.stopping.cmp.max_offset",
        lambda x: _is_number(x) and x >= 0,
        "a finite number of metres >= 0",
    ),
    (
        "controller.stopping.cmp.max_tilt",
        lambda x: _is_number(x) and 0 <= x <= 90,
        "a number of degrees in [0, 90]",
    ),
    (
        "learner.learn_from",
        lambda x: x in ("outcome", "first_step", "single_step"),
        "'outcome' (the trial's outcome), 'first_step' (a first stance that handed over failed) "
        "or 'single_step' (a trial that handed over teaches nothing)",
    ),
    (
        "learner.anti_windup",
        lambda x: x is None or (_is_number(x) and x >= 0),
        "null (off: the paper's rule) or a finite number of metres >= 0",
    ),
    ("push.test.random.count", lambda x: x >= 1, "a whole number of pushes >= 1"),
    ("grid_sheet.columns", lambda x: x >= 1, "a whole number of panels per row >= 1"),
    ("push.offsets.n", lambda x: x >= 1, "a whole number of offsets per axis >= 1"),
    ("push.offsets.span", lambda x: _is_number(x) and x >= 0, "a finite number of metres >= 0"),
    ("push.forces.min", lambda x: _is_number(x) and x >= 0, "a finite number of newtons >= 0"),
    ("push.forces.max", lambda x: _is_number(x) and x >= 0, "a finite number of newtons >= 0"),
    ("push.directions.min", _is_number, "a finite number of degrees"),
    ("push.directions.max", _is_number, "a finite number of degrees"),
    ("grid.n", lambda x: x >= 1, "a whole number of offsets per axis >= 1"),
    ("grid.span", lambda x: _is_number(x) and x >= 0, "a finite number of metres >= 0"),
    ("evaluate.oracle_grid.n", lambda x: x is None or x >= 1, "null or a whole number >= 1"),
    ("evaluate.oracle_wide.n", lambda x: x >= 1, "a whole number of offsets per axis >= 1"),
    (
        "evaluate.oracle_wide.span",
        lambda x: _is_number(x) and x >= 0,
        "a finite number of metres >= 0",
    ),
    ("evaluate.oracle_wide.columns", lambda x: x >= 1, "a whole number of panels per row >= 1"),
    (
        "evaluate.support_lost_after",
        lambda x: _is_number(x) and x > 0,
        "a finite number of seconds > 0",
    ),
    ("online.phases.pre", lambda x: x >= 0, "a whole number of trials >= 0"),
    ("online.phases.learn", lambda x: x >= 0, "a whole number of trials >= 0"),
    ("online.phases.post", lambda x: x >= 0, "a whole number of trials >= 0"),
    ("parallel.n_jobs", lambda x: x != 0, "a number of processes >= 1, or -1 for all cores"),
    ("parallel.batch_size", lambda x: x >= 1, "a whole number of trials per task >= 1"),
)


class ConfigError(ValueError):
    """A config value that cannot work (the message names the key, the value, what is allowed).

    The ``pushrec`` command reports it in one line (exit code 2) instead of a traceback.
    """


def validate(cfg: Any) -> None:
    """Check the values a run's trials are built from, before any trial runs.

    Raises:
        ConfigError: naming the key, the value and what is allowed.
    """
    from omegaconf import OmegaConf

    problems = []
    for key, ok, allowed in _RULES:
        value = OmegaConf.select(cfg, key, default=_ABSENT)
        if value is _ABSENT:
            continue
        try:
            good = bool(ok(value))
        except TypeError:
            good = False
        if not good:
            problems.append(f"{key}={value!r}: expected {allowed}")
    for block in ("push.train.forces", "push.test.forces", "push.forces", "push.directions"):
        lo = OmegaConf.select(cfg, f"{block}.min", default=None)
        hi = OmegaConf.select(cfg, f"{block}.max", default=None)
        if _is_number(lo) and _is_number(hi) and lo > hi:
            problems.append(f"{block}: min={lo!r} > max={hi!r}: expected min <= max")
    lo = OmegaConf.select(cfg, "controller.swing.short_travel", default=None)
    hi = OmegaConf.select(cfg, "controller.swing.long_travel", default=None)
    if _is_number(lo) and _is_number(hi) and lo >= hi:
        problems.append(
            f"controller.swing: short_travel={lo!r} >= long_travel={hi!r}: expected "
            "short_travel < long_travel"
        )
    rise = OmegaConf.select(cfg, "controller.stepping.hop.rise_fraction", default=None)
    down = OmegaConf.select(cfg, "controller.stepping.hop.down_fraction", default=None)
    if _is_number(rise) and _is_number(down) and down < rise:
        problems.append(
            f"controller.stepping.hop: down_fraction={down!r} < rise_fraction={rise!r}: expected "
            "the descent to start after the rise (down_fraction >= rise_fraction)"
        )
    if problems:
        raise ConfigError("bad config value(s):\n  " + "\n  ".join(problems))


_ABSENT = object()

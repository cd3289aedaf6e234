"""MLflow tracking: one MLflow run per experiment run, logged by the parent process only.

An explicit :class:`mlflow.tracking.MlflowClient` (never the process-global active run). A run
is named after what differs (``offline/gp``, ``offline/knn@pybullet``, ``online/rbf seed=1``)
and tagged with the experiment, learner, backends, push seed, code version
(``mlflow.source.git.commit``), a fingerprint of the resolved config and the overrides. It
holds the flattened resolved config as params, the summary's numbers as metrics, per-step
series (the on-line learning curve) as metric histories, the figures under ``figures/`` and the
rest of the run directory as artifacts; it ends FAILED, with the error, if the experiment
raises. Experiments are tagged so that MLflow 3 opens them on their runs table. The default
store is embedded: SQLite under ``outputs/`` with artifacts beside it.
"""

from __future__ import annotations

import hashlib
import json
import logging
import math
import subprocess
import time
from collections.abc import Iterable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from omegaconf import DictConfig, OmegaConf

import pushrec

log = logging.getLogger(__name__)

MAX_PARAM = 6000  # characters MLflow keeps of a parameter value
MAX_TAG = 5000  # characters MLflow keeps of a tag value
MAX_NAME = 120  # characters of a run name (the runs table shows about this much)
BATCH_METRICS = 1000  # MLflow's limit of metrics per log_batch call
BATCH_PARAMS = 100  # MLflow's limit of params per log_batch call
# MLflow 3's UI reads this experiment tag to choose its view: the runs table for model
# development, the GenAI traces view otherwise (values from mlflow/server/js: ExperimentKind).
EXPERIMENT_KIND_TAG = "mlflow.experimentKind"
EXPERIMENT_KIND = "custom_model_development"
# Config groups and blocks whose overrides change no result: left out of run names.
QUIET = ("hydra", "tracking", "cache", "parallel", "objective", "record", "render")
FIGURE_SUFFIXES = (".png",)  # run-directory files logged under figures/


class TrackingUnavailable(RuntimeError):
    """The tracking store or server could not be reached (raised before any trial runs)."""


@dataclass
class History:
    """Metrics over steps, sent to MLflow as metric histories (step = index in the series)."""

    series: dict[str, list[float]] = field(default_factory=dict)

    def add(self, name: str, values: Iterable[float]) -> None:
        """Record ``values[i]`` as metric ``name`` at step ``i``."""
        self.series[name] = [float(v) for v in values]


@dataclass
class Record:
    """What the tracked block hands back: the summary, per-step series, the MLflow run."""

    summary: dict[str, Any] | None = None
    history: History = field(default_factory=History)
    run_id: str | None = None
    uri: str | None = None
    experiment: str | None = None


def flatten(node: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """Nested mappings as dotted keys (lists stay values)."""
    out: dict[str, Any] = {}
    for k, v in node.items():
        key = f"{prefix}{k}"
        if isinstance(v, Mapping):
            out.update(flatten(v, key + "."))
        else:
            out[key] = v
    return out


def numeric_metrics(summary: Mapping[str, Any]) -> dict[str, float]:
    """The finite numbers of a (flattened) summary."""
    out: dict[str, float] = {}
    for k, v in flatten(summary).items():
        if isinstance(v, int | float) and math.isfinite(float(v)):  # bools are ints
            out[k] = float(v)
    return out


def _uri(uri: str) -> str:
    """Make a relative ``sqlite:///`` path absolute (so every job of a run finds one store)."""
    prefix = "sqlite:///"
    if uri.startswith(prefix) and not uri.startswith(prefix + "/"):
        path = Path(uri[len(prefix) :]).resolve()
        path.parent.mkdir(parents=True, exist_ok=True)
        return prefix + str(path)
    return uri


def _short(value: str) -> str:
    """A value for a run name: a path by its file name, a long decimal to 4 digits."""
    if "/" in value:
        return Path(value).name
    try:
        number = float(value)
    except ValueError:
        return value
    return f"{number:.4g}" if "." in value and len(value) > 6 else value


def run_name(cfg: DictConfig, overrides: Sequence[str]) -> str:
    """``<experiment>/<learner>[@<backend>] [test@<backend>] [key=value …]`` from the overrides.

    Args:
        cfg: the composed config.
        overrides: the job's command-line overrides (``hydra.overrides.task``); the backend
            shows when it was chosen, any other override that can change a result as its last
            key component and value (``push.seed=1`` → ``seed=1``; a switch by the block it
            switches: ``push.test.random.enabled=true`` → ``random=true``).
    """
    from hydra.core.override_parser.overrides_parser import OverridesParser

    name = f"{cfg.experiment.name}/{cfg.learner.get('name', 'none')}"
    extras = []
    for o in OverridesParser.create().parse_overrides(list(overrides)):
        key = o.key_or_group
        if o.is_hydra_override() or key in ("experiment", "learner"):
            continue
        if key.split(".")[0].split("/")[0] in QUIET:
            continue
        if o.is_delete():
            extras.append(f"~{key.rsplit('.', 1)[-1]}")
        elif key == "backend":
            name += f"@{o.get_value_element_as_str()}"
        elif key == "test_backend":
            extras.append(f"test@{o.get_value_element_as_str()}")
        else:
            # A switch reads by what it switches: push.test.random.enabled=true → random=true.
            parts = key.split(".")
            leaf = parts[-2] if parts[-1] == "enabled" and len(parts) > 1 else parts[-1]
            extras.append(f"{leaf}={_short(o.get_value_element_as_str())}")
    full = " ".join([name, *extras])
    return full if len(full) <= MAX_NAME else full[: MAX_NAME - 1] + "…"


def config_fingerprint(resolved: Mapping[str, Any]) -> str:
    """12 hex digits of SHA-256 over the resolved config, less the blocks that change no result.

    Two runs with one fingerprint ran the same experiment (whatever their store, cache or
    number of jobs).
    """
    body = {k: v for k, v in resolved.items() if k not in QUIET}
    text = json.dumps(body, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:12]


def git_state(path: Path | None = None) -> tuple[str, bool] | None:
    """(commit, uncommitted changes?) of the git checkout that holds pushrec, or None.

    None when the package is not a tracked file of a git checkout (an installed wheel) or git
    is missing.
    """
    src = Path(path or pushrec.__file__).resolve()
    where = src.parent

    def git(*args: str) -> str:
        return subprocess.run(
            ["git", "-C", str(where), *args], capture_output=True, text=True, check=True, timeout=10
        ).stdout.strip()

    try:
        git("ls-files", "--error-unmatch", src.name)
        commit = git("rev-parse", "HEAD")
        dirty = bool(git("status", "--porcelain"))
    except (OSError, subprocess.SubprocessError):
        return None
    return commit, dirty


def run_tags(
    cfg: DictConfig,
    resolved: Mapping[str, Any],
    *,
    overrides: Sequence[str] = (),
    sweep: Sequence[str] = (),
    command: str = "",
    launched_by: str | None = None,
    choices: Mapping[str, Any] | None = None,
) -> dict[str, str]:
    """The tags of a run: what it ran, with which code, from which command.

    Args:
        cfg: the composed config.
        resolved: ``cfg`` resolved to plain containers.
        overrides: the job's overrides.
        sweep: the multirun's sweep overrides (``learner=gp,knn``), empty for a single run.
        command: the command line that reproduces this run.
        launched_by: the multirun command this run is one job of.
        choices: Hydra's config-group choices (``hydra.runtime.choices``).
    """
    choices = choices or {}
    backend = str(choices.get("backend") or str(cfg.backend._target_).rsplit(".", 1)[-1])
    test_backend = choices.get("test_backend") or backend
    push = cfg.get("push") or {}
    tags = {
        "experiment": str(cfg.experiment.name),
        "learner": str(cfg.learner.get("name", "none")),
        "backend": backend,
        "test_backend": str(test_backend),
        "push.seed": str(push.get("seed", "none")),
        "config_hash": config_fingerprint(resolved),
        "pushrec.version": pushrec.__version__,
        "overrides": " ".join(overrides) or "(none)",
        "mlflow.source.name": "pushrec",
        "mlflow.source.type": "LOCAL",
    }
    if command:
        tags["mlflow.note.content"] = f"`{command}`"
    git = git_state()
    if git is None:
        tags["git_dirty"] = "unknown (not a git checkout)"
    else:
        tags["mlflow.source.git.commit"], dirty = git[0], git[1]
        tags["git_dirty"] = str(dirty).lower()
    if launched_by:
        tags["multirun"] = launched_by
    if sweep:
        tags["sweep"] = " ".join(sweep)
    if cfg.get("objective"):
        tags["objective"] = str(cfg.objective)
    return {k: v[:MAX_TAG] for k, v in tags.items()}


@contextmanager
def _creation_lock(uri: str) -> Iterator[None]:
    """An exclusive file lock beside an embedded (SQLite) store while it is opened.

    Two jobs of a multirun that start at once would otherwise both create its tables (or the
    same experiment): one of them waits for the other instead.
    """
    prefix = "sqlite:///"
    if not uri.startswith(prefix):
        yield
        return
    import fcntl

    with open(uri[len(prefix) :] + ".lock", "a") as fh:
        fcntl.flock(fh, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(fh, fcntl.LOCK_UN)


class Tracker:
    """One MLflow run.

    Args:
        uri: tracking URI (``sqlite:///outputs/mlflow.db``, ``http://host:5000``, …).
        artifact_root: folder for the artifacts of a new experiment (embedded store only).
        experiment: MLflow experiment name (multirun jobs share it).
        run_name: name of this run.
        tags: the run's tags.

    Raises:
        TrackingUnavailable: the store or server did not answer.
    """

    def __init__(
        self,
        *,
        uri: str,
        artifact_root: str,
        experiment: str,
        run_name: str,
        tags: Mapping[str, str] | None = None,
    ) -> None:
        from mlflow.tracking import MlflowClient

        self.uri = _uri(uri)
        self.experiment = experiment
        try:
            with _creation_lock(self.uri):  # concurrent multirun jobs: one creates, others wait
                self.client = MlflowClient(tracking_uri=self.uri)
                exp_id = self._experiment(experiment, artifact_root)
            self.experiment_id = exp_id
        except Exception as exc:  # any failure of the first contact: say where, and the way out
            reason = " ".join(str(exc).split())[:160]
            raise TrackingUnavailable(
                f"MLflow tracking at {self.uri} did not answer ({type(exc).__name__}: {reason}); "
                "start it or point tracking.uri elsewhere, or run without tracking: tracking=none"
            ) from exc
        run = self.client.create_run(exp_id, run_name=run_name, tags=dict(tags or {}))
        self.run_id = run.info.run_id

    def _experiment(self, name: str, artifact_root: str) -> str:
        """The experiment's id, created (or tagged) to open on its runs table."""
        from mlflow.exceptions import MlflowException

        exp = self.client.get_experiment_by_name(name)
        if exp is None:
            location = Path(artifact_root).resolve().as_uri() if artifact_root else None
            try:
                return self.client.create_experiment(
                    name, artifact_location=location, tags={EXPERIMENT_KIND_TAG: EXPERIMENT_KIND}
                )
            except MlflowException:  # another job created it first
                exp = self.client.get_experiment_by_name(name)
                if exp is None:
                    raise
        kind = exp.tags.get(EXPERIMENT_KIND_TAG)
        if kind is None or kind.endswith("_inferred") or kind == "no_inferred_type":
            self.client.set_experiment_tag(exp.experiment_id, EXPERIMENT_KIND_TAG, EXPERIMENT_KIND)
        return str(exp.experiment_id)

    def log_params(self, params: Mapping[str, Any]) -> None:
        """Log parameters in batches (values truncated to what MLflow keeps)."""
        from mlflow.entities import Param

        items = [Param(k, str(v)[:MAX_PARAM]) for k, v in params.items()]
        for i in range(0, len(items), BATCH_PARAMS):
            self.client.log_batch(self.run_id, params=items[i : i + BATCH_PARAMS])

    def log_metrics(self, metrics: Mapping[str, float]) -> None:
        """Log metrics at step 0, in batches."""
        from mlflow.entities import Metric

        now = int(time.time() * 1000)
        self._send([Metric(k, v, now, 0) for k, v in metrics.items()])

    def log_history(self, history: History) -> None:
        """Log each series as a metric history, one point per step, in batches."""
        from mlflow.entities import Metric

        now = int(time.time() * 1000)
        items = [
            Metric(name, v, now, step)
            for name, values in history.series.items()
            for step, v in enumerate(values)
            if math.isfinite(v)
        ]
        self._send(items)

    def _send(self, items: list[Any]) -> None:
        for i in range(0, len(items), BATCH_METRICS):
            self.client.log_batch(self.run_id, metrics=items[i : i + BATCH_METRICS])

    def log_artifacts(self, folder: Path) -> None:
        """Copy a folder into the run's artifacts, its figures under ``figures/``."""
        for path in sorted(folder.iterdir()):
            if path.is_dir():
                self.client.log_artifacts(self.run_id, str(path), artifact_path=path.name)
            elif path.suffix in FIGURE_SUFFIXES:
                self.client.log_artifact(self.run_id, str(path), artifact_path="figures")
            else:
                self.client.log_artifact(self.run_id, str(path))

    def end(self, status: str, error: str | None = None) -> None:
        """Finish the run (``FINISHED``, ``FAILED`` or ``KILLED``)."""
        if error:
            self.client.set_tag(self.run_id, "error", error[:MAX_TAG])
        self.client.set_terminated(self.run_id, status=status)


@contextmanager
def tracked(
    cfg: DictConfig,
    out_dir: Path,
    *,
    overrides: Sequence[str] = (),
    sweep: Sequence[str] = (),
    command: str = "",
    launched_by: str | None = None,
    choices: Mapping[str, Any] | None = None,
) -> Iterator[Record]:
    """Track one experiment run; the caller fills the yielded record's summary and history.

    The MLflow run is opened (and the store reached) before the block runs, so an unreachable
    server fails before any trial. On leaving the block the summary's numbers, the history and
    the run directory are logged.

    Raises:
        TrackingUnavailable: the store or server did not answer.
    """
    tc = cfg.tracking
    if not tc.enabled:
        yield Record()
        return
    resolved = OmegaConf.to_container(cfg, resolve=True)
    assert isinstance(resolved, dict)
    tracker = Tracker(
        uri=str(tc.uri),
        artifact_root=str(tc.artifact_root),
        experiment=str(tc.experiment),
        run_name=run_name(cfg, overrides),
        tags=run_tags(
            cfg,
            resolved,
            overrides=overrides,
            sweep=sweep,
            command=command,
            launched_by=launched_by,
            choices=choices,
        ),
    )
    log.info("MLflow run %s in %s", tracker.run_id, tracker.uri)
    tracker.log_params(flatten(resolved))
    record = Record(run_id=tracker.run_id, uri=tracker.uri, experiment=tracker.experiment)
    try:
        yield record
    except KeyboardInterrupt:
        tracker.end("KILLED", error="KeyboardInterrupt")
        raise
    except BaseException as exc:
        tracker.end("FAILED", error=f"{type(exc).__name__}: {exc}")
        raise
    tracker.log_metrics(numeric_metrics(record.summary or {}))
    tracker.log_history(record.history)
    if out_dir.is_dir():
        tracker.log_artifacts(out_dir)
    tracker.end("FINISHED")
    log.info(
        "MLflow: %s; its runs: %s",
        ui_command(tracker.uri),
        runs_page(
            tracker.experiment_id, *([tracker.uri] if tracker.uri.startswith("http") else [])
        ),
    )


def ui_command(uri: str) -> str:
    """The command that serves the UI of a store (the URI itself for a server)."""
    return f"mlflow ui --backend-store-uri {uri}" if uri.startswith("sqlite:") else uri


def runs_page(experiment_id: str, base: str = "http://127.0.0.1:5000") -> str:
    """The UI's page of an experiment's runs, in its model-training view.

    MLflow 3.18's UI picks its view (GenAI or model training) from its own switch in the
    sidebar or this ``workflowType`` parameter, not from the experiment's kind tag.
    """
    return f"{base}/#/experiments/{experiment_id}/runs?workflowType=machine_learning"

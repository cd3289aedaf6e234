"""MLflow tracking: one MLflow run per experiment run, logged by the parent process only.

An explicit :class:`mlflow.tracking.MlflowClient` (never the process-global active run):
the flattened resolved config as params, the summary's numbers as metrics, the run directory
(summary, tables, learner, figures, Hydra config) as artifacts. The run ends FAILED, with the
error, if the experiment raises. The default store is embedded: SQLite under ``outputs/`` with
artifacts beside it; ``mlflow ui --backend-store-uri sqlite:///outputs/mlflow.db`` opens it.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from omegaconf import DictConfig, OmegaConf

log = logging.getLogger(__name__)

MAX_PARAM = 6000  # characters MLflow keeps of a parameter value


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
    """

    def __init__(self, *, uri: str, artifact_root: str, experiment: str, run_name: str) -> None:
        from mlflow.tracking import MlflowClient

        self.uri = _uri(uri)
        with _creation_lock(self.uri):  # concurrent multirun jobs: one creates, the rest wait
            self.client = MlflowClient(tracking_uri=self.uri)
            exp = self.client.get_experiment_by_name(experiment)
            if exp is None:
                location = Path(artifact_root).resolve().as_uri() if artifact_root else None
                exp_id = self.client.create_experiment(experiment, artifact_location=location)
            else:
                exp_id = exp.experiment_id
        self.run_id = self.client.create_run(exp_id, run_name=run_name).info.run_id

    def log_params(self, params: Mapping[str, Any]) -> None:
        """Log parameters in batches (values truncated to what MLflow keeps)."""
        from mlflow.entities import Param

        items = [Param(k, str(v)[:MAX_PARAM]) for k, v in params.items()]
        for i in range(0, len(items), 100):
            self.client.log_batch(self.run_id, params=items[i : i + 100])

    def log_metrics(self, metrics: Mapping[str, float]) -> None:
        """Log metrics in one batch (step 0)."""
        from mlflow.entities import Metric

        now = 0
        items = [Metric(k, v, now, 0) for k, v in metrics.items()]
        for i in range(0, len(items), 1000):
            self.client.log_batch(self.run_id, metrics=items[i : i + 1000])

    def log_artifacts(self, folder: Path) -> None:
        """Copy a folder's files into the run's artifacts."""
        self.client.log_artifacts(self.run_id, str(folder))

    def end(self, status: str, error: str | None = None) -> None:
        """Finish the run (``FINISHED`` or ``FAILED``)."""
        if error:
            self.client.set_tag(self.run_id, "error", error[:5000])
        self.client.set_terminated(self.run_id, status=status)


@contextmanager
def tracked(cfg: DictConfig, out_dir: Path) -> Iterator[dict[str, Any]]:
    """Track one experiment run; the caller puts its summary into the yielded dict."""
    tc = cfg.tracking
    if not tc.enabled:
        yield {}
        return
    name = f"{cfg.experiment.name}:{cfg.learner.get('_target_', 'none')}".replace(
        "pushrec.learners.", ""
    )
    tracker = Tracker(
        uri=str(tc.uri),
        artifact_root=str(tc.artifact_root),
        experiment=str(tc.experiment),
        run_name=name,
    )
    log.info("MLflow run %s in %s", tracker.run_id, tracker.uri)
    resolved = OmegaConf.to_container(cfg, resolve=True)
    assert isinstance(resolved, dict)
    tracker.log_params(flatten(resolved))
    out: dict[str, Any] = {}
    try:
        yield out
    except BaseException as exc:
        tracker.end("FAILED", error=f"{type(exc).__name__}: {exc}")
        raise
    tracker.log_metrics(numeric_metrics(out.get("summary", {})))
    if out_dir.is_dir():
        tracker.log_artifacts(out_dir)
    tracker.end("FINISHED")

"""The ``pushrec`` command: a Hydra app that composes ``conf/`` and runs one experiment.

Hydra composes the config once. A composition error (a misspelt key, an unknown option, a bad
value) is reported by :func:`config_problem` in one message that names the key, the keys allowed
there and the nearest one, with exit code 2 before any trial runs; so is an unreachable tracking
server. Each run writes ``report.html`` into its run directory and returns the summary number
named by ``objective`` (a sweeper's objective, e.g. Optuna's).
"""

from __future__ import annotations

import difflib
import inspect
import logging
import os
import shlex
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any, NoReturn

os.environ.setdefault("MUJOCO_GL", "egl")  # off-screen rendering without a display

import hydra
from hydra.core.hydra_config import HydraConfig
from hydra.types import RunMode
from hydra.utils import get_method
from omegaconf import DictConfig, OmegaConf

from pushrec.cluster import open_engine
from pushrec.config import CONF_DIR, ConfigError, register, validate
from pushrec.report import write_report
from pushrec.tracking import Record, TrackingUnavailable, flatten, run_name, tracked

log = logging.getLogger("pushrec")
register()


def config_problem(exc: BaseException) -> str | None:
    """A composition error as one message, or None if ``exc`` is not one.

    An unknown key names the key, the keys allowed where it was given and the nearest one; an
    unknown option of a config group lists the options and the nearest one.
    """
    from hydra.errors import (
        ConfigCompositionException,
        MissingConfigException,
        OverrideParseException,
    )
    from omegaconf.errors import ConfigAttributeError, ConfigKeyError, ValidationError

    if isinstance(exc, MissingConfigException):
        missing, options = exc.missing_cfg_file, exc.options
        if not missing or not options:
            return str(exc)
        group, _, option = missing.rpartition("/")
        near = difflib.get_close_matches(option, options, n=1)
        hint = f" Did you mean '{group}={near[0]}'?" if near else ""
        return f"no config '{missing}'. Available options in '{group}': {list(options)}.{hint}"
    if isinstance(exc, OverrideParseException):
        what = str(exc.message).splitlines()[0]
        return f"cannot parse the override '{exc.override}': {what} (Hydra's override grammar)"
    if not isinstance(exc, ConfigCompositionException):
        return None
    cause = exc.__cause__
    if isinstance(cause, ConfigAttributeError | ConfigKeyError) and cause.full_key:
        key = str(cause.full_key)
        parent, _, leaf = key.rpartition(".")
        node = cause.parent_node
        allowed = sorted(str(k) for k in node) if isinstance(node, DictConfig) else []
        near = difflib.get_close_matches(leaf, allowed, n=1)
        hint = f" Did you mean '{parent + '.' if parent else ''}{near[0]}'?" if near else ""
        where = parent or "<root>"
        return f"unknown config key '{key}'. Allowed keys in '{where}': {allowed}.{hint}"
    if isinstance(cause, ValidationError):
        what = str(cause.msg).splitlines()[0]
        return f"bad value for '{cause.full_key}': {what} ({exc})"
    return f"{exc}" + (f": {cause}" if cause else "")


def sweep_overrides(args: Sequence[str]) -> list[str]:
    """The sweeps of a command line (``learner=gp,knn``), parsed by Hydra's own parser."""
    from hydra.core.override_parser.overrides_parser import OverridesParser
    from hydra.errors import HydraException

    candidates = [a for a in args if not a.startswith("-") and ("=" in a or a.startswith("~"))]
    try:
        parsed = OverridesParser.create().parse_overrides(candidates)
    except HydraException:
        return []
    return [o.input_line for o in parsed if o.is_sweep_override() and o.input_line]


def objective_value(summary: dict[str, Any], key: str | None) -> float | None:
    """The summary number named ``key`` (None when no objective is configured)."""
    if key is None:
        return None
    flat = flatten(summary)
    value = flat.get(key)
    if isinstance(value, bool) or not isinstance(value, int | float):
        numbers = sorted(k for k, v in flat.items() if isinstance(v, int | float))
        _usage(f"objective={key} is not a number of this summary; numbers: {numbers}")
    return float(value)


def _usage(message: str) -> NoReturn:
    """Stop the whole command (every job of a multirun) with one line and exit code 2."""
    print(f"pushrec: {message}", file=sys.stderr)
    sys.exit(2)  # SystemExit passes through Hydra's launchers: no further job starts


def _takes_history(experiment: Any) -> bool:
    """Whether an experiment reports per-step series (a ``history`` keyword)."""
    return "history" in inspect.signature(experiment).parameters


@hydra.main(version_base="1.3", config_path=str(CONF_DIR), config_name="config")
def _app(cfg: DictConfig) -> float | None:
    """Run ``cfg.experiment`` in the Hydra run directory; print that directory last.

    Returns:
        The summary number named by ``cfg.objective``, or None.
    """
    hc = HydraConfig.get()
    out_dir = Path(hc.runtime.output_dir)
    overrides = list(hc.overrides.task)
    multirun = hc.mode == RunMode.MULTIRUN
    objective = cfg.get("objective")
    if objective is None and "optuna" in str(hc.sweeper.get("_target_", "")).lower():
        _usage("an Optuna sweep needs objective=<summary key>, e.g. objective=test.learned.stopped")
    command = shlex.join(["pushrec", *overrides])
    launched_by = shlex.join(["pushrec", *sys.argv[1:]]) if multirun else None
    target = str(cfg.experiment._target_)
    try:
        validate(cfg)  # bad pushes, protocols and job counts fail here, before any trial
    except ConfigError as exc:
        _usage(str(exc))
    log.info("experiment %s: %s", cfg.experiment.name, target)
    experiment = get_method(target)
    record: Record
    try:
        with (
            tracked(
                cfg,
                out_dir,
                overrides=overrides,
                sweep=sweep_overrides(sys.argv[1:]) if multirun else [],
                command=command,
                launched_by=launched_by,
                choices=OmegaConf.to_container(hc.runtime.choices),  # type: ignore[arg-type]
            ) as record,
            open_engine(cfg.parallel),
        ):  # one cluster per run
            extra = {"history": record.history} if _takes_history(experiment) else {}
            record.summary = experiment(cfg, out_dir, **extra)
            write_report(
                out_dir,
                title=run_name(cfg, overrides),
                command=command,
                launched_by=launched_by,
                summary=record.summary or {},
                config_yaml=OmegaConf.to_yaml(cfg, resolve=True),
                tracking=(
                    f"experiment '{record.experiment}', run {record.run_id} ({record.uri})"
                    if record.run_id
                    else None
                ),
            )
    except (TrackingUnavailable, ConfigError) as exc:  # the MLflow run, if any, ended FAILED
        _usage(str(exc))
    print(out_dir)
    return objective_value(record.summary or {}, objective)


def main() -> None:
    """Entry point: run the app; a composition error is one clear message and exit code 2."""
    # Hydra then hands composition errors up to us instead of printing its own message (and
    # shows an experiment's errors with their full traceback).
    os.environ["HYDRA_FULL_ERROR"] = "1"
    try:
        _app()
    except Exception as exc:
        problem = config_problem(exc)
        if problem is None:
            raise
        print(f"pushrec: {problem}", file=sys.stderr)
        sys.exit(2)


if __name__ == "__main__":
    main()

"""The ``pushrec`` command: a Hydra app that composes ``conf/`` and runs one experiment."""

from __future__ import annotations

import difflib
import logging
import os
import sys
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")  # off-screen rendering without a display

import hydra
from hydra.core.hydra_config import HydraConfig
from hydra.utils import get_method
from omegaconf import DictConfig, OmegaConf

from pushrec.cluster import open_engine
from pushrec.config import CONF_DIR, register
from pushrec.tracking import tracked

log = logging.getLogger("pushrec")
register()


def _first_of_sweep(value: str) -> str:
    """``a,b,c`` → ``a`` (outside brackets), so a multirun's overrides can be checked."""
    depth = 0
    for i, ch in enumerate(value):
        depth += ch in "[({"
        depth -= ch in "])}"
        if ch == "," and depth == 0:
            return value[:i]
    return value


def check_overrides(args: list[str]) -> str | None:
    """Compose the config with the command line's overrides; a message if a key is wrong.

    The message names the bad key, the keys allowed where it was given and the nearest one.
    """
    from hydra import compose, initialize_config_dir
    from hydra.errors import ConfigCompositionException, MissingConfigException

    overrides = []
    for a in args:
        if a.startswith("-") or "=" not in a or a.startswith("hydra"):
            continue
        key, value = a.split("=", 1)
        overrides.append(f"{key}={_first_of_sweep(value)}")
    try:
        with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
            compose(config_name="config", overrides=overrides)
    except MissingConfigException as exc:
        return str(exc)
    except (AssertionError, ValueError, TypeError):
        return None  # not a key problem: Hydra itself reports it below
    except ConfigCompositionException as exc:
        msg = str(exc.__cause__ or exc)
        bad = next(
            (o.split("=", 1)[0] for o in overrides if f"'{o.split('=', 1)[0]}'" in str(exc)), None
        )
        if bad is None:
            return msg
        parent, _, leaf = bad.lstrip("+~").rpartition(".")
        with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
            base = compose(
                config_name="config",
                overrides=[o for o in overrides if not o.startswith(bad + "=")],
            )
        node = OmegaConf.select(base, parent) if parent else base
        allowed = sorted(node.keys()) if isinstance(node, DictConfig) else []
        near = difflib.get_close_matches(leaf, allowed, n=1)
        hint = f" Did you mean '{parent + '.' if parent else ''}{near[0]}'?" if near else ""
        where = parent or "<root>"
        return f"unknown config key '{bad}'. Allowed keys in '{where}': {allowed}.{hint}\n{msg}"
    return None


@hydra.main(version_base="1.3", config_path=str(CONF_DIR), config_name="config")
def _app(cfg: DictConfig) -> None:
    """Run ``cfg.experiment`` in the Hydra run directory; print that directory last."""
    out_dir = Path(HydraConfig.get().runtime.output_dir)
    target = str(cfg.experiment._target_)
    log.info("experiment %s: %s", cfg.experiment.name, target)
    with tracked(cfg, out_dir) as record, open_engine(cfg.parallel):  # one cluster per run
        record["summary"] = get_method(target)(cfg, out_dir)
    print(out_dir)


def main() -> None:
    """Entry point: check the overrides (a clear error before any trial runs), then run."""
    problem = check_overrides(sys.argv[1:])
    if problem is not None:
        print(f"pushrec: {problem}", file=sys.stderr)
        sys.exit(2)
    _app()


if __name__ == "__main__":
    main()

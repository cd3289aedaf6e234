"""The ``pushrec`` command: a Hydra app that composes ``conf/`` and runs one experiment."""

from __future__ import annotations

import logging
import os
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")  # off-screen rendering without a display

import hydra
from hydra.core.hydra_config import HydraConfig
from hydra.utils import get_method
from omegaconf import DictConfig

from pushrec.config import register

log = logging.getLogger("pushrec")
register()
# conf/ sits at the repository root, beside src/ (install with ``pip install -e .``).
CONF_DIR = Path(__file__).resolve().parents[2] / "conf"


@hydra.main(version_base="1.3", config_path=str(CONF_DIR), config_name="config")
def main(cfg: DictConfig) -> None:
    """Run ``cfg.experiment`` in the Hydra run directory; print that directory last."""
    out_dir = Path(HydraConfig.get().runtime.output_dir)
    target = str(cfg.experiment._target_)
    log.info("experiment %s: %s", cfg.experiment.name, target)
    get_method(target)(cfg, out_dir)
    print(out_dir)


if __name__ == "__main__":
    main()

"""Experiments: each ``run(cfg, out_dir)`` composes the library, nothing more."""

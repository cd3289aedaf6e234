"""Learners of the offset from the LIPM capture point (one module, one YAML each)."""

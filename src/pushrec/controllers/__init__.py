"""Stepping and Stopping Control Systems and their shared helpers."""

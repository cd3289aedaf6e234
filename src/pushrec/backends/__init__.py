"""Simulator backends behind one protocol (:mod:`pushrec.backends.base`)."""

"""pushrec: learning capture points for humanoid push recovery."""

__version__ = "0.1.0"

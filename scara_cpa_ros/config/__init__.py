"""Configuration files shipped with the package: campaign plans and robot descriptions."""

from importlib.resources import files
from pathlib import Path


def config_file(name: str) -> Path:
    """Path of a shipped configuration file, e.g. config_file("paper_plan.yaml")."""
    return Path(str(files(__name__) / name))

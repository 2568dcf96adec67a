"""Shared start-up of the stage scripts: logging, and reading one section of params.yaml."""

import logging
import sys

from spcomapgan.core.config import section


def main_section(name: str) -> dict:
    logging.basicConfig(level=logging.INFO, format="%(levelname)s %(name)s: %(message)s", stream=sys.stderr)
    return section(name)

"""A small base for CLI commands: each command registers its own sub-parser."""

from __future__ import annotations

import argparse
from abc import ABC, abstractmethod


class Command(ABC):
    """One top-level ``placebot`` command."""

    name: str
    help: str

    @abstractmethod
    def add_arguments(self, parser: argparse.ArgumentParser) -> None:
        """Declare the command's arguments (and sub-commands)."""

    @abstractmethod
    def run(self, args: argparse.Namespace) -> int:
        """Run the command; return the exit code."""

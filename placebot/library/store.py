"""The library folder: add (atomically), list, show and remove entries.

An entry is written into a hidden temporary folder beside the others (every file fsynced),
then renamed into place in one step: a reader sees the whole entry or none of it, and an
interrupted or failed add leaves nothing behind (stale temporary folders of a crashed add are
swept by the next add). Replacing an entry renames the old one aside first and removes it
only after the new one is in place.
"""

from __future__ import annotations

import json
import logging
import os
import shutil
import tempfile
import time
from pathlib import Path
from typing import Any

from placebot.errors import choices
from placebot.io.atomic import check_writable_dir
from placebot.library.config import LibraryConfig
from placebot.library.entry import AddRequest, Entry, build_entry
from placebot.library.errors import LibraryError
from placebot.shapes.base import Kind
from placebot.shapes.library_shape import MANIFEST, entry_names, has_entry, read_manifest

log = logging.getLogger(__name__)

TMP_PREFIX = ".adding-"
OLD_PREFIX = ".removing-"


class Library:
    """The entries in ``config.path``."""

    def __init__(self, config: LibraryConfig | None = None) -> None:
        self.config = config or LibraryConfig()
        self.root = self.config.path

    def names(self, kind: Kind | None = None) -> tuple[str, ...]:
        return entry_names(kind, self.root)

    def manifest(self, name: str) -> dict[str, Any]:
        """Entry ``name``'s manifest; an error listing the entries if there is none."""
        return read_manifest(name, self.root)

    def entries(self, kind: Kind | None = None) -> list[dict[str, Any]]:
        return [self.manifest(n) for n in self.names(kind)]

    def add(self, req: AddRequest, replace: bool = False) -> dict[str, Any]:
        """Check, decompose and store ``req``'s mesh; its manifest. An existing name is an error
        unless ``replace``."""
        if has_entry(req.name, self.root) and not replace:
            raise LibraryError(
                f"the library already has an entry {req.name!r}; remove it first "
                f"('placebot library remove {req.name}') or add with --replace"
            )
        entry = build_entry(req, self.config)
        self.write(entry, replace)
        return entry.manifest

    def write(self, entry: Entry, replace: bool = False) -> Path:
        """Write ``entry`` atomically (see the module)."""
        root = check_writable_dir(self.root)
        self._sweep()
        tmp = Path(tempfile.mkdtemp(prefix=f"{TMP_PREFIX}{entry.name}-", dir=root))
        try:
            for fname, data in sorted(entry.files.items()) + [
                (MANIFEST, (json.dumps(entry.manifest, indent=2) + "\n").encode())
            ]:
                with open(tmp / fname, "wb") as fh:
                    fh.write(data)
                    fh.flush()
                    os.fsync(fh.fileno())
            os.chmod(tmp, 0o755)
            final = root / entry.name
            old = None
            if final.exists():
                if not replace:
                    raise LibraryError(f"the library already has an entry {entry.name!r}")
                old = Path(tempfile.mkdtemp(prefix=f"{OLD_PREFIX}{entry.name}-", dir=root))
                os.rename(final, old / entry.name)
            os.rename(tmp, final)
            _fsync_dir(root)
        except BaseException:
            shutil.rmtree(tmp, ignore_errors=True)
            raise
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
        log.info("library entry %s written to %s", entry.name, final)
        return final

    def remove(self, name: str) -> Path:
        """Remove entry ``name`` (renamed aside in one step, then deleted)."""
        if not has_entry(name, self.root):
            raise LibraryError(
                f"no library entry {name!r} in {str(self.root)!r}; entries: {choices(self.names()) or 'none'}"
            )
        old = Path(tempfile.mkdtemp(prefix=f"{OLD_PREFIX}{name}-", dir=self.root))
        os.rename(self.root / name, old / name)
        shutil.rmtree(old, ignore_errors=True)
        return self.root / name

    def _sweep(self) -> None:
        """Remove what a crashed add or remove left (hidden temporary folders)."""
        for d in self.root.iterdir():
            if d.is_dir() and (d.name.startswith(TMP_PREFIX) or d.name.startswith(OLD_PREFIX)):
                try:
                    age = d.stat().st_mtime
                except OSError:
                    continue
                if age < time.time() - 3600.0:  # an hour old: not an add still running
                    shutil.rmtree(d, ignore_errors=True)


def _fsync_dir(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)

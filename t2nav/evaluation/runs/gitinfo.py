"""Which code a run used: the kit's git commit and whether its tree was clean.

- The **kit's repository** is the git work tree holding the imported ``t2nav`` package
  (:func:`repo_root`); outside git (an installed wheel) every answer is ``None``.
- **Clean** means ``git status --porcelain --untracked-files=all`` lists nothing, apart from
  paths under the folders a run writes into (``exclude``): a resumed ``reproduce`` into
  ``data/results/...`` must not call its own half-written output a dirty tree. Untracked files
  count as dirt, since a new module changes what runs.
- :func:`commit_known` and :func:`is_ancestor` check a recorded commit against the history
  (``git cat-file -e`` and ``git merge-base --is-ancestor``).

Introduced in notebook 06.
"""

from __future__ import annotations

import functools
import os
import subprocess
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

#: The kit's package folder (``t2nav/``), whose repository the run records.
PACKAGE_DIR = Path(__file__).resolve().parents[2]


@dataclass(frozen=True)
class RunProvenance:
    """The code a run started from.

    Attributes
    ----------
    git_commit : str (40 hex) or None outside git
    tree_clean : bool or None outside git
    dirty : tuple of str, the paths that made the tree dirty (at most 20)

    Introduced in notebook 06.
    """

    git_commit: str | None
    tree_clean: bool | None
    dirty: tuple[str, ...] = ()


def _git(root: Path, *args: str) -> subprocess.CompletedProcess:
    env = dict(os.environ, LC_ALL="C", GIT_OPTIONAL_LOCKS="0")
    return subprocess.run(
        ["git", "-C", str(root), *args], capture_output=True, env=env, check=False
    )


@functools.lru_cache(maxsize=4)
def repo_root(start: str | None = None) -> Path | None:
    """Top of the git work tree holding ``start`` (default: the imported t2nav package).

    Introduced in notebook 06.
    """
    here = Path(start) if start else PACKAGE_DIR
    try:
        out = _git(here, "rev-parse", "--show-toplevel")
    except FileNotFoundError:  # no git executable
        return None
    if out.returncode != 0:
        return None
    return Path(out.stdout.decode().strip()).resolve()


def _under(path: str, prefixes: Sequence[str]) -> bool:
    return any(path == p or path.startswith(p.rstrip("/") + "/") for p in prefixes)


def run_provenance(exclude: Sequence[str | os.PathLike] = (), root: Path | None = None):
    """The :class:`RunProvenance` of the kit's repository now.

    Parameters
    ----------
    exclude : folders whose changes do not make the tree dirty (the run's own output)
    root : repository (default :func:`repo_root`)

    Introduced in notebook 06.
    """
    root = root if root is not None else repo_root()
    if root is None:
        return RunProvenance(None, None)
    head = _git(root, "rev-parse", "--verify", "HEAD")
    if head.returncode != 0:
        return RunProvenance(None, None)
    status = _git(root, "status", "--porcelain", "-z", "--untracked-files=all")
    if status.returncode != 0:
        return RunProvenance(head.stdout.decode().strip(), None)
    prefixes = []
    for ex in exclude:
        p = Path(ex).resolve()
        try:
            prefixes.append(p.relative_to(root).as_posix())
        except ValueError:
            continue  # outside the repository: cannot be in its status
    entries = status.stdout.decode("utf-8", "replace").split("\0")
    dirty, skip = [], False
    for entry in entries:
        if skip or not entry:
            skip = False
            continue
        code, path = entry[:2], entry[3:]
        skip = code[0] in "RC"  # a rename / copy is followed by its source path
        if not _under(path, prefixes):
            dirty.append(path)
    return RunProvenance(head.stdout.decode().strip(), not dirty, tuple(dirty[:20]))


def commit_known(commit: str, root: Path | None = None) -> bool:
    """True when ``commit`` names a commit object of the repository.

    Introduced in notebook 06.
    """
    root = root if root is not None else repo_root()
    if root is None or not commit:
        return False
    return _git(root, "cat-file", "-e", f"{commit}^{{commit}}").returncode == 0


def is_ancestor(commit: str, of: str = "HEAD", root: Path | None = None) -> bool:
    """True when ``commit`` is in the history of ``of`` (``git merge-base --is-ancestor``).

    Introduced in notebook 06.
    """
    root = root if root is not None else repo_root()
    if root is None or not commit:
        return False
    return _git(root, "merge-base", "--is-ancestor", commit, of).returncode == 0

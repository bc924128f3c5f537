"""habitat-sim's install check and import, for :mod:`t2nav.worlds.habitat`.

habitat-sim is imported only inside :func:`import_habitat_sim` (an optional heavy dependency),
so this module imports everywhere.

Introduced in notebook 05.
"""

from __future__ import annotations

import os

__all__ = ["INSTALL_HINT", "habitat_available", "has_gpu", "import_habitat_sim"]

INSTALL_HINT = (
    "habitat-sim is not installed; it has no Linux wheel on PyPI. Create the conda "
    "environment with `conda env create -f environment.yml` (Python 3.9 with "
    "habitat-sim=0.3.3 withbullet headless from -c conda-forge -c aihabitat)"
)


def has_gpu() -> bool:
    """True if an NVIDIA device node exists (else habitat-sim renders on the CPU).

    Introduced in notebook 05.
    """
    return os.path.exists("/dev/nvidiactl") or os.path.exists("/dev/nvidia0")


def import_habitat_sim():
    """Import habitat-sim (disabling its CUDA device without a GPU); ImportError with a hint.

    Introduced in notebook 05.
    """
    if not has_gpu():
        os.environ.setdefault("HSIM_DISABLE_CUDA_DEVICE", "1")
    try:
        import habitat_sim
    except ImportError as exc:  # also covers broken installs (missing magnum, glibc)
        raise ImportError(f"{INSTALL_HINT} ({exc})") from exc
    return habitat_sim


def habitat_available() -> tuple[bool, str]:
    """(True, version) if habitat-sim imports here, else (False, how to install it).

    Used by ``t2nav doctor``. Introduced in notebook 00.
    """
    try:
        hs = import_habitat_sim()
    except ImportError as exc:
        return False, str(exc)
    return True, str(getattr(hs, "__version__", "unknown version"))

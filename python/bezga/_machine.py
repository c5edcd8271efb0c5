"""What this machine can hold: a run is refused with its estimate before it allocates."""

from __future__ import annotations

import os

__all__ = ["available_memory_bytes", "check_fits"]


def available_memory_bytes() -> int | None:
    """MemAvailable from /proc/meminfo (Linux), else free physical pages; None when unknown.
    The core's check (cpp/src/planning/plan_size.cpp) reads the same."""
    try:
        with open("/proc/meminfo", "rb") as f:
            for line in f:
                if line.startswith(b"MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGESIZE")
    except (ValueError, OSError, AttributeError):
        return None


def check_fits(need: int, what: str) -> None:
    """ValueError naming ``what``, the estimate and the memory available, if ``need`` bytes cannot fit."""
    have = available_memory_bytes()
    if have is not None and need > have:
        raise ValueError(
            f"{what} needs about {need / 1e9:.3g} GB of memory, more than the {have / 1e9:.3g} GB "
            "available on this machine"
        )

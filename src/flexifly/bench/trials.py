"""The benchmark's task sets, trial seeds and worker count: what ``bench tasks``, its report and the segmentation
figure share (one low module, so that none of them imports another to get these)."""

from __future__ import annotations

import os
import zlib

#: the nine sensing scenarios of the seed's end-to-end table -> task class (row group in the seed's table)
SENSING: dict[str, str] = {
    "find_phone": "ID",
    "find_key": "ID",
    "sit_temperature": "ID",
    "sit_humidity": "ID",
    "sit_light": "ID",
    "faucet": "State",
    "stove": "State",
    "food_burning": "Surveillance",
    "chemical_spill": "Surveillance",
}
#: the two actuation tasks (drop offsets reported by the seed)
ACTUATION: tuple[str, ...] = ("medicine", "poison")
#: the mid-mission table: seed's task name -> generator task
MIDMISSION: dict[str, str] = {"T1": "medicine_snack", "T2": "poison_warmest", "T3": "plant_spot"}


def trial_seed(seed: int, scenario: str, index: int) -> int:
    """The world seed of trial ``index`` of ``scenario``: a function of (seed, scenario, index) only."""
    return zlib.crc32(f"flexifly-bench/{seed}/{scenario}/{index}".encode()) & 0x7FFFFFFF


def kit_seed(seed: int) -> int:
    """The seed of the run's sensor kit (the drone's modules and the static grid's sensors, each unit's fixed
    accuracy error): one kit per run seed, the same for all its trials, so a unit's error is a property of the
    kit, not redrawn per trial, and another run seed is another kit."""
    return zlib.crc32(f"flexifly-bench/{seed}/kit".encode()) & 0x7FFFFFFF


def default_workers() -> int:
    """The CPUs this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:
        return max(1, os.cpu_count() or 1)

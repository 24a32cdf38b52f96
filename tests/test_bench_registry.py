"""``flexifly bench NAME``: the names stay, and every benchmark lives in the bench layer (it may use every layer
below; a lower layer holding its own benchmark had imported the layers above it)."""

from __future__ import annotations

import inspect

from flexifly.bench.registry import BENCHES, get_bench


def test_every_registered_benchmark_resolves_to_a_function_of_the_bench_layer() -> None:
    for name, target in BENCHES.items():
        fn = get_bench(name)
        assert callable(fn) and "seed" in inspect.signature(fn).parameters, name
        # the assistant's planning benches measure the assistant itself, from its own layer (the perception
        # calibration reads staged trials' truth, so it is a bench module); the fuzzer drives the flexifly command
        # too, so it lives in the cli layer
        assert target.startswith(("flexifly.bench.", "flexifly.assistant.", "flexifly.cli.fuzz:")), target
    moved = {"fields", "drone", "drone-speed", "arck-speed", "regions", "localization", "render-speed"}
    assert moved <= set(BENCHES)
    assert all(BENCHES[n].startswith("flexifly.bench.") for n in moved)

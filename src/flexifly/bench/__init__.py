"""Benchmarks: each prints one JSON document (``flexifly bench NAME --json``)."""

"""FlexiFly layer: vision (see docs/architecture.md)."""

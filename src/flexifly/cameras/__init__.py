"""FlexiFly layer: cameras (see docs/architecture.md)."""

"""FlexiFly layer: mission (see docs/architecture.md)."""

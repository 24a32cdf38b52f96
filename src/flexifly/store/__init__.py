"""FlexiFly layer: store (see docs/architecture.md)."""

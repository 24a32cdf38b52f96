"""FlexiFly layer: drone (see docs/architecture.md)."""

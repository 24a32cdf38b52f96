"""FlexiFly layer: models (see docs/architecture.md)."""

"""FlexiFly layer: web (see docs/architecture.md)."""

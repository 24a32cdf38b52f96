"""FlexiFly layer: assistant (see docs/architecture.md)."""

"""FlexiFly: foundation models that zoom in on physical spaces, digitally (ARCK-Means) and physically (a drone)."""

__version__ = "0.1.0"

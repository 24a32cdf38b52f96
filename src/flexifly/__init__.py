"""FlexiFly: foundation models that zoom in on physical spaces, digitally (ARCK-Means) and physically (a drone)."""

__version__ = "0.1.0"


def __getattr__(name: str) -> object:
    """``from flexifly import open_session`` (and ``Session``, ``DeploymentConfig``, ``AskResult``) without importing the whole
    assistant when only the version is wanted."""
    if name in ("Session", "DeploymentConfig"):
        from flexifly.assistant import session

        return getattr(session, name)
    if name == "open_session":
        from flexifly.sim.session import open_session

        return open_session
    if name == "AskResult":
        from flexifly.assistant.result import AskResult

        return AskResult
    raise AttributeError(f"module 'flexifly' has no attribute {name!r}")


__all__ = ["AskResult", "DeploymentConfig", "Session", "__version__", "open_session"]

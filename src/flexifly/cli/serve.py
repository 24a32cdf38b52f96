"""``flexifly serve`` (the web app and its API) and ``flexifly token`` (API tokens for it)."""

from __future__ import annotations

import dataclasses
import sys
from pathlib import Path
from typing import TYPE_CHECKING

import typer

from flexifly.cli.deployment import load_deployment, load_integrations
from flexifly.cli.options import DB_HELP, db_path
from flexifly.cli.output import emit, log
from flexifly.errors import ConfigError, MissingExtraError

if TYPE_CHECKING:  # the web extra (fastapi) is imported only when the server starts
    from flexifly.web.tokens import TokenStore

DEFAULT_DB = Path("flexifly.db")
#: the web app's simulator runs this many simulated seconds per second, so a person can watch a flight
WATCHABLE_SIM_PACE = 4.0
LOOPBACK = ("127.0.0.1", "localhost", "::1")


def _tokens(db: Path) -> TokenStore:  # imported lazily: the CLI starts fast without the web extra
    from flexifly.web.tokens import TokenStore

    if not db.expanduser().resolve().parent.is_dir():
        raise ConfigError(f"folder of --db {db} does not exist")
    return TokenStore(db.expanduser())


def _bridge_log() -> None:
    import logging

    logger = logging.getLogger("flexifly.bridge")
    if not logger.handlers:
        handler = logging.StreamHandler(sys.stderr)
        handler.setFormatter(logging.Formatter("%(asctime)s flexifly %(message)s", "%H:%M:%S"))
        logger.addHandler(handler)
        logger.setLevel(logging.INFO)


def serve(
    scenario: str = typer.Option("office", help="built-in scenario name or YAML file (simulator)"),
    config: Path | None = typer.Option(
        None, "--config", help="deployment configuration file (instead of --scenario)"
    ),
    host: str = typer.Option("127.0.0.1", help="address to bind; anything but loopback exposes the API"),
    port: int = typer.Option(8000, min=1, max=65535, help="TCP port"),
    db_text: str = typer.Option(str(DEFAULT_DB), "--db", help=DB_HELP),
    seed: int = typer.Option(0, min=0, help="simulator seed"),
    open_reads: bool = typer.Option(
        True,
        "--open-reads/--no-open-reads",
        help="let loopback clients read without a token (off behind a proxy)",
    ),
    cors: list[str] = typer.Option([], "--cors", help="browser origin allowed to call the API (repeatable)"),
    allowed_host: list[str] = typer.Option(
        [],
        "--allowed-host",
        help="a host name clients use to reach the server, besides loopback names, IP addresses and --host "
        "(repeatable; other Host headers are refused: DNS rebinding)",
    ),
    log_level: str = typer.Option("info", help="uvicorn log level"),
    new_db: bool = typer.Option(
        False,
        "--new-db",
        help="when --db is empty or damaged, set it aside (<db>.damaged-<time>) and start a new one",
    ),
    sim_speed: float | None = typer.Option(
        None,
        "--sim-speed",
        min=0.0,
        help="simulator: simulated seconds per second, so a flight can be watched (0: fastest; default: the "
        "config file's sim_pace, else 4)",
    ),
    mqtt: str | None = typer.Option(
        None,
        "--mqtt",
        help="MQTT broker to publish state, readings and alerts on and take commands from "
        "(mqtt://user:password@host:1883, mqtts:// for TLS; Home Assistant discovery included)",
    ),
    webhook: str | None = typer.Option(None, "--webhook", help="URL to POST each alert to (JSON, retried)"),
) -> None:
    """Serve the web app and its HTTP API over the assistant (the simulator unless --config says otherwise)."""
    try:
        import uvicorn
    except ImportError:
        raise MissingExtraError("flexifly serve", "web", "uvicorn") from None
    try:
        import fastapi  # noqa: F401
    except ImportError:
        raise MissingExtraError("flexifly serve", "web", "fastapi") from None
    from flexifly.assistant.session import DeploymentConfig
    from flexifly.sim.session import open_session
    from flexifly.store import open_store
    from flexifly.web.app import WebSettings, create_app

    db = db_path(db_text)
    if new_db:
        from flexifly.store.check import set_aside

        aside = set_aside(db.expanduser())
        if aside is not None:
            log(f"the damaged or empty database was set aside as {aside}; starting a new one at {db}")
    tokens = _tokens(db)
    store = open_store(f"sqlite:///{db.expanduser()}")
    deployment = None
    if config is not None:
        deployment, scenario, seed = load_deployment(config, scenario, seed, WATCHABLE_SIM_PACE)
        bridges = load_integrations(config)
        mqtt, webhook = mqtt or bridges.get("mqtt"), webhook or bridges.get("webhook")
    from flexifly.bridge import build_bridge

    bridge = build_bridge(
        mqtt, webhook
    )  # bad addresses and a missing paho-mqtt fail now, before anything runs
    if bridge is not None:  # the bridges' connection lines (connected, refused, retrying) on stderr
        _bridge_log()
    deployment = deployment or DeploymentConfig(sim_pace=WATCHABLE_SIM_PACE)
    if sim_speed is not None:
        deployment = dataclasses.replace(deployment, sim_pace=sim_speed)
    session = open_session(scenario=scenario, seed=seed, store=store, config=deployment)
    loopback = host in LOOPBACK
    settings = WebSettings(
        open_loopback_reads=open_reads,
        cors_origins=tuple(cors),
        allowed_hosts=tuple(allowed_host),
        bound_host=host,
    )
    app = create_app(
        session, store, tokens=tokens, settings=settings, integrations=(bridge,) if bridge is not None else ()
    )
    shown = host if ":" not in host else f"[{host}]"
    if tokens.live_count() == 0:
        info, token = tokens.create("first-start")
        log(f"API token '{info.id}' (shown once; stored hashed in {db}):\n  {token}")
        log(f"open http://{shown}:{port}/#token={token}")
    else:
        log(f"open http://{shown}:{port}/  (POST requests need a token: flexifly token --db {db})")
    if not loopback:
        log(f"warning: serving on {host}: other machines can reach the API (reads need the token from there)")
    import logging

    from flexifly.web.tokens import RedactTokens

    for name in (
        "uvicorn.access",
        "uvicorn.error",
    ):  # a token sent in a URL (refused) is not written down either
        logging.getLogger(name).addFilter(RedactTokens())
    uvicorn.run(app, host=host, port=port, log_level=log_level, proxy_headers=False, server_header=False)


def token(
    db_text: str = typer.Option(
        str(DEFAULT_DB), "--db", help="the store file the server uses; sqlite:///PATH is the same"
    ),
    name: str = typer.Option("cli", help="a note saying who or what the token is for"),
    list_: bool = typer.Option(False, "--list", help="list tokens (ids, names, last use) instead"),
    revoke: str | None = typer.Option(None, "--revoke", help="revoke the token with this id"),
    as_json: bool = typer.Option(False, "--json", help="print one JSON document"),
) -> None:
    """Make a new API token for ``flexifly serve`` (printed once), or list or revoke tokens."""
    tokens = _tokens(db_path(db_text))
    if list_:
        rows = [
            {
                "id": t.id,
                "name": t.name,
                "created": t.created,
                "last_used": t.last_used,
                "revoked": t.revoked,
                "scheme": t.scheme,
            }
            for t in tokens.list()
        ]
        emit(
            {"tokens": rows},
            as_json,
            lambda d: (
                "\n".join(
                    f"{r['id']}  {r['name']:16s} {'revoked' if r['revoked'] else 'live'}"
                    + ("  (stored as scrypt until first use: rotate it)" if r["scheme"] == "scrypt" else "")
                    for r in d["tokens"]
                )
                or "no tokens"
            ),
        )
        return
    if revoke is not None:
        tokens.revoke(revoke)
        emit({"revoked": revoke}, as_json, f"revoked {revoke}")
        return
    info, secret = tokens.create(name)
    if not as_json and sys.stdout.isatty():
        log(f"token '{info.id}' ({name}); shown once, keep it:")
    emit({"id": info.id, "name": info.name, "token": secret}, as_json, secret)

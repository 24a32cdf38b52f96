"""Issue 23: FlexiFly's close-up search for a lost thing on the honest twin: surfaces under a no-fly zone are imaged
from beside it (and what no close-up can see is named), and a failed search says whether the detector's unconfirmed
boxes were refused by the VLM or could not be checked at all."""

from __future__ import annotations

import base64
import json
import struct
import threading
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path

import numpy as np
import pytest

from flexifly.assistant.perception import Perception
from flexifly.assistant.session import DeploymentConfig
from flexifly.assistant.tasks.find import (
    CEILING_CLEARANCE_M,
    CONFIRM_SCORE,
    EDGE_FRAME_MARGIN,
    doubt_words,
    edge_views,
)
from flexifly.assistant.tasks.places import near_no_fly, reachable, surface_views
from flexifly.drone.params import DEFAULT_PARAMS
from flexifly.mission.layouts import SEARCH_HEIGHT_M
from flexifly.sim.session import open_session
from flexifly.sim.space import SimSpace
from flexifly.world.geometry import project
from flexifly.world.model import CameraMount
from flexifly.world.world import World

HOME = Path(__file__).resolve().parents[1] / "src" / "flexifly" / "world" / "scenarios" / "home.yaml"


def test_a_surface_under_a_no_fly_zone_is_imaged_from_beside_it() -> None:
    """The home's bed lies under a no-fly zone: before, every close-up of it was dropped as unreachable. Now the
    tiles near its edges are flown from points clear of the zone, high enough (and under the ceiling's clearance)
    that the tile's centre is in the camera's frame; the ones in its middle are returned as hidden."""
    session = open_session("home", seed=1)
    tiles = surface_views(session)
    bed = [(t, a) for t, a in tiles if t.id.startswith("search:bed1:")]
    assert bed and all(reachable(session, t) is None for t, _ in bed), (
        "the bed's tiles were reachable already"
    )
    kept, hidden = edge_views(session, bed)
    assert kept and hidden and len(kept) + len(hidden) == len(bed)
    cam = DEFAULT_PARAMS.camera
    top_m = session.space.plan.ceiling_m - CEILING_CLEARANCE_M
    originals = {t.id: t for t, _ in bed}
    for view, _ in kept:
        tile = originals[view.id]
        assert not near_no_fly(session, view.x_m, view.y_m), view
        assert tile.z_m <= view.z_m <= top_m + 1e-9, view
        mount = CameraMount(
            id="check",
            at=view.xyz(),
            hfov_deg=cam.hfov_deg,
            resolution=(cam.width_px, cam.height_px),
        )
        uv, front = project(mount, np.array([[tile.x_m, tile.y_m, tile.z_m - SEARCH_HEIGHT_M]]))
        u, v = uv[0]
        assert front[0]
        assert EDGE_FRAME_MARGIN * cam.width_px - 1 <= u <= (1 - EDGE_FRAME_MARGIN) * cam.width_px + 1
        assert EDGE_FRAME_MARGIN * cam.height_px - 1 <= v <= (1 - EDGE_FRAME_MARGIN) * cam.height_px + 1
    # a tile that was reachable is left exactly as it was
    others = [(t, a) for t, a in tiles if not t.id.startswith("search:bed1:")][:4]
    assert edge_views(session, others) == (others, [])


def test_keys_on_the_edge_of_a_no_fly_bed_are_found(tmp_path: Path) -> None:
    """Keys on the bed near its west edge, under the no-fly zone: the search finds them from beside the bed."""
    text = HOME.read_text()
    assert "cls: keys" not in text and "\nobjects:\n" in text
    path = tmp_path / "home_keys_on_bed.yaml"
    path.write_text(
        text.replace(
            "\nobjects:\n", "\nobjects:\n  - {id: keys_lost, cls: keys, at: [0.75, 5.35], on: bed1}\n"
        )
    )
    result = open_session(str(path), seed=5, stage=False).ask("where are my keys?")
    assert result.status == "answered", result.answer
    assert result.locations, result.answer
    loc = result.locations[0]
    assert abs(loc.x_m - 0.75) < 0.3 and abs(loc.y_m - 5.35) < 0.3, (loc, result.answer)
    assert "bed" in result.answer, result.answer


def test_a_failed_search_names_the_part_of_a_surface_no_close_up_could_see() -> None:
    """Nothing to find in the home: the answer says that part of the bed is in a no-fly zone, unseen."""
    assert "cls: keys" not in HOME.read_text()
    result = open_session(str(HOME), seed=6, stage=False).ask("where are my keys?")
    assert result.status == "answered", result.answer
    if result.locations:  # a look-alike confirmed twice over: not this test's subject, but say so
        raise AssertionError(f"keys found where there are none: {result.answer}")
    assert "Part of the bed (bed1) lies in a no-fly zone where no close-up could see it" in result.answer


def test_unconfirmed_boxes_say_whether_the_model_refused_or_failed() -> None:
    refused = doubt_words("phone", 2, 0)
    assert "did not confirm" in refused and "could not be checked" not in refused
    failed = doubt_words("phone", 0, 1)
    assert (
        "could not be checked" in failed and "failed to answer" in failed and "did not confirm" not in failed
    )
    both = doubt_words("keys", 1, 3)
    assert "1 box that" in both and "3 boxes that could not be checked" in both
    assert doubt_words("phone", 0, 0) == ""


def test_a_zoomed_ceiling_crop_finds_keys_that_no_close_up_can_reach(tmp_path: Path) -> None:
    """Keys in the bed's middle, where no close-up from beside the zone reaches: a crop of the ceiling mosaic over
    that spot, zoomed to the models' input, shows them; the detector's box there is confirmed by the VLM most of
    the time, and a crop over a bare part of the bed seldom confirms anything (each call draws afresh)."""
    text = HOME.read_text()
    path = tmp_path / "home_keys_mid_bed.yaml"
    path.write_text(
        text.replace(
            "\nobjects:\n", "\nobjects:\n  - {id: keys_lost, cls: keys, at: [1.45, 5.75], on: bed1}\n"
        )
    )
    space = SimSpace.build(World.load(str(path)), 7)
    perception = Perception(space.plan, space.cameras, sim=space.sim, seed=7)
    snap = perception.snapshot()
    n = 40
    over_keys = [perception.zoom(snap, (1.0, 5.3, 1.9, 6.2), "keys", CONFIRM_SCORE) for _ in range(n)]
    hits = sum(any(abs(p.x_m - 1.45) < 0.15 and abs(p.y_m - 5.75) < 0.15 for p in ps) for ps in over_keys)
    bare = sum(bool(perception.zoom(snap, (0.6, 4.95, 1.2, 5.4), "keys", CONFIRM_SCORE)) for _ in range(n))
    assert hits >= 0.6 * n, (hits, bare)
    assert bare <= 0.1 * n, bare
    assert all(abs(p.z_m - 0.5) < 0.05 for ps in over_keys for p in ps), "a find lies on the bed's top"


class _FirstBoxYes:
    """A VLM at the wire (Ollama's /api/chat) that says yes to the first small oblong crop it is shown (a detector
    box's crop, under 300 px a side; the ceiling crops are square windows) and no to everything else: a look-alike
    taken for the target once, then never again."""

    def __init__(self) -> None:
        self.small = 0
        outer = self

        class Handler(BaseHTTPRequestHandler):
            def log_message(self, *args: object) -> None:
                pass

            def do_POST(self) -> None:
                body = json.loads(self.rfile.read(int(self.headers.get("Content-Length", 0))))
                png = base64.b64decode(body["messages"][-1]["images"][0])
                w, h = struct.unpack(">II", png[16:24])
                small = max(w, h) < 300 and w != h
                outer.small += small
                present = small and outer.small == 1
                content = json.dumps({"present": present, "objects": [], "description": "A surface."})
                reply = json.dumps(
                    {"model": "llava", "created_at": "2026-01-01T00:00:00Z", "done": True,
                     "message": {"role": "assistant", "content": content}}
                ).encode()  # fmt: skip
                self.send_response(200)
                self.send_header("Content-Type", "application/json")
                self.send_header("Content-Length", str(len(reply)))
                self.end_headers()
                self.wfile.write(reply)

        self.httpd = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self.address = f"ollama://127.0.0.1:{self.httpd.server_address[1]}/llava"
        threading.Thread(target=self.httpd.serve_forever, kwargs={"poll_interval": 0.05}, daemon=True).start()


def test_a_find_that_a_closer_look_does_not_confirm_is_answered_as_probable() -> None:
    """The first box the VLM confirms is checked again from closer (RECHECK_HEIGHTS_M); no closer look confirms it,
    so the search goes on, finds nothing surer, and answers that find as probable, saying why."""
    pytest.importorskip("ollama")
    server = _FirstBoxYes()
    try:
        vlm = f"{server.address}?timeout=5&attempts=1&backoff=0"
        result = open_session(config=DeploymentConfig(vlm=vlm), seed=2).ask("where is my phone?")
    finally:
        server.httpd.shutdown()
        server.httpd.server_close()
    assert result.status == "answered", result.answer
    assert len(result.locations) == 1, (result.answer, server.small)
    assert "probably" in result.answer and "a closer look did not confirm it again" in result.answer
    evidence = [c for leg in result.legs for c in leg.candidates]
    assert not any(c.verdict for c in evidence), "no close-up counts as a sure find"
    assert server.small >= 2, "the confirmed box was never looked at again"

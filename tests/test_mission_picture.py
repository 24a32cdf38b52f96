"""``flexifly ask``'s mission.png: Unicode text in a real font, a legend for every mark, names that never overlap,
camera footprints clipped to the rooms, and the readings-over-time panel of ``bench drone --out``."""

from __future__ import annotations

import itertools

import cv2
import numpy as np
import pytest

pytest.importorskip("matplotlib")
import matplotlib.pyplot as plt
from matplotlib.font_manager import FontProperties, findfont
from matplotlib.ft2font import FT2Font

from flexifly.assistant import picture
from flexifly.assistant.session import Session
from flexifly.sim.session import open_session


@pytest.fixture(scope="module")
def warmest() -> tuple[Session, object]:
    session = open_session("office", seed=4)
    result = session.ask("where is the warmest place to sit?")
    assert result.status == "answered"
    return session, result


def test_the_picture_names_every_checked_place_once_and_no_two_names_overlap(warmest) -> None:
    session, result = warmest
    t_s = session.space.drone.clock.now_s()
    sim = session.space.sim
    assert sim is not None
    base, marks = sim.plan_image(t_s, annotate=False), sim.scene_marks(t_s)
    fig, placer = picture.mission_figure(session.space.plan, base, marks, t_s, result)
    try:
        texts = [t for t, _ in placer.placed]
        boxes = [b for _, b in placer.placed]
        for (ta, a), (tb, b) in itertools.combinations(placer.placed, 2):
            assert not (a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]), (ta, tb)
        assert len(boxes) >= 20
        cands = [c for leg in result.legs for c in leg.candidates]
        furniture = session.space.plan.furniture
        for c in cands:  # each checked place by the name the answer uses, with its reading to 0.1 °C
            name = picture.candidate_name(c, furniture)
            assert f"{name}: {c.value:.1f} °C" in texts
        assert len({picture.candidate_name(c, furniture) for c in cands}) == len(cands)  # no two share a name
        # the answer's place named once, with its reading (not a second bare "sofa" beside "sofa: 29.0 °C")
        sofa = next(c for c in cands if picture.candidate_name(c, furniture) == "sofa")
        assert [t for t in texts if t.startswith("sofa")] == [f"sofa: {sofa.value:.1f} °C"]
        assert "chair 6" in result.answer
        # a legend entry for every kind of mark, and the readings panel with one line per checked place
        legend = [t.get_text() for ax in fig.axes if ax.get_legend() for t in ax.get_legend().get_texts()]
        for kind in (
            "drone track",
            "place checked",
            "the answer",
            "ceiling camera",
            "camera's view",
            "person",
        ):
            assert any(kind in t for t in legend), kind
        panels = [ax for ax in fig.axes if ax.get_ylabel() == "temperature (°C)"]
        assert len(panels) == 1 and len(panels[0].lines) == 3 * len(cands)  # samples, tick, dot per place
        # footprints are clipped to the rooms (the plan axes' camera lines carry a clip path)
        plan_ax = fig.axes[0]
        footprints = [ln for ln in plan_ax.lines if ln.get_linestyle() == "-" and ln.get_linewidth() == 0.8]
        assert len(footprints) == len(session.space.plan.cameras)
        assert all(ln.get_clip_path() is not None for ln in footprints)
        # every character written has a glyph in the font used (°, ±, µ: no '?')
        charmap = FT2Font(findfont(FontProperties())).get_charmap()
        written = "".join(texts) + result.answer
        assert "°" in written and "±" in result.answer
        assert [ch for ch in set(written) if ord(ch) not in charmap] == []
    finally:
        plt.close(fig)


def test_session_writes_the_picture_as_png_with_the_panel(warmest) -> None:
    session, result = warmest
    png = session.render_plan_png(result.mission_id, caption=True)
    img = cv2.imdecode(np.frombuffer(png, np.uint8), cv2.IMREAD_COLOR)
    plan_w = session.render_plan_png(result.mission_id)  # the page's overlay keeps the plain plan
    plain = cv2.imdecode(np.frombuffer(plan_w, np.uint8), cv2.IMREAD_COLOR)
    assert img.shape[1] > plain.shape[1] + picture.READINGS_W_PX // 2  # the readings panel beside the legend
    assert img.shape[0] > plain.shape[0]  # the caption band

"""Seeded trial generator: places a task's target and distractors in a scenario. Same seed, same world.

Each task adds what the seed's evaluation staged (a phone among clutter, a heater near a random seat, a leaking
faucet, a spill at a random bench and time, a person waving for medicine, ...). Where the answer is physical (which
seat is warmest) the truth is *measured* from the generated world's own fields, never assumed. Under the natural
protocol each trial also draws its scene (clock, weather, blinds: :class:`Scene`) and is staged once, and a seat or
spot within the sensing module's accuracy of the best is a right answer too (:data:`ACCURACY`); the re-staged
protocol keeps the floor plan's scene and the earlier re-staging. Parameters and their sources: docs/world.md.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from flexifly.errors import ConfigError
from flexifly.world.catalog import OBJECT_CLASSES
from flexifly.world.model import Furniture, Scenario
from flexifly.world.quantities import Quantity
from flexifly.world.scenario import load_scenario
from flexifly.world.world import World

SURFACES = ("desk", "table", "coffee_table", "bench", "counter", "sofa", "armchair", "bed", "cabinet")
CLUTTER = (
    "cup",
    "book",
    "bottle",
    "remote",
    "wallet",
    "glasses",
    "box",
    "coins",
    "laptop",
    "bag",
    "snack",
    "cup",
)


#: how trials are staged: ``natural`` draws each trial's scene and stages it once (the headline protocol);
#: ``restaged`` keeps the floor plan's fixed scene (its start time and weather) and re-stages sitting and spot trials
#: until their answer is resolvable, as the benchmark did before issue 21 (for continuity with earlier results)
PROTOCOLS: tuple[str, ...] = ("natural", "restaged")

# --- the scene of a trial (natural protocol): clock, weather, blinds; and the hob type (both protocols) ---------
#: the hours a trial may start in, uniform (people ask these questions during the working day; the sun model puts
#: sunrise at 06:00 and sunset at 18:00, so the first and last hours have a low sun)
SCENE_HOURS: tuple[float, float] = (8.0, 18.0)
#: probability that the sun is out: the annual relative sunshine duration (sunshine hours over possible hours) is
#: about 33 % in London, 37 % in Berlin (Met Office and DWD 1991-2020 normals) and 58 % in Boston (NOAA)
P_SUNNY = 0.4
#: diffuse daylight outside (lux, horizontal, at noon) under an overcast sky: an overcast day gives 1-10 klux
#: (IES Lighting Handbook; the floor plan's own value is the clear sky's, 10-25 klux); no direct beam
OVERCAST_DAYLIGHT_LUX = 5000.0
#: probability that a window's blind is down: surveys of office facades find about half the blinds down on sunny
#: facades and fewer on cloudy days (Inoue et al. 1988, ASHRAE Trans. 94; review: O'Brien, Kapsis & Athienitis
#: 2013, Building and Environment 60)
P_BLIND_SUNNY = 0.5
P_BLIND_OVERCAST = 0.25
#: visible transmittance of a drawn blind: roller-blind screen fabrics have openness factors of 1-10 % and visible
#: transmittance of about 5-15 % (manufacturers' data to EN 14501)
BLIND_TRANSMITTANCE = 0.1
#: the hob a stove is, drawn per trial: about 38 % of US homes cook with gas (EIA RECS 2020); induction is a growing
#: minority of electric hobs (a modelling share between its US and European markets); radiant (ceramic or coil) the rest
HOB_SHARES: dict[str, float] = {"gas": 0.35, "radiant": 0.45, "induction": 0.20}
#: what a ceiling camera sees of a hob that is on, diameter (m): a radiant ring glows orange-red at its full
#: 14.5-21 cm (common ring sizes), a gas burner shows a ring of flame about its crown's 10-12 cm; induction nothing
BURNER_GLOW_M: dict[str, float] = {"radiant": 0.18, "gas": 0.11}
#: a running tap's flow, uniform (L/min): from a low flow to the US federal maximum for kitchen faucets (2.2 gpm)
FAUCET_FLOW_L_MIN: tuple[float, float] = (2.0, 8.3)
#: water leaves an aerator at about 1 m/s, so the stream's diameter is sqrt(4 Q / (pi v)) (6-13 mm): what a camera
#: sees of it from above is this column (the render and the perception model decide whether its pixels show)
FAUCET_STREAM_SPEED_M_S = 1.0
#: smoke is visible when it dims what is behind it by a camera's contrast threshold (Koschmieder's 2 % for the eye;
#: 5 % for a camera's noise): 1 - exp(-K C L) >= 0.05, with the mass extinction coefficient of smoke K = 8.7 m^2/g
#: (flame-generated smoke, Mulholland & Croarkin 2000, Fire and Materials 24) over a plume as wide as the pan
SMOKE_CONTRAST = 0.05
SMOKE_EXTINCTION_M2_G = 8.7
SMOKE_LOOK_HEIGHT_M = 0.2  # the plume is judged this far above the pan
SMOKE_LOOK_S = 600.0  # how long after the food starts burning the plume is followed (5 s steps)


@dataclass(frozen=True)
class Scene:
    """A trial's clock, weather and blinds (applied under the natural protocol) and its hob type (always)."""

    start_time: str
    sunny: bool
    blinds: tuple[bool, ...]  #: per window, rooms in floor-plan order
    hob: str
    faucet_flow_l_min: float

    @classmethod
    def draw(cls, base: Scenario, rng: np.random.Generator) -> Scene:
        """A scene from its own random stream (so it never moves the layout's draws)."""
        minutes = int(rng.integers(int(SCENE_HOURS[0] * 60), int(SCENE_HOURS[1] * 60)))
        sunny = bool(rng.random() < P_SUNNY)
        p_blind = P_BLIND_SUNNY if sunny else P_BLIND_OVERCAST
        n_windows = sum(len(r.windows) for r in base.rooms)
        blinds = tuple(bool(rng.random() < p_blind) for _ in range(n_windows))
        kinds = list(HOB_SHARES)
        hob = kinds[int(rng.choice(len(kinds), p=[HOB_SHARES[k] for k in kinds]))]
        flow = round(float(rng.uniform(*FAUCET_FLOW_L_MIN)), 2)
        return cls(f"{minutes // 60:02d}:{minutes % 60:02d}", sunny, blinds, hob, flow)

    def apply(self, data: dict) -> None:
        """Put the clock, weather and blinds into a scenario's data (as dumped by pydantic)."""
        data["start_time"] = self.start_time
        if not self.sunny:
            data["ambient"]["sun_lux"] = 0.0
            data["ambient"]["daylight_lux"] = min(data["ambient"]["daylight_lux"], OVERCAST_DAYLIGHT_LUX)
        drawn = iter(self.blinds)
        for room in data["rooms"]:
            for w in room["windows"]:
                if next(drawn, False):
                    w["shading"] = BLIND_TRANSMITTANCE

    def as_dict(self) -> dict[str, object]:
        return {
            "start_time": self.start_time,
            "sunny": self.sunny,
            "blinds": list(self.blinds),
            "hob": self.hob,
            "faucet_flow_l_min": self.faucet_flow_l_min,
        }


@dataclass(frozen=True)
class Truth:
    """What a trial's correct answer is.

    ``targets`` are ids (objects, furniture, people) any of which is a correct answer, at ``target_xy_m``.
    ``state`` is the true state for state tasks; ``event_s`` the simulated time an event starts (None: no event);
    ``quantity``/``direction`` say what a sensing leg compares (``max`` or ``min``). ``target_areas_m`` (x0, y0, x1,
    y1 in metres, world frame) are areas any point of which is also a correct answer: for "spot" questions the whole
    surface the target stands on, because the spot was staged as the extreme among the surfaces, not among the
    points of its own surface.
    """

    task: str
    command: str
    targets: tuple[str, ...] = ()
    target_xy_m: tuple[tuple[float, float], ...] = ()
    state: bool | None = None
    event_s: float | None = None
    quantity: Quantity | None = None
    direction: str | None = None
    legs: tuple[Truth, ...] = ()
    target_areas_m: tuple[tuple[float, float, float, float], ...] = ()
    #: what a vague command meant, in words (the simulated person's answer to "What should I watch for?")
    meant: str = ""
    #: the trial's answer as a constant predictor would give it (a surface or seat id, "on"/"off", "none" or the
    #: id of the surface an event happens on): what ``answer_mode_share`` counts and the trivial system answers
    answer: str = ""
    #: answers that count as right (``answer`` and the seats or surfaces a sensor cannot tell apart from it)
    accepted: tuple[str, ...] = ()


@dataclass(frozen=True)
class Trial:
    """A generated world and its truth."""

    world: World
    truth: Truth
    seed: int
    protocol: str = "restaged"
    scene: Scene | None = None


@dataclass
class _Draft:
    """Scenario contents being extended; turned into a validated Scenario at the end."""

    base: Scenario
    rng: np.random.Generator
    protocol: str = "restaged"
    scene: Scene | None = None
    #: whether the state is on / the event happens, when the caller balances it (None: drawn)
    outcome: bool | None = None
    objects: list[dict] = field(default_factory=list)
    sources: list[dict] = field(default_factory=list)
    people: list[dict] = field(default_factory=list)
    events: list[dict] = field(default_factory=list)
    removed_objects: set[str] = field(default_factory=set)

    def taken(self) -> list[tuple[float, float]]:
        pts = [_xy(o.at) for o in self.base.objects if o.id not in self.removed_objects]
        return pts + [_xy(o["at"]) for o in self.objects]

    def surfaces(self, kinds: tuple[str, ...] = SURFACES) -> list[Furniture]:
        return [f for f in self.base.furniture if f.kind in kinds]

    def spot_on(
        self, furniture: Furniture, clearance_m: float = 0.18, edge_m: float = 0.08
    ) -> tuple[float, float] | None:
        """A free random point on ``furniture`` at least ``clearance_m`` from other objects."""
        r = furniture.rect
        for _ in range(40):
            x = float(self.rng.uniform(r.x0 + edge_m, r.x1 - edge_m))
            y = float(self.rng.uniform(r.y0 + edge_m, r.y1 - edge_m))
            if all(math.hypot(x - a, y - b) >= clearance_m for a, b in self.taken()):
                return (round(x, 3), round(y, 3))
        return None

    def free_floor(
        self, near: tuple[float, float] | None = None, radius_m: float = 1.0
    ) -> tuple[float, float]:
        """A random floor point clear of furniture (and near ``near`` when given)."""
        b = self.base.bounds
        for _ in range(400):
            if near is None:
                x, y = self.rng.uniform(b.x0 + 0.4, b.x1 - 0.4), self.rng.uniform(b.y0 + 0.4, b.y1 - 0.4)
            else:
                ang, d = self.rng.uniform(0, 2 * math.pi), self.rng.uniform(0.45, radius_m)
                x, y = near[0] + d * math.cos(ang), near[1] + d * math.sin(ang)
            if self.base.room_of(x, y) is None or not b.contains(x, y, -0.3):
                continue
            if any(f.rect.contains(x, y, 0.25) for f in self.base.furniture):
                continue
            if (
                self.base.station
                and math.hypot(x - self.base.station.at[0], y - self.base.station.at[1]) < 0.8
            ):
                continue
            if all(math.hypot(x - a, y - c) >= 0.3 for a, c in self.taken()):
                return (round(float(x), 3), round(float(y), 3))
        raise ConfigError(f"scenario '{self.base.name}' has no free floor space left for this trial")

    def add_object(self, cls: str, on: Furniture | None, at: tuple[float, float], **extra: object) -> str:
        oid = f"{cls}_{len(self.objects)}"
        entry: dict = {"id": oid, "cls": cls, "at": list(at), **extra}
        if on is not None:
            entry["on"] = on.id
        self.objects.append(entry)
        return oid

    def place_on_random_surface(
        self, cls: str, kinds: tuple[str, ...] = SURFACES, **extra: object
    ) -> tuple[str, Furniture, tuple[float, float]]:
        surfaces = self.surfaces(kinds)
        if not surfaces:
            raise ConfigError(f"scenario '{self.base.name}' has no {'/'.join(kinds)} to place a {cls} on")
        for _ in range(30):
            f = surfaces[int(self.rng.integers(len(surfaces)))]
            spot = self.spot_on(f)
            if spot is not None:
                return self.add_object(cls, f, spot, **extra), f, spot
        raise ConfigError(f"no free spot for a {cls} in scenario '{self.base.name}'")

    def clutter(self, n: int, look_alikes_of: str | None = None) -> None:
        pool = list(CLUTTER)
        if look_alikes_of:
            pool += list(OBJECT_CLASSES[look_alikes_of].look_alikes) * 2
        pool = [c for c in pool if c != look_alikes_of]
        for _ in range(n):
            self.place_on_random_surface(pool[int(self.rng.integers(len(pool)))])

    def preview(self) -> Scenario:
        """The scenario as staged so far, without drawing from the random stream."""
        state = self.rng.bit_generator.state
        try:
            return self.build()
        finally:
            self.rng.bit_generator.state = state

    @property
    def attempts(self) -> int:
        """How many times a trial may be staged until its answer is resolvable (1: the natural protocol)."""
        return STAGING_ATTEMPTS if self.protocol == "restaged" else 1

    def build(self) -> Scenario:
        data = self.base.model_dump(mode="python")
        if self.scene is not None and self.protocol == "natural":
            self.scene.apply(data)
        data["objects"] = [o for o in data["objects"] if o["id"] not in self.removed_objects] + self.objects
        data["sources"] = [
            s for s in data["sources"] if s.get("on_object") not in self.removed_objects
        ] + self.sources
        data["people"] = data["people"] + self.people
        data["events"] = data["events"] + self.events
        data["seed"] = int(self.rng.integers(2**31))
        return Scenario.model_validate(data)


@dataclass(frozen=True)
class TaskSpec:
    """A trial task: its description and the function that stages it."""

    doc: str
    stage: Callable[[_Draft], Callable[[World], Truth]]


def _xy(p: Sequence[float]) -> tuple[float, float]:
    """A floor point (m) as a pair, its values as given."""
    x, y = p
    return x, y


def _find(cls: str, command: str) -> Callable[[_Draft], Callable[[World], Truth]]:
    def stage(d: _Draft) -> Callable[[World], Truth]:
        # the one that was lost is the only one: a floor plan's own remote would be a second right answer
        d.removed_objects |= {o.id for o in d.base.objects if o.cls == cls}
        oid, on, spot = d.place_on_random_surface(cls)
        d.clutter(int(d.rng.integers(4, 8)), look_alikes_of=cls)
        return lambda w: Truth("find_" + cls, command, (oid,), (spot,), answer=on.id, accepted=(on.id,))

    return stage


#: the sensing modules' stated accuracy, (absolute, relative to the value): Sensirion SHT3x-DIS ±0.2 °C and
#: ±2 % RH (typical); ROHM BH1750FVI ±20 % (measurement accuracy 1.2 ± 0.24 counts/lx). A seat or spot whose true
#: value is this close to the best one is a tie a sensor cannot tell apart: it counts as right for every system.
ACCURACY: dict[Quantity, tuple[float, float]] = {
    Quantity.TEMPERATURE: (0.2, 0.0),
    Quantity.HUMIDITY: (2.0, 0.0),
    Quantity.LIGHT: (0.0, 0.2),
}


def tolerance(q: Quantity, best: float) -> float:
    """How far (in ``q``'s unit) a true value may be from the best one and still count as the best."""
    absolute, relative = ACCURACY.get(q, (0.0, 0.0))
    return absolute + relative * abs(best)


def _ties(values: np.ndarray, q: Quantity, direction: str) -> list[int]:
    """Indices of the values within the module's accuracy of the best, best first."""
    order = np.argsort(-values if direction == "max" else values, kind="stable")
    best = float(values[order[0]])
    tol = tolerance(q, best)
    return [int(i) for i in order if abs(float(values[i]) - best) <= tol]


def _seat_truth(task: str, command: str, q: Quantity, direction: str) -> Callable[[World], Truth]:
    def measure(w: World) -> Truth:
        seats = w.free_seats()
        pts = np.array([w.seat_point_m(s) for s in seats])
        values = w.sample(q, pts, 0.0)
        tied = [seats[i] for i in _ties(values, q, direction)]
        # anywhere on the seat is the answer (a camera sees a 2 m sofa's visible part, not its centre); a seat a
        # sensor cannot tell apart from the best is right too
        return Truth(
            task,
            command,
            tuple(s.id for s in tied),
            tuple(_xy(s.center) for s in tied),
            quantity=q,
            direction=direction,
            target_areas_m=tuple((s.rect.x0, s.rect.y0, s.rect.x1, s.rect.y1) for s in tied),
            answer=tied[0].id,
            accepted=tuple(s.id for s in tied),
        )

    return measure


#: a sitting trial is staged until its best seat leads the next by a margin a sensor can resolve (SHT3x ±0.2 °C,
#: ±2 % RH; BH1750 ±20 %), at most STAGING_ATTEMPTS times; the truth is still measured from the world
SEAT_MARGIN = {Quantity.TEMPERATURE: 0.4, Quantity.HUMIDITY: 2.0, Quantity.LIGHT: 60.0}
STAGING_ATTEMPTS = 30


def _seat_margin(w: World, q: Quantity, direction: str) -> float:
    seats = w.free_seats()
    values = np.sort(w.sample(q, np.array([w.seat_point_m(s) for s in seats]), 0.0))
    if len(values) < 2:
        return float("inf")
    return float(values[-1] - values[-2]) if direction == "max" else float(values[1] - values[0])


def _near_seat(d: _Draft) -> tuple[Furniture, tuple[float, float]]:
    seats = [f for f in d.base.furniture if f.is_seat]
    if not seats:
        raise ConfigError(f"scenario '{d.base.name}' has no seats")
    seat = seats[int(d.rng.integers(len(seats)))]
    return seat, d.free_floor(near=seat.center, radius_m=0.9)


#: the seed's users were often vague about where to sit (2.6 / 1.9 / 2.3 prompts per sitting command): this
#: fraction of sitting commands name no criterion, so the assistant has to ask which one was meant
VAGUE_FRACTION = 0.5
VAGUE_SEAT_COMMANDS = (
    "where is a good place to sit?",
    "where should I sit?",
    "where is a comfortable place to sit?",
)


#: the seed's users needed 3.1 / 3.7 prompts per food-burning / chemical-spill watch: this fraction (the same as for
#: sitting) of watch commands names no event, so the assistant has to ask what to watch for
VAGUE_WATCH_COMMANDS = (
    "keep an eye on things for me",
    "let me know if anything happens",
    "tell me if something goes wrong",
)


def _sit(q: Quantity) -> Callable[[_Draft], Callable[[World], Truth]]:
    words = {
        Quantity.TEMPERATURE: {"max": ("heater", "warmest"), "min": ("cooler", "coolest")},
        Quantity.HUMIDITY: {"max": ("humidifier", "most humid"), "min": ("heater", "driest")},
        Quantity.LIGHT: {"max": ("floor_lamp", "brightest"), "min": ("floor_lamp", "darkest")},
    }[q]

    def stage(d: _Draft) -> Callable[[World], Truth]:
        # a lamp or humidifier can only add, so those trials ask for the brightest / most humid seat
        direction = "max" if q is not Quantity.TEMPERATURE or d.rng.random() < 0.5 else "min"
        kind, word = words[direction]
        cls = "fan" if kind == "cooler" else kind
        truth = _seat_truth(f"sit_{q.value}", f"where is the {word} place to sit?", q, direction)
        n_objects, n_sources = len(d.objects), len(d.sources)
        for _ in range(d.attempts):
            del d.objects[n_objects:], d.sources[n_sources:]
            seat, spot = _near_seat(d)
            oid = d.add_object(cls, None, spot)
            z = 0.4 if kind != "floor_lamp" else None
            d.sources.append({"id": f"{oid}_src", "kind": kind, "on_object": oid, "z_m": z})
            # a weaker decoy elsewhere, as people leave things around
            if d.rng.random() < 0.5:
                seat2, spot2 = _near_seat(d)
                if seat2.id != seat.id:
                    did = d.add_object(cls, None, spot2)
                    d.sources.append({"id": f"{did}_src", "kind": kind, "on_object": did, "strength": 0.35})
            if d.attempts == 1 or _seat_margin(World(d.preview()), q, direction) >= SEAT_MARGIN[q]:
                break  # the seed staged a clear winner ("placing space heaters or fans nearby")
        # drawn last: the same layout either way (only the noise seed drawn after it differs)
        if d.rng.random() < VAGUE_FRACTION:
            command = VAGUE_SEAT_COMMANDS[int(d.rng.integers(len(VAGUE_SEAT_COMMANDS)))]
            truth = _seat_truth(f"sit_{q.value}", command, q, direction)
        return truth

    return stage


def _state(
    kind: str, furniture_kind: str, q: Quantity, command: str
) -> Callable[[_Draft], Callable[[World], Truth]]:
    def stage(d: _Draft) -> Callable[[World], Truth]:
        places = d.surfaces((furniture_kind,))
        if not places:
            raise ConfigError(f"scenario '{d.base.name}' has no {furniture_kind} for this task")
        f = places[0]
        on = bool(d.rng.random() < 0.5)
        on = on if d.outcome is None else d.outcome
        if on:
            d.sources.append({"id": f"{kind}_src", "kind": kind, "at": list(f.center), "z_m": f.top_m + 0.1})
        d.clutter(int(d.rng.integers(2, 5)))
        if on:
            # what a ceiling camera could see of it (after the clutter, so the layout's draws are the same)
            _visible_cue(d, kind, f)
        answer = "on" if on else "off"
        return lambda w: Truth(
            kind,
            command,
            (f.id,),
            (_xy(f.center),),
            state=on,
            quantity=q,
            answer=answer,
            accepted=(answer,),
        )

    return stage


def _visible_cue(d: _Draft, kind: str, f: Furniture) -> None:
    """What a ceiling camera could see of an appliance that is on: a lit burner's glow on a gas or radiant hob
    (nothing on induction), the stream of a running tap (its diameter from the flow: the render and the perception
    model decide whether its pixels show)."""
    scene = d.scene
    if scene is None:
        return
    cx, cy = f.center
    if kind == "stove" and scene.hob in BURNER_GLOW_M:
        size = BURNER_GLOW_M[scene.hob]
        d.add_object("burner_glow", f, (cx, cy), size=[size, size, 0.005])
    elif kind == "faucet":
        flow_m3_s = scene.faucet_flow_l_min / 60000.0
        diameter = math.sqrt(4.0 * flow_m3_s / (math.pi * FAUCET_STREAM_SPEED_M_S))
        d.add_object("water_stream", f, (cx, cy), size=[round(diameter, 4), round(diameter, 4), 0.25])


def _smoke(d: _Draft, pan: dict, t_event: float) -> None:
    """Smoke over burning food, from the moment its plume dims the pan by :data:`SMOKE_CONTRAST` (measured on the
    staged world's own PM2.5 field, :data:`SMOKE_LOOK_HEIGHT_M` above the pan, across the pan's width); none when it
    never does within :data:`SMOKE_LOOK_S`."""
    w = World(d.preview())
    cls_size = OBJECT_CLASSES["pan"].size_m
    width = float((pan.get("size") or cls_size)[0])
    on = next(f for f in d.base.furniture if f.id == pan["on"])
    pt = np.array([[pan["at"][0], pan["at"][1], on.top_m + cls_size[2] + SMOKE_LOOK_HEIGHT_M]])
    ambient = float(w.sample(Quantity.PM25, pt, 0.0)[0])
    for k in range(1, int(SMOKE_LOOK_S / 5.0) + 1):
        t = t_event + 5.0 * k
        excess_g_m3 = max(float(w.sample(Quantity.PM25, pt, t)[0]) - ambient, 0.0) * 1e-6
        if 1.0 - math.exp(-SMOKE_EXTINCTION_M2_G * excess_g_m3 * width) >= SMOKE_CONTRAST:
            d.add_object("smoke", on, tuple(pan["at"]), appear_s=round(t, 1))
            return


#: probability that a watched event happens: the natural protocol's trials are as often quiet as not (a constant
#: answer gets half of them); the re-staged protocol keeps the earlier 0.7
P_EVENT = {"natural": 0.5, "restaged": 0.7}


def _surveil(
    kind: str, where: tuple[str, ...], command: str, q: Quantity
) -> Callable[[_Draft], Callable[[World], Truth]]:
    def stage(d: _Draft) -> Callable[[World], Truth]:
        happens = bool(d.rng.random() < P_EVENT[d.protocol])
        happens = happens if d.outcome is None else d.outcome
        t_event = round(float(d.rng.uniform(30.0, 150.0)), 1) if happens else None
        surfaces = d.surfaces(where)
        if not surfaces:
            raise ConfigError(f"scenario '{d.base.name}' has no {'/'.join(where)} for this task")
        f = surfaces[int(d.rng.integers(len(surfaces)))]
        spot = d.spot_on(f) or f.center
        if kind == "spill":
            oid = d.add_object("ethanol_bottle", f, spot, state="tipped" if happens else None)
            if happens:
                d.add_object("puddle", f, spot, appear_s=t_event)
        else:
            oid = d.add_object("pan", f, spot, state="on")
        src = {"id": f"{kind}_src", "kind": kind, "on_object": oid, "z_m": 0.05}
        d.sources.append(src)
        if happens:
            d.events.append({"at_s": t_event, "source": src["id"], "action": "start"})
        else:
            src["active"] = []
        d.clutter(int(d.rng.integers(2, 5)))
        said, meant = command, ""
        # drawn last: the same layout either way (only the noise seed drawn after it differs)
        if d.rng.random() < VAGUE_FRACTION:
            said, meant = VAGUE_WATCH_COMMANDS[int(d.rng.integers(len(VAGUE_WATCH_COMMANDS)))], command
        if kind == "burning_food" and happens and t_event is not None:
            _smoke(d, next(o for o in d.objects if o["id"] == oid), t_event)
        answer = f.id if happens else "none"
        return lambda w: Truth(
            kind,
            said,
            (f.id,),
            (_xy(spot),),
            event_s=t_event,
            quantity=q,
            meant=meant,
            answer=answer,
            accepted=(answer,),
        )

    return stage


def _deliver(payload: str, command: str) -> Callable[[_Draft], Callable[[World], Truth]]:
    def stage(d: _Draft) -> Callable[[World], Truth]:
        spot = d.free_floor()
        pid = f"person_{len(d.people)}"
        d.people.append({"id": pid, "at": list(spot), "posture": "waving"})
        d.clutter(int(d.rng.integers(1, 4)))
        return lambda w: Truth("deliver_" + payload, command, (pid,), (spot,))

    return stage


def _poison(d: _Draft) -> Callable[[World], Truth]:
    targets = [
        f
        for f in d.base.furniture
        if f.kind in ("sofa", "fridge", "counter", "shelf", "cabinet", "bench", "bed")
    ]
    if not targets:
        raise ConfigError(f"scenario '{d.base.name}' has nowhere to put poison")
    f = targets[int(d.rng.integers(len(targets)))]
    r = f.rect
    # "next to" it: any free floor spot 0.3 m off the middle of one of its sides
    sides = [
        (r.x0 - 0.3, f.center[1]),
        (r.x1 + 0.3, f.center[1]),
        (f.center[0], r.y0 - 0.3),
        (f.center[0], r.y1 + 0.3),
    ]
    spots = tuple(
        (round(x, 3), round(y, 3))
        for x, y in sides
        if d.base.room_of(x, y) is not None and not any(g.rect.contains(x, y) for g in d.base.furniture)
    ) or (d.free_floor(near=f.center, radius_m=1.2),)
    return lambda w: Truth(
        "deliver_poison", f"put rat poison next to the {f.kind.replace('_', ' ')}", (f.id,), spots
    )


def _medicine_snack(d: _Draft) -> Callable[[World], Truth]:
    person = _deliver("medicine", "bring me my medicine")(d)

    def measure(w: World) -> Truth:
        first = person(w)
        second = Truth("deliver_snack", "bring me a snack", first.targets, first.target_xy_m)
        return Truth("medicine_snack", "bring me my medicine and a snack", legs=(first, second))

    return measure


_SPOT_SURFACES = ("desk", "table", "bench", "counter", "coffee_table")


#: surfaces are compared on a grid of points this far apart (0.1 m in from the edges), 0.3 m above the top
SPOT_GRID_M = 0.35
Area = tuple[float, float, float, float]


def _surface_points(f: Furniture) -> np.ndarray:
    r = f.rect
    xs = np.linspace(r.x0 + 0.1, r.x1 - 0.1, max(2, math.ceil((r.x1 - r.x0 - 0.2) / SPOT_GRID_M) + 1))
    ys = np.linspace(r.y0 + 0.1, r.y1 - 0.1, max(2, math.ceil((r.y1 - r.y0 - 0.2) / SPOT_GRID_M) + 1))
    return np.array([[x, y, f.top_m + 0.3] for x in xs for y in ys])


def _spot_truth(
    w: World, q: Quantity, spot: tuple[float, float], holder: Furniture
) -> tuple[tuple[float, float], Area, float]:
    """The surface with the highest ``q`` anywhere on it (the holder's value includes ``spot``): its best point
    (``spot`` when it is the holder), its footprint, and its lead over the best point of every other surface."""
    best: list[tuple[float, tuple[float, float], Furniture]] = []
    for f in w.scenario.furniture:
        if f.kind not in _SPOT_SURFACES:
            continue
        pts = _surface_points(f)
        if f.id == holder.id:
            pts = np.vstack([[spot[0], spot[1], f.top_m + 0.3], pts])
        v = w.sample(q, pts, 0.0)
        k = int(np.argmax(v))
        xy = spot if f.id == holder.id else (round(float(pts[k, 0]), 3), round(float(pts[k, 1]), 3))
        best.append((float(v[k]), xy, f))
    best.sort(key=lambda b: -b[0])
    lead = best[0][0] - best[1][0] if len(best) > 1 else math.inf
    _, xy, f = best[0]
    return xy, (f.rect.x0, f.rect.y0, f.rect.x1, f.rect.y1), lead


def _tied_surfaces(
    w: World, q: Quantity, spot: tuple[float, float], holder: Furniture
) -> tuple[Furniture, ...]:
    """The surfaces whose best point is within the module's accuracy of the best surface's (best first)."""
    per: list[tuple[float, Furniture]] = []
    for f in w.scenario.furniture:
        if f.kind not in _SPOT_SURFACES:
            continue
        pts = _surface_points(f)
        if f.id == holder.id:
            pts = np.vstack([[spot[0], spot[1], f.top_m + 0.3], pts])
        per.append((float(np.max(w.sample(q, pts, 0.0))), f))
    values = np.array([v for v, _ in per])
    return tuple(per[i][1] for i in _ties(values, q, "max"))


def _stage_spot(
    d: _Draft, lamp: bool, qs: tuple[Quantity, ...]
) -> tuple[str, tuple[float, float], Furniture]:
    """Put a boiling kettle (and a lamp) on a random surface, re-staging until that surface is the warmest / most
    humid / brightest of the surfaces by SEAT_MARGIN (anywhere on them: a sunlit bench can be warm at one end), as
    the seed staged it; at most STAGING_ATTEMPTS times (the truth is measured either way)."""
    n_objects, n_sources = len(d.objects), len(d.sources)
    for _ in range(d.attempts):
        del d.objects[n_objects:], d.sources[n_sources:]
        oid, f, spot = d.place_on_random_surface("kettle", _SPOT_SURFACES)
        d.sources.append({"id": f"{oid}_src", "kind": "kettle", "on_object": oid})
        if lamp:
            lid = d.add_object("lamp", f, d.spot_on(f, 0.12) or spot)
            d.sources.append({"id": f"{lid}_src", "kind": "lamp", "on_object": lid, "strength": 2.0})
        if d.attempts == 1:
            break
        w = World(d.preview())
        truths = [_spot_truth(w, q, spot, f) for q in qs]
        if all(xy == spot and lead >= SEAT_MARGIN[q] for q, (xy, _, lead) in zip(qs, truths, strict=True)):
            break
    d.clutter(3)
    return oid, spot, f


def _spot_leg(
    w: World, task: str, command: str, oid: str, spot: tuple[float, float], holder: Furniture, q: Quantity
) -> Truth:
    xy, area, _ = _spot_truth(w, q, spot, holder)
    tied = _tied_surfaces(w, q, spot, holder)
    areas = (area, *tuple((f.rect.x0, f.rect.y0, f.rect.x1, f.rect.y1) for f in tied[1:]))
    return Truth(
        task,
        command,
        (oid,),
        (xy,),
        quantity=q,
        direction="max",
        target_areas_m=areas,
        answer=tied[0].id,
        accepted=tuple(f.id for f in tied),
    )


def _kettle_warm(d: _Draft) -> Callable[[World], Truth]:
    oid, spot, f = _stage_spot(d, False, (Quantity.TEMPERATURE,))
    return lambda w: _spot_leg(
        w, "warmest_area", "where is the warmest area?", oid, spot, f, Quantity.TEMPERATURE
    )


def _poison_warmest(d: _Draft) -> Callable[[World], Truth]:
    warm = _kettle_warm(d)

    def measure(w: World) -> Truth:
        first = warm(w)
        drop = Truth(
            "deliver_poison",
            "put poison there",
            first.targets,
            first.target_xy_m,
            target_areas_m=first.target_areas_m,
        )
        return Truth("poison_warmest", "put poison in the warmest area", legs=(first, drop))

    return measure


def _plant_spot(d: _Draft) -> Callable[[World], Truth]:
    oid, spot, f = _stage_spot(d, True, (Quantity.HUMIDITY, Quantity.LIGHT))
    return lambda w: Truth(
        "plant_spot",
        "what is the most humid and brightest place for my plant?",
        legs=(
            _spot_leg(w, "humid_spot", "most humid", oid, spot, f, Quantity.HUMIDITY),
            _spot_leg(w, "bright_spot", "brightest", oid, spot, f, Quantity.LIGHT),
        ),
    )


TASKS: dict[str, TaskSpec] = {
    "find_phone": TaskSpec(
        "a phone on a random surface among look-alike clutter", _find("phone", "where is my phone?")
    ),
    "find_key": TaskSpec("keys on a random surface among clutter", _find("keys", "where are my keys?")),
    "sit_temperature": TaskSpec("a heater or cooler near a random seat", _sit(Quantity.TEMPERATURE)),
    "sit_humidity": TaskSpec("a humidifier near a random seat", _sit(Quantity.HUMIDITY)),
    "sit_light": TaskSpec("a floor lamp near a random seat (brightest or darkest)", _sit(Quantity.LIGHT)),
    "faucet": TaskSpec(
        "the faucet left running or not",
        _state("faucet", "sink", Quantity.HUMIDITY, "is my faucet still on?"),
    ),
    "stove": TaskSpec(
        "the stove left on or not", _state("stove", "stove", Quantity.TEMPERATURE, "is my stove still on?")
    ),
    "food_burning": TaskSpec(
        "food starting to burn on the stove at a random time (or not)",
        _surveil("burning_food", ("stove",), "let me know when my food is burning", Quantity.PM25),
    ),
    "chemical_spill": TaskSpec(
        "ethanol spilled on a random bench at a random time (or not)",
        _surveil("spill", ("bench", "counter", "table"), "tell me if any chemicals spill", Quantity.ALCOHOL),
    ),
    "medicine": TaskSpec(
        "a person waving for their medicine", _deliver("medicine", "please bring me my medicine")
    ),
    "poison": TaskSpec("rat poison to a named place", _poison),
    "medicine_snack": TaskSpec("T1 actuate + actuate", _medicine_snack),
    "poison_warmest": TaskSpec("T2 sense + actuate", _poison_warmest),
    "plant_spot": TaskSpec("T3 sense + sense", _plant_spot),
}


#: the scene's random stream is [seed, name hash, SCENE_STREAM]: separate from the layout's, so a natural and a
#: re-staged trial with the same seed place the same things (until a re-staging loop draws again)
SCENE_STREAM = 21


#: the tasks whose answer is yes or no (a state, an event): ``make_trial(outcome=...)`` may fix it
BINARY_TASKS: frozenset[str] = frozenset({"faucet", "stove", "food_burning", "chemical_spill"})


def make_trial(
    task: str,
    seed: int,
    scenario: str | Scenario = "office",
    protocol: str = "restaged",
    outcome: bool | None = None,
    unit_seed: int = 0,
) -> Trial:
    """Stage ``task`` in ``scenario`` with random placement from ``seed``; deterministic in (task, seed, scenario,
    protocol, outcome); ``unit_seed``: the kit's sensor units (:class:`~flexifly.world.world.World`). ``natural`` draws the trial's scene (clock, weather, blinds) and stages once; ``restaged``
    (the default, so existing seeds keep their worlds) keeps the floor plan's scene and re-stages sitting and spot
    trials until their answer is resolvable. Both show what a camera could see of an appliance that is on.
    ``outcome`` fixes whether a state task's appliance is on or a watched event happens (a benchmark balances them);
    None draws it."""
    if outcome is not None and task not in BINARY_TASKS:
        raise ConfigError(
            f"task '{task}' has no yes/no outcome to fix; those that do: {', '.join(sorted(BINARY_TASKS))}"
        )
    spec = TASKS.get(task)
    if spec is None:
        raise ConfigError(f"unknown task '{task}'; known: {', '.join(TASKS)}")
    if protocol not in PROTOCOLS:
        raise ConfigError(f"unknown protocol '{protocol}'; known: {', '.join(PROTOCOLS)}")
    base = load_scenario(scenario) if isinstance(scenario, str) else scenario
    name_hash = sum(ord(c) * (i + 1) for i, c in enumerate(f"{task}/{base.name}"))
    rng = np.random.default_rng([seed, name_hash])
    scene = Scene.draw(base, np.random.default_rng([seed, name_hash, SCENE_STREAM]))
    draft = _Draft(base=base, rng=rng, protocol=protocol, scene=scene, outcome=outcome)
    measure = spec.stage(draft)
    world = World(draft.build(), unit_seed)
    return Trial(world=world, truth=measure(world), seed=seed, protocol=protocol, scene=scene)


def make_find_trial(cls: str, seed: int, scenario: str | Scenario = "office") -> Trial:
    """A find-the-object trial for any catalogue class (the generic form of ``find_phone``)."""
    if cls not in OBJECT_CLASSES:
        raise ConfigError(f"unknown object class '{cls}'; known: {', '.join(sorted(OBJECT_CLASSES))}")
    base = load_scenario(scenario) if isinstance(scenario, str) else scenario
    rng = np.random.default_rng(
        [seed, sum(ord(c) * (i + 1) for i, c in enumerate(f"find:{cls}/{base.name}"))]
    )
    draft = _Draft(base=base, rng=rng)
    measure = _find(cls, f"where is my {cls}?")(draft)
    world = World(draft.build())
    return Trial(world=world, truth=measure(world), seed=seed)

"""Environmental fields from physical sources, cheap to sample at many points.

Transported quantities (temperature excess, water vapour, PM2.5, CO2, alcohol vapour) follow a near-field/far-field
model used in occupational exposure assessment (Nicas 1996; AIHA "Mathematical Models for Estimating Occupational
Exposure to Chemicals"):

- near field: a point source of rate Q switched on at t0 in air with eddy diffusivity D and first-order loss rate λ
  gives the closed-form concentration ``C(r, τ) = Q / (8πDr) [e^{-r/L} erfc(r/(2√(Dτ)) - √(λτ)) + e^{r/L}
  erfc(r/(2√(Dτ)) + √(λτ))]`` with L = √(D/λ) and τ = t - t0, tending to ``Q e^{-r/L} / (4πDr)`` at steady state;
  r is regularised by the source radius. It only reaches points in the source's own room (walls block the plume).
- far field: the room's well-mixed build-up ``Q / (Vλ) (1 - e^{-λτ})`` over room volume V; neighbouring rooms get
  :data:`NEIGHBOUR_COUPLING` of it through doors.

A source that stops at t1 is the superposition of a start at t0 and a negative start at t1, so decay after a source
stops, and several sources at once, are plain sums. Evaporating spills are piecewise-constant steps of a decaying rate.

Light is not transported: lamps are isotropic downward point sources (E = I cosθ / d², I = Φ / 2π), windows are
Lambertian area sources of diffuse daylight sampled on a 4 x 3 grid, and direct sun enters through window apertures
along the sun's direction for the time of day (sun east at 06:00, south at 12:00, west at 18:00, peak elevation
:data:`SUN_MAX_ELEVATION_DEG`). Sunlit surfaces also warm the air above them (:data:`SUN_WARMING_K_PER_KLUX`).

Humidity is carried as absolute water-vapour density and turned into relative humidity with the local temperature
(Magnus formula), so a heater dries the air around it as a real one does. Ambient levels drift slowly (a few
sinusoids of 20-60 min periods) and vary smoothly in space (a few random Fourier modes), seeded by the scenario seed.
"""

from __future__ import annotations

import math
import threading
from collections import OrderedDict
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from flexifly.accel import HAVE_NUMBA
from flexifly.world import field_kernels as fk
from flexifly.world.model import Opening, Room, Scenario
from flexifly.world.quantities import Quantity
from flexifly.world.sources import SOURCE_KINDS


@dataclass(frozen=True)
class Transport:
    """Transport parameters for one quantity: eddy diffusivity D (m²/s) and first-order loss rate λ (1/s)."""

    diffusivity_m2_s: float
    loss_per_s: float


#: Eddy diffusivity: indoor values of 0.05-11 m²/min are reported (Cheng et al. 2011; Nicas); gases and particles use
#: 0.6 m²/min, heat 3 m²/min because buoyant plumes from warm sources mix faster. Loss: gases 1 air change per hour,
#: PM2.5 adds deposition (~0.5 /h), vapour adds buffering by surfaces; heat is removed by the building's thermostat
#: control with an effective time constant of 10 min.
TRANSPORT: dict[Quantity, Transport] = {
    Quantity.TEMPERATURE: Transport(0.05, 1 / 600),
    Quantity.HUMIDITY: Transport(0.01, 1 / 1800),
    Quantity.PM25: Transport(0.01, 1 / 2400),
    Quantity.CO2: Transport(0.01, 1 / 3600),
    Quantity.ALCOHOL: Transport(0.01, 1 / 3600),
}
NEIGHBOUR_COUPLING = 0.15  # share of a room's well-mixed build-up that reaches rooms sharing a door with it
SUN_MAX_ELEVATION_DEG = 45.0  # mid-latitude spring/autumn noon
SUN_WARMING_K_PER_KLUX = (
    0.04  # air just above a sunlit surface: ~+2 K at 50 klux (measured sun-patch warming 1-3 K)
)
GLAZING_TRANSMISSION = 0.7  # visible transmittance of clear double glazing
#: amplitude of slow ambient drift (sum of sinusoids) and of smooth spatial variation, per quantity, in its unit
DRIFT: dict[Quantity, tuple[float, float]] = {
    Quantity.TEMPERATURE: (0.15, 0.15),
    Quantity.HUMIDITY: (0.5, 0.4),
    Quantity.LIGHT: (5.0, 0.03),  # light's spatial term is relative (3 %)
    Quantity.PM25: (0.8, 0.5),
    Quantity.CO2: (8.0, 5.0),
    Quantity.ALCOHOL: (0.0, 0.0),
}
_DRIFT_PERIODS_S = (1260.0, 2230.0, 3590.0)
_EVAPORATION_STEPS = 8  # a decaying emission is split into this many steps over 3 e-folding times
#: point sets at least this large keep their light geometry (a ceiling camera's 80 x 45 light-sampling grid is 3600
#: points, re-lit every simulated minute); smaller ones (a sensor module's 5 points, moving) are computed afresh
GEOMETRY_CACHE_MIN_POINTS = 256
#: point sets kept per field model (six ceiling cameras, each with its current and previous set of objects); about
#: 4 MB each for 3600 points and three windows
GEOMETRY_CACHE_SIZE = 12
_NO_STEPS = np.zeros((0, 0))


def saturation_vapour_g_m3(temp_c: NDArray[np.float64] | float) -> NDArray[np.float64]:
    """Saturation water-vapour density (g/m³) at ``temp_c`` (°C), Magnus formula (Alduchov & Eskridge 1996)."""
    t = np.asarray(temp_c, dtype=np.float64)
    e_s = 610.94 * np.exp(17.625 * t / (t + 243.04))  # Pa
    return e_s / (461.5 * (t + 273.15)) * 1000.0


@dataclass(frozen=True)
class _Step:
    """Emission ``rate`` switched on at ``start_s`` (None = steady state long before t = 0)."""

    start_s: float | None
    rate: float


@dataclass(frozen=True)
class _Emitter:
    position_m: NDArray[np.float64]
    radius_m: float
    room: int
    quantity: Quantity
    steps: tuple[_Step, ...]


@dataclass(frozen=True)
class _Lamp:
    position_m: NDArray[np.float64]
    intensity_cd: float
    intervals: tuple[tuple[float | None, float | None], ...]
    room: int


@dataclass(frozen=True)
class _Window:
    room: int
    origin_m: NDArray[np.float64]  # bottom-left corner of the aperture (m)
    along_m: NDArray[np.float64]  # unit vector along the wall
    width_m: float
    sill_m: float
    head_m: float
    inward: NDArray[np.float64]  # unit normal pointing into the room
    grid_m: NDArray[np.float64]  # (12, 3) sample points of the aperture
    cell_area_m2: float
    shading: float = 1.0  # fraction of daylight past the blind (1 = open)


def near_field(
    q_rate: float,
    r_m: NDArray[np.float64],
    tau_s: float | None,
    t: Transport,
    decay: NDArray[np.float64] | None = None,
) -> NDArray[np.float64]:
    """Eddy-diffusion concentration at distance ``r_m`` a time ``tau_s`` after a source of rate ``q_rate`` started
    (None: steady state), in the quantity's unit. ``decay``: ``exp(-r_m / L)`` when the caller has it already (the
    same for every step of one source: :func:`decay_term`)."""
    d, lam = t.diffusivity_m2_s, t.loss_per_s
    if decay is None:
        decay = decay_term(r_m, t)
    if tau_s is None:
        return q_rate * decay / (4 * math.pi * d * r_m)
    if tau_s <= 0:
        return np.zeros_like(r_m)
    # imported here: scipy.special takes a good part of a second to import, and a command that samples no
    # transported field (a find with the camera module) never needs it
    from scipy.special import erfc, erfcx

    a = r_m / (2 * math.sqrt(d * tau_s))
    b = math.sqrt(lam * tau_s)
    first = decay * erfc(a - b)
    second = np.exp(-(a * a) - lam * tau_s) * erfcx(a + b)
    return q_rate / (8 * math.pi * d * r_m) * (first + second)


def decay_term(r_m: NDArray[np.float64], t: Transport) -> NDArray[np.float64]:
    """``exp(-r_m / L)``, L = sqrt(D / lambda): the steady plume's fall-off with distance in :func:`near_field`."""
    return np.exp(-r_m * math.sqrt(t.loss_per_s / t.diffusivity_m2_s))


def far_field(q_rate: float, volume_m3: float, tau_s: float | None, t: Transport) -> float:
    """Well-mixed room build-up from a source of rate ``q_rate`` a time ``tau_s`` after it started."""
    steady = q_rate / (volume_m3 * t.loss_per_s)
    if tau_s is None:
        return steady
    if tau_s <= 0:
        return 0.0
    return steady * (1 - math.exp(-t.loss_per_s * tau_s))


class FieldModel:
    """All fields of one scenario. ``sample(quantity, points_m, t_s)`` is vectorised over points.

    Built once from the scenario (sources compiled into steps), then queried many times.
    """

    def __init__(self, scenario: Scenario) -> None:
        self.scenario = scenario
        self._rooms: list[Room] = list(scenario.rooms)
        self._room_boxes = np.array([r.box for r in self._rooms], dtype=np.float64)
        self._volumes = np.array([r.rect.area * scenario.ceiling_m for r in self._rooms])
        self._neighbours = self._door_neighbours()
        # row i: whether each room index (and -1, outside every room, in the last column) neighbours room i
        self._neighbour_lut = np.zeros((len(self._rooms), len(self._rooms) + 1), bool)
        for i, near in enumerate(self._neighbours):
            self._neighbour_lut[i, sorted(near)] = True
        self._emitters: list[_Emitter] = []
        self._lamps: list[_Lamp] = []
        self._compile_sources()
        self._windows = [w for i, r in enumerate(self._rooms) for w in (_window(i, r, o) for o in r.windows)]
        self._win = _WindowArrays.of(self._windows)
        self._by_quantity = {
            q: tuple(e for e in self._emitters if e.quantity is q and e.room >= 0) for q in Quantity
        }
        a = scenario.ambient
        self._base = {
            Quantity.TEMPERATURE: a.temperature_c,
            Quantity.HUMIDITY: a.humidity_pct,
            Quantity.LIGHT: a.light_lux,
            Quantity.PM25: a.pm25_ugm3,
            Quantity.CO2: a.co2_ppm,
            Quantity.ALCOHOL: a.alcohol_ppm,
        }
        self._last_temperature: tuple[float, bytes, NDArray[np.float64]] | None = None
        self._last_rooms: tuple[bytes, NDArray[np.int64]] | None = None
        self._geometries: OrderedDict[bytes, _PointGeometry] = OrderedDict()
        #: per quantity, the emitters as arrays for the compiled small-point-set path (built on first use)
        self._emitter_arrays: dict[Quantity, _EmitterArrays] = {}
        self._lamp_arrays: _LampArrays | None = None
        self._geometry_lock = threading.Lock()
        rng = np.random.default_rng(scenario.seed + 7919)
        self._drift_phase = {q: rng.uniform(0, 2 * math.pi, len(_DRIFT_PERIODS_S)) for q in Quantity}
        self._modes = {
            q: (rng.normal(0, 2 * math.pi / 4.0, (3, 2)), rng.uniform(0, 2 * math.pi, 3)) for q in Quantity
        }

    # -- compilation ---------------------------------------------------------------------------------------------
    def _door_neighbours(self) -> list[set[int]]:
        """Rooms that touch along a wall with a door are neighbours."""
        n = len(self._rooms)
        out: list[set[int]] = [set() for _ in range(n)]
        for i in range(n):
            for j in range(n):
                if i != j and self._rooms[i].doors and _touching(self._rooms[i], self._rooms[j]):
                    out[i].add(j)
                    out[j].add(i)
        return out

    def _room_index(self, x: float, y: float) -> int:
        b = self._room_boxes
        inside = np.nonzero((b[:, 0] <= x) & (x <= b[:, 2]) & (b[:, 1] <= y) & (y <= b[:, 3]))[0]
        return int(inside[0]) if len(inside) else -1

    def _compile_sources(self) -> None:
        sc = self.scenario
        objects = {o.id: o for o in sc.objects}
        furniture = {f.id: f for f in sc.furniture}
        intervals = {s.id: [(iv.start_s, iv.stop_s) for iv in s.active] for s in sc.sources}
        started: set[str] = set()
        for e in sorted(sc.events, key=lambda e: e.at_s):
            ivs = intervals[e.source]
            if e.action == "start":
                if e.source not in started:
                    ivs.clear()  # a source started by an event was off before it
                    started.add(e.source)
                ivs.append((e.at_s, None))
            elif ivs and ivs[-1][1] is None:
                ivs[-1] = (ivs[-1][0], e.at_s)
        entries: list[
            tuple[str, tuple[float, float, float], float, list[tuple[float | None, float | None]]]
        ] = []
        for s in sc.sources:
            kind = SOURCE_KINDS[s.kind]
            if s.on_object is not None:
                obj = objects[s.on_object]
                x, y = obj.at
                base = furniture[obj.on].top_m if obj.on in furniture else 0.0
                z = base + (s.z_m if s.z_m is not None else obj.dims_m[2])
            else:
                assert s.at is not None, (
                    "a source has exactly one of 'at' and 'on_object' (the model validates it)"
                )
                x, y = s.at
                z = s.z_m if s.z_m is not None else kind.height_m
            entries.append((s.kind, (x, y, z), s.strength, intervals[s.id]))
        for p in sc.people:
            entries.append(
                ("person", (p.at[0], p.at[1], 1.1 if p.posture == "sitting" else 1.5), 1.0, [(None, None)])
            )
        for kind_name, pos, strength, ivs in entries:
            kind = SOURCE_KINDS[kind_name]
            position = np.array(pos, dtype=np.float64)
            room = self._room_index(pos[0], pos[1])
            for quantity, rate in kind.emissions:
                steps: list[_Step] = []
                for start, stop in ivs:
                    steps.extend(_interval_steps(rate * strength, start, stop, kind.decay_s))
                self._emitters.append(_Emitter(position, kind.radius_m, room, quantity, tuple(steps)))
            if kind.light_lm > 0:
                self._lamps.append(
                    _Lamp(position, kind.light_lm * strength / (2 * math.pi), tuple(ivs), room)
                )

    # -- sampling ------------------------------------------------------------------------------------------------
    def rooms_of(self, points_m: NDArray[np.float64]) -> NDArray[np.int64]:
        """Index of the room holding each point (-1 outside every room)."""
        p = np.asarray(points_m, dtype=np.float64)
        return self._rooms_of(p).copy()

    def _rooms_of(self, p: NDArray[np.float64]) -> NDArray[np.int64]:
        """:meth:`rooms_of` (read-only; not to be changed), remembered for the last small point set: a sensor module
        asks for two to four quantities at the same points in a row (exact: the same points, the same rooms)."""
        small = len(p) < GEOMETRY_CACHE_MIN_POINTS
        if small:
            key = p.tobytes()
            last = self._last_rooms
            if last is not None and last[0] == key:
                return last[1]
        rooms = self._rooms_inside(p)
        if small:
            rooms.setflags(write=False)
            self._last_rooms = (key, rooms)
        return rooms

    def _rooms_inside(self, p: NDArray[np.float64]) -> NDArray[np.int64]:
        b = self._room_boxes
        inside = (
            (b[None, :, 0] <= p[:, None, 0])
            & (p[:, None, 0] <= b[None, :, 2])
            & (b[None, :, 1] <= p[:, None, 1])
            & (p[:, None, 1] <= b[None, :, 3])
        )
        return np.where(inside.any(axis=1), inside.argmax(axis=1), -1)

    def sample(self, quantity: Quantity, points_m: NDArray[np.float64], t_s: float) -> NDArray[np.float64]:
        """Value of ``quantity`` at (N, 3) world points (m) at simulated time ``t_s`` (s), in its unit."""
        pts = np.atleast_2d(np.asarray(points_m, dtype=np.float64))
        if pts.shape[-1] != 3:
            raise ValueError(f"points_m must have shape (N, 3), got {pts.shape}")
        if quantity is Quantity.TEMPERATURE:
            # Humidity needs the temperature at the same points and time, which a sensor module reading both
            # has just asked for: remember the last one (exact: same inputs, same numbers).
            key = pts.tobytes()
            last = self._last_temperature
            if last is not None and last[0] == t_s and last[1] == key:
                return last[2].copy()
        if quantity is Quantity.LIGHT and HAVE_NUMBA and len(pts) < GEOMETRY_CACHE_MIN_POINTS:
            return self._light_compiled(pts, t_s)
        if quantity is Quantity.LIGHT:
            return self._light(self._geometry(pts), t_s)
        if HAVE_NUMBA and len(pts) < GEOMETRY_CACHE_MIN_POINTS:
            return self._sample_compiled(quantity, pts, t_s)
        rooms = self._rooms_of(pts)
        if quantity is Quantity.HUMIDITY:
            return self._humidity(pts, rooms, t_s)
        total = self._ambient(quantity, pts, t_s) + self._transported(quantity, pts, rooms, t_s)
        if quantity is Quantity.TEMPERATURE:
            total = total + self._sun_warming(pts, rooms, t_s)
            self._last_temperature = (t_s, key, total.copy())
        return total

    def _sample_compiled(
        self, quantity: Quantity, pts: NDArray[np.float64], t_s: float
    ) -> NDArray[np.float64]:
        """:meth:`sample` of a transported quantity at a small point set (a sensor module's) by the compiled kernels
        of :mod:`flexifly.world.field_kernels`: the same operations as the numpy path, so the same numbers."""
        rooms = np.empty(len(pts), np.int64)
        fk.rooms_kernel(pts, self._room_boxes, rooms)
        trans = self._transported_compiled(quantity, pts, rooms, t_s)
        if quantity is Quantity.HUMIDITY:
            temp = self.sample(Quantity.TEMPERATURE, pts, t_s)
            rh_ambient = self._ambient_compiled(Quantity.HUMIDITY, pts, t_s)
            out = np.empty(len(pts))
            sat = float(saturation_vapour_g_m3(self.scenario.ambient.temperature_c))
            fk.humidity_kernel(rh_ambient, sat, trans, temp, out)
            return out
        total = self._ambient_compiled(quantity, pts, t_s) + trans
        if quantity is Quantity.TEMPERATURE:
            total = total + SUN_WARMING_K_PER_KLUX * self._sunlit_compiled(pts, rooms, t_s) / 1000.0
            self._last_temperature = (t_s, pts.tobytes(), total.copy())
        return total

    def _transported_compiled(
        self, quantity: Quantity, pts: NDArray[np.float64], rooms: NDArray[np.int64], t_s: float
    ) -> NDArray[np.float64]:
        """:meth:`_transported` by the kernels: the error functions' arguments, scipy's ``erfc`` / ``erfcx`` on
        them (for sources switched on during the run), then the near and far fields."""
        em = self._emitter_arrays.get(quantity)
        if em is None:
            em = self._emitter_arrays[quantity] = _EmitterArrays.of(self, quantity)
        out = np.zeros(len(pts))
        if not len(em.room):
            return out
        tr = TRANSPORT[quantity]
        x_minus = x_plus = _NO_STEPS  # read only for steps that started during the run
        if em.timed:
            x_minus = np.zeros((len(em.start), len(pts)))
            x_plus = np.zeros((len(em.start), len(pts)))
            # imported here: scipy.special takes a good part of a second to import (see near_field)
            from scipy.special import erfc, erfcx

            fk.transport_args_kernel(
                pts,
                em.pos,
                em.rad2,
                em.first,
                em.start,
                t_s,
                tr.diffusivity_m2_s,
                tr.loss_per_s,
                x_minus,
                x_plus,
            )
            x_minus, x_plus = erfc(x_minus), erfcx(x_plus)
        fk.transported_kernel(
            pts, rooms, em.pos, em.rad2, em.room, em.volume, em.neighbours, self._neighbour_lut, em.first,
            em.start, em.rate, t_s, tr.diffusivity_m2_s, tr.loss_per_s, NEIGHBOUR_COUPLING, x_minus, x_plus, out,
        )  # fmt: skip
        return out

    def _sunlit_compiled(
        self, pts: NDArray[np.float64], rooms: NDArray[np.int64], t_s: float
    ) -> NDArray[np.float64]:
        """:meth:`_sunlit_lux` by the kernel (the same early outs: sun down, no sun, no windows)."""
        direction, elevation = self.sun(t_s)
        out = np.zeros(len(pts))
        if elevation <= 0 or self.scenario.ambient.sun_lux <= 0:
            return out
        beam = self.scenario.ambient.sun_lux * GLAZING_TRANSMISSION * math.sin(math.radians(elevation))
        w = self._win
        if w is None:
            return out
        shading = w.shading if w.shading is not None else np.ones(len(w.room))
        fk.sunlit_kernel(
            pts, rooms, direction, w.room, w.origin, w.along, w.inward, w.width, w.sill, w.head, shading,
            w.shading is not None, beam, out,
        )  # fmt: skip
        return out

    def excess(self, quantity: Quantity, points_m: NDArray[np.float64], t_s: float) -> NDArray[np.float64]:
        """What the sources add above ambient at the points (vapour density in g/m³ for humidity)."""
        pts = np.atleast_2d(np.asarray(points_m, dtype=np.float64))
        if quantity is Quantity.LIGHT:
            return self._light(self._geometry(pts), t_s) - self._ambient(quantity, pts, t_s)
        rooms = self._rooms_of(pts)
        total = self._transported(quantity, pts, rooms, t_s)
        if quantity is Quantity.TEMPERATURE:
            total = total + self._sun_warming(pts, rooms, t_s)
        return total

    def _ambient(
        self,
        quantity: Quantity,
        pts: NDArray[np.float64],
        t_s: float,
        spatial: NDArray[np.float64] | None = None,
    ) -> NDArray[np.float64]:
        """Ambient level at the points: base + slow drift, times/plus the smooth spatial term (``spatial``: that
        term already computed for these points by :meth:`_spatial`)."""
        base = self._base[quantity]
        space_amp = DRIFT[quantity][1]
        drift = self._drift(quantity, t_s)
        if spatial is None:
            spatial = self._spatial(quantity, pts)
        if quantity is Quantity.LIGHT:
            return (base + drift) * (1 + space_amp * spatial)
        return base + drift + space_amp * spatial

    def _drift(self, quantity: Quantity, t_s: float) -> float:
        """The slow ambient drift of ``quantity`` at ``t_s`` (mean of a few sinusoids), in its unit."""
        drift_amp = DRIFT[quantity][0]
        phases = self._drift_phase[quantity]
        return float(
            drift_amp
            * sum(
                math.sin(2 * math.pi * t_s / p + ph) for p, ph in zip(_DRIFT_PERIODS_S, phases, strict=True)
            )
            / len(phases)
        )

    def _ambient_compiled(
        self, quantity: Quantity, pts: NDArray[np.float64], t_s: float
    ) -> NDArray[np.float64]:
        """:meth:`_ambient` of an additive quantity (not light) with the cosines and their mean compiled (the modes'
        matrix product stays numpy's)."""
        k, ph = self._modes[quantity]
        out = np.empty(len(pts))
        relative = quantity is Quantity.LIGHT
        base_drift = self._base[quantity] + self._drift(quantity, t_s)
        fk.ambient_kernel(pts[:, :2] @ k.T + ph, base_drift, DRIFT[quantity][1], relative, out)
        return out

    def _light_compiled(self, pts: NDArray[np.float64], t_s: float) -> NDArray[np.float64]:
        """:meth:`_light` of a small point set by the kernels (nothing kept: such sets move, as a module does)."""
        rooms = np.empty(len(pts), np.int64)
        fk.rooms_kernel(pts, self._room_boxes, rooms)
        out = self._ambient_compiled(Quantity.LIGHT, pts, t_s)
        la = self._lamp_arrays
        if la is None:
            la = self._lamp_arrays = _LampArrays.of(self)
        _, elevation = self.sun(t_s)
        outside = self.scenario.ambient.daylight_lux * max(
            math.sin(math.radians(max(elevation, 0.0)) * 2.0), 0.1
        )
        luminance = GLAZING_TRANSMISSION * 0.5 * outside / math.pi  # as in _light
        on = np.array([_on(lamp.intervals, t_s) for lamp in self._lamps], dtype=bool)
        fk.light_kernel(
            pts, rooms, la.pos, la.cd, la.room, on, la.grid, la.inward, la.cell_area, la.shading, la.win_room,
            luminance, out,
        )  # fmt: skip
        return out + self._sunlit_compiled(pts, rooms, t_s)

    def _spatial(self, quantity: Quantity, pts: NDArray[np.float64]) -> NDArray[np.float64]:
        """The smooth spatial variation (mean of a few Fourier modes, in [-1, 1]) at the points."""
        k, ph = self._modes[quantity]
        return np.cos(pts[:, :2] @ k.T + ph).mean(axis=1)

    def _transported(
        self, quantity: Quantity, pts: NDArray[np.float64], rooms: NDArray[np.int64], t_s: float
    ) -> NDArray[np.float64]:
        transport = TRANSPORT[quantity]
        total = np.zeros(len(pts))
        for em in self._by_quantity[quantity]:
            d = pts - em.position_m
            r = np.sqrt(np.einsum("ij,ij->i", d, d) + em.radius_m**2)
            same = rooms == em.room
            near = np.zeros(len(pts))
            far = 0.0
            decay = None  # exp(-r / L): the same for every step of this source
            for step in em.steps:
                tau = None if step.start_s is None else t_s - step.start_s
                if tau is not None and tau <= 0:
                    continue
                if decay is None:
                    decay = decay_term(r, transport)
                near += near_field(step.rate, r, tau, transport, decay)
                far += far_field(step.rate, float(self._volumes[em.room]), tau, transport)
            total += np.where(same, near + far, 0.0)
            if far and self._neighbours[em.room]:
                total += np.where(self._neighbour_lut[em.room][rooms], NEIGHBOUR_COUPLING * far, 0.0)
        return total

    def _humidity(
        self, pts: NDArray[np.float64], rooms: NDArray[np.int64], t_s: float
    ) -> NDArray[np.float64]:
        a = self.scenario.ambient
        temp = self.sample(Quantity.TEMPERATURE, pts, t_s)
        rh_ambient = self._ambient(Quantity.HUMIDITY, pts, t_s)
        vapour = rh_ambient / 100.0 * saturation_vapour_g_m3(a.temperature_c)
        vapour = vapour + self._transported(Quantity.HUMIDITY, pts, rooms, t_s)
        return np.clip(100.0 * vapour / saturation_vapour_g_m3(temp), 0.0, 100.0)

    # -- light and sun -------------------------------------------------------------------------------------------
    def sun(self, t_s: float) -> tuple[NDArray[np.float64], float]:
        """Unit vector towards the sun (x east, y north, z up) and its elevation (deg) at ``t_s``."""
        hour = (self.scenario.start_hour + t_s / 3600.0) % 24
        day = (hour - 6.0) / 12.0
        elevation = SUN_MAX_ELEVATION_DEG * math.sin(math.pi * day) if 0 < day < 1 else -1.0
        azimuth = math.radians(90.0 + 180.0 * day)  # from north, clockwise: east 90, south 180, west 270
        el = math.radians(max(elevation, 0.0))
        direction = np.array(
            [math.sin(azimuth) * math.cos(el), math.cos(azimuth) * math.cos(el), math.sin(el)]
        )
        return direction, elevation

    def _sunlit_lux(self, g: _PointGeometry, t_s: float) -> NDArray[np.float64]:
        """Direct sun (lux) at the points ``g``: a beam through every window aperture the sun shines in by."""
        direction, elevation = self.sun(t_s)
        pts = g.pts
        out = np.zeros(len(pts))
        if elevation <= 0 or self.scenario.ambient.sun_lux <= 0:
            return out
        beam = self.scenario.ambient.sun_lux * GLAZING_TRANSMISSION * math.sin(math.radians(elevation))
        w = self._win
        if w is None:
            return out
        # All windows at once (N points x W windows); the same arithmetic per window as one at a time.
        toward = w.inward @ direction  # (W,)
        facing = -toward > 0  # the sun is outside this window
        if not facing.any():
            return out
        s = g.sun_offset() / np.where(facing, toward, 1.0)
        hit = pts[:, None, :] + s[:, :, None] * direction
        u = np.einsum("nwk,wk->nw", hit - w.origin[None, :, :], w.along)
        lit = (
            facing[None, :]
            & g.sun_rooms()
            & (s > 0)
            & (u >= 0)
            & (u <= w.width[None, :])
            & (hit[:, :, 2] >= w.sill[None, :])
            & (hit[:, :, 2] <= w.head[None, :])
        )
        if w.shading is not None:  # drawn blinds pass a fraction of the beam
            return out + (lit * w.shading[None, :]).sum(axis=1) * beam
        return out + lit.sum(axis=1) * beam

    def _sun_warming(
        self, pts: NDArray[np.float64], rooms: NDArray[np.int64], t_s: float
    ) -> NDArray[np.float64]:
        g = _PointGeometry(self, pts, rooms)
        return SUN_WARMING_K_PER_KLUX * self._sunlit_lux(g, t_s) / 1000.0

    def _geometry(self, pts: NDArray[np.float64]) -> _PointGeometry:
        """The time-independent light geometry of ``pts``: kept for point sets of at least
        :data:`GEOMETRY_CACHE_MIN_POINTS` (a camera's light-sampling grid, asked again at every relight), made afresh
        (and computed only as far as needed) for small ones such as a drone's sensor module."""
        if len(pts) < GEOMETRY_CACHE_MIN_POINTS:
            return _PointGeometry(self, pts)
        key = pts.tobytes()
        with self._geometry_lock:
            g = self._geometries.get(key)
            if g is not None:
                self._geometries.move_to_end(key)
                return g
        g = _PointGeometry(self, pts.copy())
        with self._geometry_lock:
            self._geometries[key] = g
            while len(self._geometries) > GEOMETRY_CACHE_SIZE:
                self._geometries.popitem(last=False)
        return g

    def _light(self, g: _PointGeometry, t_s: float) -> NDArray[np.float64]:
        """Illuminance (lux) at the points ``g`` at ``t_s``: ambient, lamps that are on, window daylight, sun."""
        total = self._ambient(Quantity.LIGHT, g.pts, t_s, g.spatial())
        for i, lamp in enumerate(self._lamps):
            if not _on(lamp.intervals, t_s):
                continue
            total += g.lamp(i)
        _, elevation = self.sun(t_s)
        outside = self.scenario.ambient.daylight_lux * max(
            math.sin(math.radians(max(elevation, 0.0)) * 2.0), 0.1
        )
        luminance = GLAZING_TRANSMISSION * 0.5 * outside / math.pi  # vertical glazing sees half the sky
        for i, w in enumerate(self._windows):
            cos_w, cos_p, dist2, in_room = g.window(i)
            e = (luminance * w.cell_area_m2 * cos_w * cos_p / dist2).sum(axis=1)
            if w.shading != 1.0:  # a drawn blind (open windows keep the very same arithmetic)
                e = e * w.shading
            total += np.where(in_room, e, 0.0)
        return total + self._sunlit_lux(g, t_s)


class _PointGeometry:
    """What the light at a fixed set of points (N, 3) m needs that does not depend on time: their rooms, the
    ambient spatial term, each lamp's contribution (lamps are on or off, never dimmed), each window's cosines and
    distances, and the sun-ray offsets to the window planes. Each part is computed on first use by exactly the
    expressions the light model always used, so a cached part gives bit-identical light."""

    def __init__(self, model: FieldModel, pts: NDArray[np.float64], rooms: NDArray[np.int64] | None = None):
        self.model = model
        self.pts = pts
        self._rooms = rooms
        self._spatial: NDArray[np.float64] | None = None
        self._lamps: dict[int, NDArray[np.float64]] = {}
        self._windows: dict[int, tuple[NDArray[np.float64], ...]] = {}
        self._sun_offset: NDArray[np.float64] | None = None
        self._sun_rooms: NDArray[np.bool_] | None = None

    @property
    def rooms(self) -> NDArray[np.int64]:
        if self._rooms is None:
            self._rooms = self.model._rooms_of(self.pts)
        return self._rooms

    def spatial(self) -> NDArray[np.float64]:
        if self._spatial is None:
            self._spatial = self.model._spatial(Quantity.LIGHT, self.pts)
        return self._spatial

    def lamp(self, i: int) -> NDArray[np.float64]:
        """Illuminance (lux) of lamp ``i`` (when on) at the points: E = I cos(theta) / d^2 in its room."""
        term = self._lamps.get(i)
        if term is None:
            lamp = self.model._lamps[i]
            d = lamp.position_m - self.pts
            dist2 = np.einsum("ij,ij->i", d, d) + 0.01
            cos_t = np.clip(d[:, 2] / np.sqrt(dist2), 0.0, 1.0)
            term = self._lamps[i] = np.where(self.rooms == lamp.room, lamp.intensity_cd * cos_t / dist2, 0.0)
        return term

    def window(self, i: int) -> tuple[NDArray[np.float64], ...]:
        """Window ``i``'s (N, 12) cosines at the aperture cells and at the points, squared distances, and whether
        each point is in the window's room."""
        geo = self._windows.get(i)
        if geo is None:
            w = self.model._windows[i]
            d = w.grid_m[None, :, :] - self.pts[:, None, :]  # (N, 12, 3)
            dist2 = np.einsum("ijk,ijk->ij", d, d) + 0.01
            dist = np.sqrt(dist2)
            cos_w = np.clip(-(d @ w.inward) / dist, 0.0, 1.0)
            cos_p = np.clip(d[..., 2] / dist, 0.0, 1.0)
            geo = self._windows[i] = (cos_w, cos_p, dist2, self.rooms == w.room)
        return geo

    def sun_offset(self) -> NDArray[np.float64]:
        """(N, W) signed distance from each point to each window's plane along the inward normal."""
        if self._sun_offset is None:
            w = self.model._win
            assert w is not None, "sun terms are asked for only when the space has windows"
            self._sun_offset = np.einsum("nwk,wk->nw", w.origin[None, :, :] - self.pts[:, None, :], w.inward)
        return self._sun_offset

    def sun_rooms(self) -> NDArray[np.bool_]:
        """(N, W) whether each point is in each window's room."""
        if self._sun_rooms is None:
            w = self.model._win
            assert w is not None, "sun terms are asked for only when the space has windows"
            self._sun_rooms = self.rooms[:, None] == w.room[None, :]
        return self._sun_rooms


@dataclass(frozen=True)
class _LampArrays:
    """The lamps and the windows' aperture cells as arrays, for the compiled light of small point sets."""

    pos: NDArray[np.float64]  # (L, 3) m
    cd: NDArray[np.float64]  # luminous intensity (cd)
    room: NDArray[np.int64]
    grid: NDArray[np.float64]  # (W, 12, 3) aperture cell centres (m)
    inward: NDArray[np.float64]  # (W, 3)
    cell_area: NDArray[np.float64]  # (W,) m²
    shading: NDArray[np.float64]  # (W,) fraction past the blind
    win_room: NDArray[np.int64]

    @classmethod
    def of(cls, model: FieldModel) -> _LampArrays:
        lamps, wins = model._lamps, model._windows
        return cls(
            pos=np.array([lamp.position_m for lamp in lamps], dtype=np.float64).reshape(-1, 3),
            cd=np.array([lamp.intensity_cd for lamp in lamps], dtype=np.float64),
            room=np.array([lamp.room for lamp in lamps], dtype=np.int64),
            grid=np.array([w.grid_m for w in wins], dtype=np.float64).reshape(-1, 12, 3),
            inward=np.array([w.inward for w in wins], dtype=np.float64).reshape(-1, 3),
            cell_area=np.array([w.cell_area_m2 for w in wins], dtype=np.float64),
            shading=np.array([w.shading for w in wins], dtype=np.float64),
            win_room=np.array([w.room for w in wins], dtype=np.int64),
        )


@dataclass(frozen=True)
class _EmitterArrays:
    """One quantity's emitters (those in a room) and their emission steps as arrays, for the compiled path: ``first``
    (E + 1) indexes each emitter's steps; a step's ``start`` is NaN when it is steady (started long before t = 0)."""

    pos: NDArray[np.float64]  # (E, 3) m
    rad2: NDArray[np.float64]  # source radius squared (m²)
    room: NDArray[np.int64]
    volume: NDArray[np.float64]  # the emitter's room volume (m³)
    neighbours: NDArray[np.bool_]  # whether that room has neighbours through doors
    first: NDArray[np.int64]
    start: NDArray[np.float64]
    rate: NDArray[np.float64]
    timed: bool  # some step starts during the run (the error functions are needed)

    @classmethod
    def of(cls, model: FieldModel, quantity: Quantity) -> _EmitterArrays:
        ems = model._by_quantity[quantity]
        steps = [s for e in ems for s in e.steps]
        first = np.cumsum([0, *(len(e.steps) for e in ems)]).astype(np.int64)
        return cls(
            pos=np.array([e.position_m for e in ems], dtype=np.float64).reshape(-1, 3),
            rad2=np.array([e.radius_m**2 for e in ems], dtype=np.float64),
            room=np.array([e.room for e in ems], dtype=np.int64),
            volume=np.array([float(model._volumes[e.room]) for e in ems], dtype=np.float64),
            neighbours=np.array([bool(model._neighbours[e.room]) for e in ems], dtype=bool),
            first=first,
            start=np.array([np.nan if s.start_s is None else s.start_s for s in steps], dtype=np.float64),
            rate=np.array([s.rate for s in steps], dtype=np.float64),
            timed=any(s.start_s is not None for s in steps),
        )


@dataclass(frozen=True)
class _WindowArrays:
    """The windows' apertures stacked into arrays (W rows) so that sunlight is computed for all at once."""

    room: NDArray[np.int64]
    origin: NDArray[np.float64]  # (W, 3)
    along: NDArray[np.float64]  # (W, 3)
    inward: NDArray[np.float64]  # (W, 3)
    width: NDArray[np.float64]
    sill: NDArray[np.float64]
    head: NDArray[np.float64]
    #: (W,) fraction of the beam past each window's blind; None when every blind is open
    shading: NDArray[np.float64] | None = None

    @classmethod
    def of(cls, windows: list[_Window]) -> _WindowArrays | None:
        if not windows:
            return None
        return cls(
            room=np.array([w.room for w in windows], dtype=np.int64),
            origin=np.array([w.origin_m for w in windows]),
            along=np.array([w.along_m for w in windows]),
            inward=np.array([w.inward for w in windows]),
            width=np.array([w.width_m for w in windows]),
            sill=np.array([w.sill_m for w in windows]),
            head=np.array([w.head_m for w in windows]),
            shading=None
            if all(w.shading == 1.0 for w in windows)
            else np.array([w.shading for w in windows]),
        )


def _on(intervals: tuple[tuple[float | None, float | None], ...], t_s: float) -> bool:
    return any((a is None or t_s >= a) and (b is None or t_s < b) for a, b in intervals)


def _interval_steps(rate: float, start: float | None, stop: float | None, decay_s: float) -> list[_Step]:
    """Steps whose superposition is the emission over [start, stop)."""
    if decay_s <= 0:
        steps = [_Step(start, rate)]
    else:
        t0 = 0.0 if start is None else start
        dt = 3 * decay_s / _EVAPORATION_STEPS
        steps = []
        previous = 0.0
        for i in range(_EVAPORATION_STEPS):
            # mean rate over the step keeps the released mass right
            mean = rate * decay_s / dt * (math.exp(-i * dt / decay_s) - math.exp(-(i + 1) * dt / decay_s))
            steps.append(_Step(t0 + i * dt, mean - previous))
            previous = mean
        steps.append(_Step(t0 + _EVAPORATION_STEPS * dt, -previous))
        if stop is not None:
            steps = [s for s in steps if s.start_s is not None and s.start_s < stop]
            steps.append(_Step(stop, -sum(s.rate for s in steps)))
        return steps
    if stop is not None:
        steps.append(_Step(stop, -rate))
    return steps


def _touching(a: Room, b: Room, tol: float = 0.05) -> bool:
    ax0, ay0, ax1, ay1 = a.box
    bx0, by0, bx1, by1 = b.box
    share_x = min(ax1, bx1) - max(ax0, bx0) > 0.3
    share_y = min(ay1, by1) - max(ay0, by0) > 0.3
    vertical_wall = (abs(ax1 - bx0) < tol or abs(bx1 - ax0) < tol) and share_y
    horizontal_wall = (abs(ay1 - by0) < tol or abs(by1 - ay0) < tol) and share_x
    return vertical_wall or horizontal_wall


def _window(room_index: int, room: Room, w: Opening) -> _Window:
    x0, y0, x1, y1 = room.box
    if w.wall == "south":
        origin, along, inward = (w.from_m, y0), (1.0, 0.0), (0.0, 1.0)
    elif w.wall == "north":
        origin, along, inward = (w.from_m, y1), (1.0, 0.0), (0.0, -1.0)
    elif w.wall == "west":
        origin, along, inward = (x0, w.from_m), (0.0, 1.0), (1.0, 0.0)
    else:
        origin, along, inward = (x1, w.from_m), (0.0, 1.0), (-1.0, 0.0)
    o = np.array([origin[0], origin[1], w.sill_m])
    a = np.array([along[0], along[1], 0.0])
    width = w.to_m - w.from_m
    height = w.head_m - w.sill_m
    us = (np.arange(4) + 0.5) / 4 * width
    vs = (np.arange(3) + 0.5) / 3 * height
    grid = np.array([o + u * a + np.array([0, 0, v]) for u in us for v in vs])
    return _Window(
        room=room_index,
        origin_m=o,
        along_m=a,
        width_m=width,
        sill_m=w.sill_m,
        head_m=w.head_m,
        inward=np.array([inward[0], inward[1], 0.0]),
        grid_m=grid,
        cell_area_m2=width * height / 12,
        shading=w.shading,
    )

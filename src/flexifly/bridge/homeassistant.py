"""Home Assistant MQTT discovery: the config messages that make FlexiFly's entities appear in HA without YAML.

Conventions followed (https://www.home-assistant.io/integrations/mqtt/#mqtt-discovery): one retained JSON config per
entity on ``<prefix>/<component>/<node_id>/<object_id>/config``; every config carries the same ``device`` block (so
HA groups the entities under one FlexiFly device), a ``unique_id``, and the availability topic that the bridge sets
``online`` when it connects and that its last will sets ``offline``. An empty retained config removes an entity
(a watch's binary sensor once the watch is over). HA announces its own restarts with ``online`` on
``<prefix>/status``; the bridge then publishes the configs and the retained states again.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Any

import flexifly
from flexifly.world.quantities import Quantity, quantity_name

#: FlexiFly's units -> the unit HA expects for the device class (HA validates the pair)
HA_UNITS = {"°C": "°C", "% RH": "%", "lux": "lx", "µg/m³": "µg/m³", "ppm": "ppm"}
#: quantity -> HA sensor device class; alcohol vapour has none in HA (a plain ppm sensor)
DEVICE_CLASSES = {
    "temperature": "temperature",
    "humidity": "humidity",
    "light": "illuminance",
    "pm25": "pm25",
    "co2": "carbon_dioxide",
}
DRONE_STATES = ["docked", "flying", "landed"]
#: the one event type of the alert entity; what was seen is in the event's attributes (``what``, ``place``)
ALERT_EVENT_TYPE = "alert"


def slug(text: str) -> str:
    """A topic- and id-safe form of a room, quantity or node name (lower case, ``[a-z0-9_]``)."""
    s = re.sub(r"[^a-z0-9_]+", "_", text.lower()).strip("_")
    return s or "x"


@dataclass(frozen=True)
class Topics:
    """FlexiFly's topic tree under ``<base>/<node>`` (default ``flexifly/flexifly``); see docs/integrations.md."""

    base: str
    node: str

    @property
    def root(self) -> str:
        return f"{self.base}/{self.node}"

    @property
    def availability(self) -> str:
        return f"{self.root}/status"

    @property
    def drone(self) -> str:
        return f"{self.root}/drone/state"

    @property
    def mission(self) -> str:
        return f"{self.root}/mission"

    @property
    def alerts(self) -> str:
        return f"{self.root}/alerts"

    @property
    def last_alert(self) -> str:
        return f"{self.root}/alerts/last"

    @property
    def command(self) -> str:
        return f"{self.root}/command"

    @property
    def reply(self) -> str:
        return f"{self.root}/reply"

    def reading(self, room: str | None, quantity: str) -> str:
        return f"{self.root}/readings/{slug(room or 'unknown')}/{slug(quantity)}"

    def watch(self, mission_id: str) -> str:
        return f"{self.root}/watch/{slug(mission_id)}"


class Discovery:
    """Builds the discovery configs (topic, payload) for one FlexiFly node."""

    def __init__(self, topics: Topics, prefix: str = "homeassistant") -> None:
        self.topics = topics
        self.prefix = prefix
        self.node_id = slug(f"flexifly_{topics.node}")

    @property
    def status_topic(self) -> str:
        """Where HA says it (re)started (``online``)."""
        return f"{self.prefix}/status"

    def device(self) -> dict[str, Any]:
        return {
            "identifiers": [self.node_id],
            "name": f"FlexiFly {self.topics.node}",
            "manufacturer": "FlexiFly",
            "model": "reconfigurable sensing drone",
            "sw_version": flexifly.__version__,
        }

    def _config(self, component: str, object_id: str, body: dict[str, Any]) -> tuple[str, dict[str, Any]]:
        topic = f"{self.prefix}/{component}/{self.node_id}/{object_id}/config"
        payload = {
            "unique_id": f"{self.node_id}_{object_id}",
            "availability_topic": self.topics.availability,
            "payload_available": "online",
            "payload_not_available": "offline",
            "device": self.device(),
            **body,
        }
        return topic, payload

    def drone(self) -> list[tuple[str, dict[str, Any]]]:
        """Battery, module, drone state (with the pose as attributes) and the last mission's status."""
        t = self.topics
        return [
            self._config(
                "sensor",
                "battery",
                {
                    "name": "Drone battery",
                    "state_topic": t.drone,
                    "value_template": "{{ value_json.battery_pct }}",
                    "unit_of_measurement": "%",
                    "device_class": "battery",
                    "state_class": "measurement",
                },
            ),
            self._config(
                "sensor",
                "module",
                {
                    "name": "Drone module",
                    "state_topic": t.drone,
                    "value_template": "{{ value_json.module }}",
                    "icon": "mdi:puzzle",
                },
            ),
            self._config(
                "sensor",
                "drone_state",
                {
                    "name": "Drone state",
                    "state_topic": t.drone,
                    "value_template": "{{ value_json.state }}",
                    "device_class": "enum",
                    "options": DRONE_STATES,
                    "json_attributes_topic": t.drone,
                    "icon": "mdi:quadcopter",
                },
            ),
            self._config(
                "sensor",
                "mission",
                {
                    "name": "Mission",
                    "state_topic": t.mission,
                    "value_template": "{{ value_json.status }}",
                    "json_attributes_topic": t.mission,
                    "icon": "mdi:clipboard-text",
                },
            ),
        ]

    def alert_event(self) -> tuple[str, dict[str, Any]]:
        """An ``event`` entity that fires on every alert; its attributes say what, where and how much."""
        return self._config(
            "event",
            "alert",
            {
                "name": "Alert",
                "state_topic": self.topics.alerts,
                "event_types": [ALERT_EVENT_TYPE],
                "icon": "mdi:alert",
            },
        )

    def reading(self, quantity: str, room: str | None, unit: str) -> tuple[str, dict[str, Any]]:
        """The last reading of ``quantity`` in ``room`` (its place and time as attributes)."""
        name = quantity_name(Quantity(quantity)) if quantity in set(Quantity) else quantity
        body: dict[str, Any] = {
            "name": f"{name} {room or 'unknown room'}",
            "state_topic": self.topics.reading(room, quantity),
            "value_template": "{{ value_json.value }}",
            "json_attributes_topic": self.topics.reading(room, quantity),
            "unit_of_measurement": HA_UNITS.get(unit, unit),
            "state_class": "measurement",
        }
        if quantity in DEVICE_CLASSES:
            body["device_class"] = DEVICE_CLASSES[quantity]
        return self._config("sensor", f"{slug(quantity)}_{slug(room or 'unknown')}", body)

    def watch(self, mission_id: str, command: str) -> tuple[str, dict[str, Any]]:
        """A binary sensor, ON while the watch runs (its command and whether it alerted as attributes)."""
        return self._config(
            "binary_sensor",
            f"watch_{slug(mission_id)}",
            {
                "name": f"Watch: {command[:60]}",
                "state_topic": self.topics.watch(mission_id),
                "value_template": "{{ 'ON' if value_json.running else 'OFF' }}",
                "json_attributes_topic": self.topics.watch(mission_id),
                "payload_on": "ON",
                "payload_off": "OFF",
                "device_class": "running",
            },
        )

"""The carrier board over TCP: the Pi's board (real Adafruit drivers on a fake I2C bus) served, the host's
RemoteCarrier reading it at the wire; errors cross the network as HardwareError, an absent board is an error."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("adafruit_sht31d")

from flexifly.drone.carrier_net import CarrierServer, RemoteCarrier, from_address
from flexifly.drone.modules import ACTUATOR, CAMERA, TEMP_MOISTURE
from flexifly.errors import ConfigError, HardwareError
from flexifly.registry import Address
from flexifly.world.quantities import Quantity
from test_drone_carrier_pi import SHT31, Pin, board_with
from wire import free_port


def _serve(board):  # -> (server, client)
    server = CarrierServer(board, host="127.0.0.1", port=0)
    server.serve_in_thread()
    return server, RemoteCarrier("127.0.0.1", server.port, timeout_s=2.0)


def test_readings_and_series_cross_the_network_unchanged() -> None:
    board, _, clock = board_with(TEMP_MOISTURE.module_id, sht=SHT31(23.45, 41.2))
    server, remote = _serve(board)
    try:
        assert remote.module_identity() == TEMP_MOISTURE.module_id
        board.poll()
        clock.t = 0.6
        board.poll()
        assert remote.latest(Quantity.TEMPERATURE) == board.latest(Quantity.TEMPERATURE)
        assert remote.series(Quantity.HUMIDITY) == board.series(Quantity.HUMIDITY)
        assert remote.series(Quantity.TEMPERATURE, since_s=0.5).t_s == (0.6,)
        assert remote.response_time_s(Quantity.HUMIDITY) == 8.0
        assert remote.ready_at_s(Quantity.TEMPERATURE) == board.ready_at_s(Quantity.TEMPERATURE)
        # the settling rule checks on each part's reading interval, over the network too
        assert remote.sensor_period_s(Quantity.HUMIDITY) == board.sensor_period_s(Quantity.HUMIDITY) > 0
    finally:
        remote.close()
        server.shutdown()
        server.server_close()


def test_hatch_and_camera_over_the_network_and_errors_are_hardware_errors() -> None:
    pin = Pin()
    board, _, _ = board_with(ACTUATOR.module_id, hatch=pin)
    server, remote = _serve(board)
    try:
        with pytest.raises(HardwareError, match="empty"):
            remote.drop_payload()
        remote.load_payload("pills")  # the station records what it loaded, over the network
        assert board.payload == "pills" and remote.payload == "pills"
        report = remote.drop_payload()
        assert report.payload == "pills" and report.release.xyz() == (1.0, 2.0, 0.8)
        assert pin.history == [True, False] and remote.payload is None
    finally:
        remote.close()
        server.shutdown()
        server.server_close()
    frame = (np.arange(480 * 640 * 3) % 251).astype(np.uint8).reshape(480, 640, 3)
    board, _, _ = board_with(CAMERA.module_id, camera=lambda: frame)
    server, remote = _serve(board)
    try:
        shot = remote.capture()
        assert np.array_equal(shot.image, frame) and shot.view.yaw_deg == 30.0 and shot.view.hfov_deg == 53.5
    finally:
        remote.close()
        server.shutdown()
        server.server_close()


def test_absent_board_and_bad_addresses() -> None:
    port = free_port()  # a port nobody listens on
    with pytest.raises(HardwareError, match="unreachable"):
        RemoteCarrier("127.0.0.1", port, timeout_s=0.5).module_identity()
    remote = from_address(Address.parse("tcp://192.0.2.7:7071"))
    assert (remote.host, remote.port) == ("192.0.2.7", 7071)
    assert from_address(Address.parse("tcp://pi.local")).port == 7070
    with pytest.raises(ConfigError, match="port"):
        from_address(Address.parse("tcp://pi.local:seventy"))

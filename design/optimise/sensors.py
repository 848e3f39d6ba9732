"""Accelerometers declared by a design problem: ``[accelerometers.CONTROLLER]``.

A design study often compares one feedforward design with an ideal and with a real housing
accelerometer without editing the model file. The table has the fields of the model file's
``[controllers.NAME.accelerometer]`` (docs/accelerometer.md, :mod:`codegen.accelerometer`:
bandwidth, filter_order, delay, delay_pade_order, gain_error, bias, noise_rms, noise_band,
noise_seed, noise_components), read by the model reader's own declarations
(:func:`codegen.model.load.read_accelerometer`), and puts that sensor on the controller
before anything is built (after ``[split_controllers]``: naming a split controller puts the
sensor on each of its copies). The controller's feedforward is switched on (its gain in p,
0 unless the model file or a variable sets it)::

    [accelerometers.augmented_pid]
    bandwidth = "1 kHz"
    delay = "1 ms"
    gain_error = 0.1
    noise_rms = "0.05 m/s^2"
    noise_band = "1 kHz"
"""

from __future__ import annotations

import dataclasses
from types import MappingProxyType

from onboard.errors import InputError

from .split import copy_name


def read_accelerometers(reader, table: dict) -> dict:
    """``[accelerometers]`` -> {controller name: schema.Accelerometer} (one-line
    InputError naming ``accelerometers.NAME.FIELD``)."""
    from onboard.codegen.model.load import read_accelerometer
    out = {}
    for controller, fields in table.items():
        path = f"accelerometers.{controller}"
        if not isinstance(fields, dict):
            raise reader.error(path, fields, "a table of accelerometer fields (docs/accelerometer.md)")
        out[controller] = read_accelerometer(reader, fields, path)
    return out


def with_accelerometers(model, sensors: dict, split: dict, file=None):
    """The model with each declared sensor on its controller (or on every copy of a split
    controller) and that controller's feedforward switched on."""
    if not sensors:
        return model
    controllers = dict(model.controllers)
    for name, sensor in sensors.items():
        targets = [name] if name in controllers else \
            [copy_name(name, amb) for amb in split.get(name, ()) if copy_name(name, amb) in controllers]
        if not targets:
            raise InputError(file, f"accelerometers.{name}", name,
                             f"a controller of the model ({', '.join(sorted(controllers))})")
        for target in targets:
            controllers[target] = dataclasses.replace(
                controllers[target], accelerometer=sensor, base_acceleration_feedforward=True)
    return dataclasses.replace(model, controllers=MappingProxyType(controllers))

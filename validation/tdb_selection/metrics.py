"""Figures of one drop run of the TDB model-selection study, from its Dataset (SI units).

Per TDB (``DE``, ``NDE``):

- ``peak_load``: the largest normal load after the AMB shut-down (N), output
  ``contact_force_normal``; normalised in the report by the study file's
  ``normalising_load`` (the seed's Table 3.3 normalisation);
- ``rebound``: the height of the first vertical rebound over the clearance (Table 3.4), at the
  TDB plane. The seed does not define the reference level of the height; three readings are
  computed, each from the highest z between the end of the first contact (the load falls below
  CONTACT_THRESHOLD for at least FLIGHT_MIN) and the next contact (0 if the rotor never leaves
  the TDB):

  * ``rebound`` (the acceptance's): above the level z_contact where the rotor first touched
    the TDB, (z_max - z_contact) / c: the free flight of the rebound (h = e^2 h_drop for a
    coefficient of restitution e). The seed's z/c figures plot the rebounds and, separately,
    "the depth of penetration" (3.3.2) against the TDB surface, and the seed identifies a
    clearance as "the measured positions where the rotor enters in contact with the TDBs"
    (4.1.3): the contact level is the -1 line of its normalised plots;
  * ``rebound_above_rest``: above the final resting level z_rest (the mean z over the last
    0.1 s, the rotor on the TDB under its weight), (z_max - z_rest) / c: the reading of a
    probe signal whose bottom is the rotor's final position;
  * ``rebound_from_bottom``: (z_max - z_min) / c from the bottom of the first impact (the
    ribbon's crush and the penetration included), the peak-to-peak reading;
  * ``rebound_at_sensor``: the acceptance's reading on z at the displacement sensor of the
    same name (station ``sensor.NAME``; the seed: "Inductive sensors measured the rotor
    displacements at AMB DE and NDE and are not collocated with actuators", 3.3.1), the
    contact timed by the TDB's load, over the TDB's clearance; None without such a sensor;
- ``spin_up_time``: the time from the AMB shut-down until the race reaches 99 % of its
  rolling speed Omega R_r / R_ir (Table 3.5; None when it does not within the run);
- ``first_contact``: the time of the first contact (s); ``resting_load``: the mean normal load
  over the last 0.1 s (N).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

#: N: a TDB is in contact above this load (0.1 N is 1e-4 of the rig's resting loads)
CONTACT_THRESHOLD = 0.1
#: s: a rebound is a free flight at least this long (shorter gaps are contact chatter; a free
#: flight of 1 ms rises 1.2 um, 0.006 of the NDE clearance)
FLIGHT_MIN = 1e-3
#: share of the rolling speed counted as "full speed"
FULL_SPEED_SHARE = 0.99


class Rebound(NamedTuple):
    """The first rebound's height / c in the three readings (module docstring) and the time
    (s) of its peak; None where there is no contact (all) or no free flight (the last three)."""

    above_contact: float | None
    above_rest: float | None
    from_bottom: float | None
    time: float | None


def first_rebound(t, z, load, clearance, rest_level=None) -> Rebound:
    """The first rebound of z(t) (m) under the normal load(t) (N), :class:`Rebound`;
    ``rest_level`` (m): the final resting z (``above_rest`` is None without it). Without a
    contact all are None; when the rotor never leaves the TDB, ``above_contact`` is 0."""
    on = load > CONTACT_THRESHOLD
    if not on.any():
        return Rebound(None, None, None, None)
    i0 = int(np.argmax(on))
    contact_level = z[i0]
    step = float(t[1] - t[0]) if len(t) > 1 else 1.0
    width = max(1, int(round(FLIGHT_MIN / step)))
    free = np.convolve((~on[i0:]).astype(float), np.ones(width), "valid") >= width
    if not free.any():
        return Rebound(0.0, None, None, None)
    i1 = i0 + int(np.argmax(free))
    again = np.nonzero(on[i1:])[0]
    i2 = i1 + int(again[0]) if again.size else len(t)
    peak = i1 + int(np.argmax(z[i1:i2]))
    bottom = float(np.min(z[i0:i1]))
    rest = None if rest_level is None else float((z[peak] - rest_level) / clearance)
    return Rebound(float((z[peak] - contact_level) / clearance), rest,
                   float((z[peak] - bottom) / clearance), float(t[peak]))


def spin_up_time(t, race_speed, rotor_speed, rotor_radius, race_radius, start):
    """Time (s) from ``start`` until the race reaches FULL_SPEED_SHARE of Omega R_r / R_ir."""
    target = FULL_SPEED_SHARE * np.abs(rotor_speed) * rotor_radius / race_radius
    reached = (t >= start) & (np.abs(race_speed) >= target) & (target > 0.0)
    if not reached.any():
        return None
    return float(t[int(np.argmax(reached))] - start)


def drop_metrics(ds, tdbs: dict, shutdown_time: float) -> dict:
    """{TDB: figures} of one run; ``tdbs``: {name: TdbConfig} of the run's variant."""
    t = ds["time"].values
    after = t >= shutdown_time
    tail = t >= t[-1] - 0.1
    out = {}
    for name, cfg in tdbs.items():
        load = ds["contact_force_normal"].sel(tdb=name).values
        z = ds["displacement"].sel(axis="z", station=f"tdb.{name}").values
        c = cfg["clearance"]
        rebound = first_rebound(t[after], z[after], load[after], c,
                                rest_level=float(np.mean(z[tail])))
        sensor = f"sensor.{name}"
        at_sensor = None
        if sensor in ds["displacement"].coords["station"].values:
            zs = ds["displacement"].sel(axis="z", station=sensor).values
            at_sensor = first_rebound(t[after], zs[after], load[after], c).above_contact
        on = after & (load > CONTACT_THRESHOLD)
        k = int(np.argmax(np.where(after, load, -np.inf)))
        out[name] = {
            "peak_load": float(load[k]), "peak_time": float(t[k]),
            "rebound": rebound.above_contact, "rebound_above_rest": rebound.above_rest,
            "rebound_from_bottom": rebound.from_bottom, "rebound_time": rebound.time,
            "rebound_at_sensor": at_sensor,
            "first_contact": float(t[int(np.argmax(on))]) if on.any() else None,
            "resting_load": float(np.mean(load[tail])),
            "spin_up_time": spin_up_time(t, ds["tdb_speed"].sel(tdb=name).values,
                                         ds["speed"].values, cfg["rotor_radius"],
                                         cfg["inner_race_radius"], shutdown_time),
            "race_speed_final": float(abs(ds["tdb_speed"].sel(tdb=name).values[-1])),
        }
    return out

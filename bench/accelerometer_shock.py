"""One 3.1 G shock at 9500 rpm on the academic rig with K_ff = -0.031 A s^2/m: peak TDB normal
loads in the shock window [0.3, 0.45] s for several accelerometers (the measurement of
docs/accelerometer.md). Usage: python bench/accelerometer_shock.py [CASE ...] (models and
scenarios written to a temporary directory)."""
import sys
import tempfile
import time
from pathlib import Path

import onboard

ROOT = Path(__file__).resolve().parents[1]
OUT = Path(tempfile.mkdtemp(prefix="accelerometer_shock_"))
model_text = (ROOT / "examples/academic_rig/model.toml").read_text()
scenario = (ROOT / "examples/academic_rig/scenarios/shock_9500rpm.toml").read_text()
scenario = scenario.replace('duration = "11 s"', 'duration = "0.5 s"').replace(
    "count = 10", "count = 1").replace('start_time = "1 s"', 'start_time = "0.3 s"')
cases = {
    "no_feedforward": None,
    "ideal": "",
    "delay_1ms": 'bandwidth = "5 kHz"\nfilter_order = 1\ndelay = "1 ms"\n',
    "delay_2ms": 'bandwidth = "5 kHz"\nfilter_order = 1\ndelay = "2 ms"\n',
    "delay_5ms": 'bandwidth = "5 kHz"\nfilter_order = 1\ndelay = "5 ms"\n',
    "example": ('bandwidth = "500 Hz"\nfilter_order = 2\ndelay = "1 ms"\ngain_error = 0.1\n'
                'bias = "0.02 m/s^2"\nnoise_rms = "0.05 m/s^2"\nnoise_band = "1 kHz"\nnoise_seed = 7\n'),
}
which = sys.argv[1:] or list(cases)
for name in which:
    table = cases[name]
    text = model_text
    if table is not None:
        text = text.replace("[controllers.augmented_pid]",
                            "[controllers.augmented_pid]\nbase_acceleration_gain = \"-0.031 A*s^2/m\"", 1)
        if table:
            # the sub-table must come after the controller's own keys: append at the end
            text += "\n[controllers.augmented_pid.accelerometer]\n" + table
    d = OUT / name
    d.mkdir(exist_ok=True)
    (d / "model.toml").write_text(text)
    (d / "scenario.toml").write_text(scenario.replace('model = "../model.toml"', 'model = "model.toml"'))
    start = time.perf_counter()
    sim = onboard.prepare(str(d / "scenario.toml"))
    result = sim.run()
    ds = result.dataset
    t = ds["time"].values
    window = (t >= 0.3) & (t <= 0.45)
    force = ds["contact_force_normal"]
    peaks = {str(k): float(force.sel({force.dims[1]: k}).values[window].max()) for k in force[force.dims[1]].values}
    print(f"{name}: status {result.status}, peaks {peaks}, wall {time.perf_counter() - start:.1f} s, steps {result.n_steps}", flush=True)

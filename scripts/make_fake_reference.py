#!/usr/bin/python3
"""Write a small synthetic ridesense reference file (test fixture for plot_run.py).

The layout is that of a real `mbsim generate` output (SPEC.md section 5, docs/scripts.md):
root attributes, /truth at 1 kHz, /sensors at 250 Hz, /config YAML text, /solver attributes.
The signals are seeded sinusoids plus a half-sine bump at the front axle and, a wheelbase
later, the rear: they look like a ride but mean nothing physically.

    make_fake_reference.py out.h5 [--duration 5] [--seed 7] [--scenario-id ID]
                                  [--status complete|writing|none]

--status none leaves the status attribute out (a file whose writer died); it and any other
status than "complete" exist to test the readers' checks. A usage error is one line
`make_fake_reference: <message> (see --help)`, exit 2; a failed write exits 1. Run with Debian's
/usr/bin/python3.
"""

import math
import os
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent / "lib"))
import cli  # noqa: E402  (scripts/lib/cli.py)

try:
    import h5py
    import numpy as np
except ImportError as missing:
    sys.exit(f"make_fake_reference: {missing}: run with Debian's /usr/bin/python3 "
             "(scripts/install_deps.sh installs python3-h5py, python3-numpy)")

TOOL = "make_fake_reference"
TRUTH_RATE_HZ = 1000.0
SENSOR_RATE_HZ = 250.0
CORNERS = ("FL", "FR", "RL", "RR")


def corner_columns(prefix):
    return [f"{prefix}_{corner}" for corner in CORNERS]


def write_table(group, name, data, columns, units):
    """One [N, k] float64 dataset with its columns/units (and unit, if all equal) attributes."""
    data = np.ascontiguousarray(data, dtype=np.float64)
    if data.ndim == 1:
        data = data[:, np.newaxis]
    if data.shape[1] != len(columns) or len(columns) != len(units):
        raise ValueError(f"{name}: shape {data.shape}, {len(columns)} columns, {len(units)} units")
    dataset = group.create_dataset(name, data=data)
    text = h5py.string_dtype("utf-8")
    dataset.attrs.create("columns", np.array(columns, dtype=object), dtype=text)
    dataset.attrs.create("units", np.array(units, dtype=object), dtype=text)
    if len(set(units)) == 1:
        dataset.attrs.create("unit", units[0], dtype=text)
    return dataset


def sinusoids(rng, time, count, amplitude):
    """count columns, each a sum of three random sinusoids of the given amplitude scale."""
    out = np.zeros((time.size, count))
    for column in range(count):
        for _ in range(3):
            freq = rng.uniform(0.5, 12.0)
            phase = rng.uniform(0.0, 2.0 * np.pi)
            out[:, column] += amplitude * rng.uniform(0.2, 1.0) * np.sin(2 * np.pi * freq * time + phase)
    return out


def half_sine(time, start, length_s, height):
    """z_r(t) = h sin(pi (t - t0) / T) on [t0, t0 + T], else 0 (SPEC.md section 4, in time)."""
    inside = (time >= start) & (time <= start + length_s)
    return np.where(inside, height * np.sin(np.pi * (time - start) / length_s), 0.0)


def derivative(values, time):
    return np.gradient(values, time, axis=0)


def write_truth(group, rng, duration):
    n = int(round(duration * TRUTH_RATE_HZ)) + 1
    time = np.arange(n) / TRUTH_RATE_HZ
    speed, wheelbase, bump_length, height = 7.5, 2.56, 1.25, 0.05
    t_front = 1.0
    t_rear = t_front + wheelbase / speed
    t_bump = bump_length / speed

    contact = np.zeros((n, 4))
    contact[:, 0] = contact[:, 1] = half_sine(time, t_front, t_bump, height)
    contact[:, 2] = contact[:, 3] = half_sine(time, t_rear, t_bump, height)
    contact[:, 1] *= 0.6  # make left and right differ a little
    contact[:, 3] *= 0.6
    contact += sinusoids(rng, time, 4, 0.002)

    static_wheel_height, static_strut, static_radius = 0.31, 0.52, 0.30
    wheel = static_wheel_height + 0.9 * contact + sinusoids(rng, time, 4, 0.003)
    z_cg = 0.55 + 0.3 * contact.mean(axis=1) + sinusoids(rng, time, 1, 0.004)[:, 0]
    roll = 0.5 * (contact[:, 0] - contact[:, 1]) + sinusoids(rng, time, 1, 0.002)[:, 0]
    pitch = 0.3 * (contact[:, 2] - contact[:, 0]) + sinusoids(rng, time, 1, 0.003)[:, 0]
    z = np.column_stack([z_cg, roll, pitch, wheel])
    z_dot = derivative(z, time)
    z_ddot = derivative(z_dot, time)

    ride_columns = ["z_CG", "phi", "theta"] + corner_columns("z")
    ride_units = ["m", "rad", "rad", "m", "m", "m", "m"]
    write_table(group, "time", time, ["time"], ["s"])
    write_table(group, "z", z, ride_columns, ride_units)
    write_table(group, "z_dot", z_dot, [c + "_dot" for c in ride_columns],
                [u + "/s" for u in ride_units])
    write_table(group, "z_ddot", z_ddot, [c + "_ddot" for c in ride_columns],
                [u + "/s^2" for u in ride_units])

    strut = static_strut - 0.7 * (wheel - static_wheel_height) + sinusoids(rng, time, 4, 0.001)
    write_table(group, "strut_length", strut, corner_columns("dl"), ["m"] * 4)
    write_table(group, "strut_rate", derivative(strut, time), corner_columns("dl_dot"), ["m/s"] * 4)
    write_table(group, "contact_height", contact, corner_columns("zr"), ["m"] * 4)
    write_table(group, "contact_rate", derivative(contact, time), corner_columns("zr_dot"), ["m/s"] * 4)
    radius = static_radius - 0.2 * (contact - (wheel - static_wheel_height)) + sinusoids(rng, time, 4, 0.0005)
    write_table(group, "loaded_radius", radius, corner_columns("rl"), ["m"] * 4)
    write_table(group, "tyre_force", 4000.0 + sinusoids(rng, time, 4, 300.0), corner_columns("Ft"), ["N"] * 4)
    write_table(group, "strut_force", 3500.0 + sinusoids(rng, time, 4, 250.0), corner_columns("Fs"), ["N"] * 4)

    x = speed * time
    planar = np.column_stack([x, np.zeros(n), np.zeros(n), np.full(n, speed), np.zeros(n), np.zeros(n)])
    planar[:, 1:3] += sinusoids(rng, time, 2, 1e-4)
    write_table(group, "planar", planar, ["x", "y", "psi", "x_dot", "y_dot", "psi_dot"],
                ["m", "m", "rad", "m/s", "m/s", "rad/s"])
    spin_rate = np.full((n, 4), speed / static_radius) + sinusoids(rng, time, 4, 0.2)
    spin_angle = np.cumsum(spin_rate, axis=0) / TRUTH_RATE_HZ
    write_table(group, "wheel_spin", np.hstack([spin_angle, spin_rate]),
                corner_columns("spin") + corner_columns("spin_dot"), ["rad"] * 4 + ["rad/s"] * 4)
    write_table(group, "constraint_residual", np.abs(sinusoids(rng, time, 1, 1e-10)),
                ["constraint_residual"], ["m"])
    write_table(group, "energy", 1.0e4 + sinusoids(rng, time, 1, 50.0), ["energy"], ["J"])
    return time, z_ddot, z_dot, strut


def write_sensors(group, rng, truth_time, z_ddot, z_dot, strut):
    stride = int(round(TRUTH_RATE_HZ / SENSOR_RATE_HZ))
    rows = slice(0, truth_time.size, stride)
    time = truth_time[rows]
    accel = np.column_stack([0.1 * z_ddot[rows, 2], -0.1 * z_ddot[rows, 1], 9.81 + z_ddot[rows, 0]])
    gyro = np.column_stack([z_dot[rows, 1], z_dot[rows, 2], np.zeros(time.size)])
    deflection = strut[rows]
    write_table(group, "time", time, ["time"], ["s"])
    for name, clean, sigma, columns, unit in (
            ("accelerometer", accel, 0.45, ["a_x", "a_y", "a_z"], "m/s^2"),
            ("gyroscope", gyro, 0.011, ["omega_x", "omega_y", "omega_z"], "rad/s"),
            ("deflection", deflection, 0.01, corner_columns("dl"), "m")):
        k = clean.shape[1]
        write_table(group, name + "_clean", clean, columns, [unit] * k)
        write_table(group, name, clean + rng.normal(0.0, sigma, clean.shape), columns, [unit] * k)


FAKE_YAML = {
    "vehicle_yaml": "# synthetic fixture from scripts/make_fake_reference.py\nvehicle: fake\n",
    "sensors_yaml": "sample_rate: 250\naccelerometer_noise: 0.45\ngyroscope_noise: 0.011\n"
                    "deflection_noise: 0.01\n",
    "scenarios_yaml": "scenarios:\n  - id: {id}\n",
}


def write_file(path, scenario_id, seed, duration, status):
    rng = np.random.default_rng(seed)
    text = h5py.string_dtype("utf-8")
    with h5py.File(path, "w") as f:
        f.attrs.create("format", "ridesense-reference", dtype=text)
        f.attrs.create("format_version", np.int64(1))
        f.attrs.create("scenario_id", scenario_id, dtype=text)
        f.attrs.create("seed", np.uint64(seed))
        f.attrs.create("tool_version", "make_fake_reference 0 (synthetic)", dtype=text)
        time, z_ddot, z_dot, strut = write_truth(f.create_group("truth"), rng, duration)
        write_sensors(f.create_group("sensors"), rng, time, z_ddot, z_dot, strut)
        config = f.create_group("config")
        for name, body in FAKE_YAML.items():
            config.create_dataset(name, data=body.replace("{id}", scenario_id), dtype=text)
        solver = f.create_group("solver")
        solver.attrs.create("integrator", "none (synthetic)", dtype=text)
        solver.attrs.create("steps", np.int64(time.size - 1))
        solver.attrs.create("rhs_evaluations", np.int64(0))
        solver.attrs.create("wall_time_s", np.float64(0.0))
        if status != "none":
            f.attrs.create("status", status, dtype=text)  # last, as the real writer does


def main():
    parser = cli.ArgumentParser(tool=TOOL, description=__doc__.split("\n\n")[0])
    parser.add_argument("output", help="file to write (.h5); written beside as .tmp, then renamed")
    parser.add_argument("--scenario-id", default="fake_bump_v7.5_h0.05_l1.25_both")
    parser.add_argument("--seed", type=int, default=7, help="numpy seed (default 7)")
    parser.add_argument("--duration", type=float, default=5.0, help="run length [s] (default 5)")
    parser.add_argument("--status", default="complete",
                        help='root "status" attribute; "none" leaves it out (default complete)')
    args = parser.parse_args()
    if not (math.isfinite(args.duration) and args.duration > 0.0):
        parser.error(f"--duration expects a finite number > 0, got {args.duration:g}")
    if args.seed < 0:
        parser.error(f"--seed expects an integer >= 0, got {args.seed}")

    tmp = args.output + ".tmp"
    try:
        write_file(tmp, args.scenario_id, args.seed, args.duration, args.status)
        os.replace(tmp, args.output)
    except OSError as error:
        return cli.fail(TOOL, args.output, error, cli.EXIT_WRITE_FAILED)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    return 0


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/python3
"""Plot EKF estimates of one run against its reference (the paper's Figs. 8-15 and 19-21).

    plot_estimates.py REFERENCE.h5 ESTIMATE.h5 [ESTIMATE.h5 ...] [--labels A,B]
                      [--corner FL|FR|RL|RR|obstacle|all] [--errors] [--relative]
                      [--time T0,T1] -o out.png

REFERENCE.h5: a complete file of `mbsim generate` (format "ridesense-reference", version 1):
/truth/time [N,1], /truth/z [N,7] (theta, phi by name), /truth/strut_length [N,4] (dl_<c>),
/truth/contact_height [N,4] (zr_<c>), /truth/loaded_radius [N,4] (rl_<c>).
ESTIMATE.h5: complete files of `ekf-run` (format "ridesense-estimate", version 2) for the SAME
scenario (root scenario_id equal to the reference's): /estimate/time [M,1] and /estimate/state
[M,30] with the state names of lib/reduced/ride_state.h (theta, phi, dl_<c>, zr_<c>, z_<c>).

Panels: pitch theta, roll phi, suspension deflection (strut length dl), contact-point height zr
and loaded radius r_l = z_<c> - zr_<c> of the chosen corner (--corner, default FL; "obstacle"
picks the front corner on the obstacle's side: FR for a *_right run, else FL; "all" draws
the three corner quantities for all four corners, one row each). The reference is black,
each estimate a colour; the legend of each panel gives that estimate's RMSE over the whole run
(sample by sample as `evaluate` computes it when the time grids agree, else with the estimate
interpolated onto the reference samples). --errors adds under every row a row of error panels
(estimate minus reference). --relative subtracts from every signal its mean before the obstacle
(the steady state; the paper's Figs. 13-15 and Tables 12-13). Dotted vertical lines: the times
the front and the rear axle reach the obstacle (from the reference's obstacle_time_s,
wheelbase_m and speed_mps, when present).

Labels default to "<estimator> (<what differs from the baseline>)" from the estimate's root
attributes imu_noise_scale, deflection_noise_scale and tuning_overrides, e.g. "imu (baseline)",
"imu+deflection (IMU noise x0.5)", "imu (zr_dummy_variance=0.01)".

On bad input it prints one line, `plot_estimates: <file>: <what is wrong>`, and exits 2 (missing
or unreadable file, wrong format or version, status not "complete", missing dataset or column,
a scenario_id that differs from the reference's, a unit that differs); a usage error is one line
`plot_estimates: <message> (see --help)`, exit 2; a failed write exits 1. The PNG is written as
<out>.tmp and renamed. Axis labels come from the datasets' `units` attributes. Run with Debian's
/usr/bin/python3 (python3-h5py, python3-matplotlib, python3-numpy).
"""

import argparse
import os
import re
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent / "lib"))
import cli  # noqa: E402  (scripts/lib/cli.py)

try:
    import h5py
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # after the backend is chosen
    from matplotlib.lines import Line2D
    import numpy as np
except ImportError as missing:
    sys.exit(f"plot_estimates: {missing}: run with Debian's /usr/bin/python3 "
             "(scripts/install_deps.sh installs python3-h5py, python3-matplotlib, python3-numpy)")

TOOL = "plot_estimates"
CORNERS = ("FL", "FR", "RL", "RR")
REFERENCE = {"format": "ridesense-reference", "version": 1, "group": "truth"}
ESTIMATE = {"format": "ridesense-estimate", "version": 2, "group": "estimate"}
STATE_WIDTH = 30
COLOURS = ("tab:red", "tab:blue", "tab:green", "tab:orange", "tab:purple", "tab:brown",
           "tab:pink", "tab:olive", "tab:cyan", "tab:gray")


class BadFile(Exception):
    """An input is not a complete, well-formed file of its kind; the message says why."""

    def __init__(self, path, message):
        super().__init__(message)
        self.path = path


def text(value):
    """An HDF5 string attribute (vlen str, fixed-length bytes, numpy scalar) as str."""
    if isinstance(value, np.ndarray) and value.shape == ():
        value = value[()]
    if isinstance(value, (bytes, np.bytes_)):
        return value.decode("utf-8")
    return str(value)


def text_list(value):
    return [text(v) for v in np.atleast_1d(value)]


def number(attrs, name, default=None):
    """A numeric scalar root attribute as float, or default if absent or not a number."""
    if name not in attrs:
        return default
    try:
        return float(np.asarray(attrs[name]).reshape(()))
    except (TypeError, ValueError):
        return default


def short_numbers(overrides):
    """'zr_dummy_variance=1.0000000000000001e-05' -> 'zr_dummy_variance=1e-05' (the writer
    prints 17 digits)."""
    return re.sub(r"(?<==)[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?",
                  lambda m: f"{float(m.group(0)):.6g}", overrides)


def root_checks(f, path, kind):
    """Format, version and status of the file; returns its scenario_id."""
    attrs = f.attrs
    if "format" not in attrs:
        raise BadFile(path, f'no root attribute "format": not a {kind["format"]} file')
    fmt = text(attrs["format"])
    if fmt != kind["format"]:
        raise BadFile(path, f'format is "{fmt}", expected "{kind["format"]}"')
    version = attrs.get("format_version")
    if version is None:
        raise BadFile(path, 'no root attribute "format_version"')
    if np.ndim(version) != 0 or int(version) != kind["version"]:
        raise BadFile(path, f"format_version is {version}, "
                            f'this script reads version {kind["version"]}')
    if "status" not in attrs:
        raise BadFile(path,
                      'no root attribute "status": the writer did not finish (incomplete file)')
    status = text(attrs["status"])
    if status != "complete":
        raise BadFile(path, f'status is "{status}", expected "complete"')
    if "scenario_id" not in attrs:
        raise BadFile(path, 'no root attribute "scenario_id"')
    return text(attrs["scenario_id"])


class Table:
    """One [N, k] float dataset with its column names and per-column units."""

    def __init__(self, f, path, name, width, rows=None, finite=True):
        self.file = path
        self.name = name
        if name not in f or not isinstance(f[name], h5py.Dataset):
            raise BadFile(path, f"no dataset /{name}")
        dataset = f[name]
        if dataset.ndim != 2 or dataset.shape[1] != width:
            raise BadFile(path, f"/{name} has shape {dataset.shape}, expected [N, {width}]")
        if rows is not None and dataset.shape[0] != rows:
            raise BadFile(path, f"/{name} has {dataset.shape[0]} rows, its time has {rows}")
        if not np.issubdtype(dataset.dtype, np.floating):
            raise BadFile(path, f"/{name} has type {dataset.dtype}, expected float64")
        for attribute in ("columns", "units"):
            if attribute not in dataset.attrs:
                raise BadFile(path, f'/{name} has no "{attribute}" attribute')
        self.columns = text_list(dataset.attrs["columns"])
        self.units = text_list(dataset.attrs["units"])
        for attribute, values in (("columns", self.columns), ("units", self.units)):
            if len(values) != width:
                raise BadFile(path, f"/{name} attribute {attribute} has {len(values)} entries, "
                                    f"expected {width}")
        self.data = dataset[...]
        self.nonfinite = int(np.count_nonzero(~np.isfinite(self.data)))
        if finite and self.nonfinite:
            row = int(np.argwhere(~np.isfinite(self.data))[0][0])
            raise BadFile(path, f"/{name} has a non-finite value in row {row}")

    def column(self, name):
        if name not in self.columns:
            raise BadFile(self.file, f'/{self.name} has no column "{name}" '
                                     f'(columns: {", ".join(self.columns)})')
        return self.columns.index(name)

    def signal(self, name):
        """(values, unit) of the named column."""
        i = self.column(name)
        return self.data[:, i], self.units[i]


def read_time(f, path, group):
    time = Table(f, path, f"{group}/time", 1)
    rows = time.data.shape[0]
    if rows < 2:
        raise BadFile(path, f"/{group}/time has {rows} rows, need at least 2 to plot")
    if np.any(np.diff(time.data[:, 0]) <= 0):
        raise BadFile(path, f"/{group}/time is not strictly increasing")
    return time


def read_reference(path):
    """{id, attrs, time, tables}; raises BadFile or OSError."""
    with h5py.File(path, "r") as f:
        scenario_id = root_checks(f, path, REFERENCE)
        time = read_time(f, path, "truth")
        rows = time.data.shape[0]
        tables = {
            "z": Table(f, path, "truth/z", 7, rows),
            "strut_length": Table(f, path, "truth/strut_length", 4, rows),
            "contact_height": Table(f, path, "truth/contact_height", 4, rows),
            "loaded_radius": Table(f, path, "truth/loaded_radius", 4, rows),
        }
        attrs = {"side": text(f.attrs["side"]) if "side" in f.attrs else None,
                 "obstacle_time": number(f.attrs, "obstacle_time_s"),
                 "wheelbase": number(f.attrs, "wheelbase_m"),
                 "speed": number(f.attrs, "speed_mps")}
    return {"path": path, "id": scenario_id, "attrs": attrs, "time": time, "tables": tables}


def read_estimate(path):
    """{id, estimator, label, time, state}; raises BadFile or OSError."""
    with h5py.File(path, "r") as f:
        scenario_id = root_checks(f, path, ESTIMATE)
        time = read_time(f, path, "estimate")
        state = Table(f, path, "estimate/state", STATE_WIDTH, time.data.shape[0], finite=False)
        attrs = f.attrs
        estimator = text(attrs["estimator"]) if "estimator" in attrs else "estimate"
        imu = number(attrs, "imu_noise_scale", 1.0)
        deflection = number(attrs, "deflection_noise_scale", 1.0)
        overrides = text(attrs["tuning_overrides"]) if "tuning_overrides" in attrs else ""
    differs = []
    if imu != 1.0:
        differs.append(f"IMU noise x{imu:g}")
    if deflection != 1.0:
        differs.append(f"deflection noise x{deflection:g}")
    if overrides.strip():
        differs.append(short_numbers(overrides.strip()))
    label = f"{estimator} ({', '.join(differs) if differs else 'baseline'})"
    return {"path": path, "id": scenario_id, "estimator": estimator, "label": label,
            "time": time, "state": state}


def obstacle_corner(reference):
    """The front corner on the obstacle's side: FR for a right-side run, else FL."""
    side = reference["attrs"]["side"]
    if side is None:  # fixtures without the attribute: the id ends in _left/_right/_both
        side = reference["id"].rsplit("_", 1)[-1]
    return "FR" if side == "right" else "FL"


class Panel:
    """One quantity: reference signal, one estimate signal per file, unit, titles."""

    def __init__(self, key, title, symbol, corner=None):
        self.key, self.title, self.symbol, self.corner = key, title, symbol, corner
        self.reference = None
        self.unit = None
        self.estimates = []  # one array per estimate file, on that file's time


def reference_signal(reference, key, corner):
    tables = reference["tables"]
    if key in ("theta", "phi"):
        return tables["z"].signal(key)
    table, prefix = {"dl": ("strut_length", "dl"), "zr": ("contact_height", "zr"),
                     "rl": ("loaded_radius", "rl")}[key]
    return tables[table].signal(f"{prefix}_{corner}")


def estimate_signal(estimate, key, corner):
    state = estimate["state"]
    if key in ("theta", "phi"):
        return state.signal(key)
    if key == "rl":  # loaded radius = wheel centre height - contact-point height
        z, z_unit = state.signal(f"z_{corner}")
        zr, zr_unit = state.signal(f"zr_{corner}")
        if z_unit != zr_unit:
            raise BadFile(estimate["path"], f'/estimate/state: z_{corner} is in "{z_unit}", '
                                            f'zr_{corner} in "{zr_unit}"')
        return z - zr, z_unit
    return state.signal(f"{key}_{corner}")


def layout(corner):
    """Rows of panels for --corner (one row of five, or a chassis row and three corner rows)."""
    def corner_panels(c):
        return [Panel("dl", f"suspension deflection {c}", rf"$\delta l_{{{c}}}$", c),
                Panel("zr", f"contact-point height {c}", rf"$z_{{r,{c}}}$", c),
                Panel("rl", f"loaded radius {c}", rf"$r_{{l,{c}}}$", c)]
    chassis = [Panel("theta", "pitch", r"$\theta$"), Panel("phi", "roll", r"$\varphi$")]
    if corner != "all":
        return [chassis + corner_panels(corner)]
    rows = [chassis]
    for i in range(3):
        rows.append([corner_panels(c)[i] for c in CORNERS])
    return rows


def steady_state(time, values, obstacle_time):
    """Mean over the samples in [time[0], obstacle_time), as evaluate's relative RMSE."""
    window = time < obstacle_time
    if not np.any(window):
        return None
    return float(np.nanmean(values[window]))


def fill_panels(rows, reference, estimates, relative):
    t_ref = reference["time"].data[:, 0]
    obstacle_time = reference["attrs"]["obstacle_time"]
    for panel in (p for row in rows for p in row):
        values, unit = reference_signal(reference, panel.key, panel.corner)
        if relative:
            offset = steady_state(t_ref, values, obstacle_time)
            if offset is None:
                raise BadFile(reference["path"], f"no sample before the obstacle "
                                                 f"(obstacle_time_s {obstacle_time} s)")
            values = values - offset
        panel.reference, panel.unit = values, unit
        for estimate in estimates:
            est, est_unit = estimate_signal(estimate, panel.key, panel.corner)
            if est_unit != unit:
                raise BadFile(estimate["path"], f'{panel.title} is in "{est_unit}", '
                                                f'the reference\'s is "{unit}"')
            if relative:
                t_est = estimate["time"].data[:, 0]
                offset = steady_state(t_est, est, obstacle_time)
                if offset is None:
                    raise BadFile(estimate["path"], f"no sample before the obstacle "
                                                    f"(obstacle_time_s {obstacle_time} s)")
                est = est - offset
            panel.estimates.append(est)


def error_on_reference_grid(t_ref, y_ref, t_est, y_est):
    """(time, estimate - reference): sample by sample when the grids agree, else the estimate
    interpolated onto the reference samples inside its span; None if the spans do not overlap."""
    if t_est.shape == t_ref.shape and np.allclose(t_est, t_ref, rtol=0.0, atol=1e-9):
        return t_ref, y_est - y_ref
    inside = (t_ref >= t_est[0]) & (t_ref <= t_est[-1])
    if not np.any(inside):
        return None
    return t_ref[inside], np.interp(t_ref[inside], t_est, y_est) - y_ref[inside]


def rmse(error):
    finite = error[np.isfinite(error)]
    return float(np.sqrt(np.mean(finite ** 2))) if finite.size else float("nan")


def axle_times(reference, corner):
    """Times the obstacle reaches the axle(s) relevant to a panel (empty if unknown)."""
    attrs = reference["attrs"]
    t0 = attrs["obstacle_time"]
    if t0 is None:
        return []
    rear = None
    if attrs["wheelbase"] and attrs["speed"] and attrs["speed"] > 0:
        rear = t0 + attrs["wheelbase"] / attrs["speed"]
    if corner is None:
        return [t for t in (t0, rear) if t is not None]
    if corner.startswith("F"):
        return [t0]
    return [rear] if rear is not None else []


def plot(reference, estimates, labels, corner, show_errors, relative, span, output):
    rows = layout(corner)
    fill_panels(rows, reference, estimates, relative)
    t_ref = reference["time"].data[:, 0]
    time_unit = reference["time"].units[0]
    for estimate in estimates:
        unit = estimate["time"].units[0]
        if unit != time_unit:
            raise BadFile(estimate["path"], f'/estimate/time is in "{unit}", '
                                            f'the reference\'s is "{time_unit}"')
    colours = [COLOURS[i % len(COLOURS)] for i in range(len(estimates))]
    ncols = max(len(row) for row in rows)
    row_height = 4.6 if show_errors else 3.0
    fig = plt.figure(figsize=(4.2 * ncols, 0.7 + row_height * len(rows)), layout="constrained")
    legend_fig, *row_figs = fig.subfigures(len(rows) + 1, 1,
                                           height_ratios=[0.7] + [row_height] * len(rows))
    t_lo = min([t_ref[0]] + [e["time"].data[0, 0] for e in estimates])
    t_hi = max([t_ref[-1]] + [e["time"].data[-1, 0] for e in estimates])
    if span is not None:
        t_lo, t_hi = span
    interpolated = False
    for row, row_fig in zip(rows, row_figs):
        grid = row_fig.add_gridspec(2 if show_errors else 1, ncols,
                                    height_ratios=[2.2, 1.0] if show_errors else [1.0])
        # Time axes shared inside a row only: an axis shared across subfigures makes every
        # set_xlim redraw the whole figure (matplotlib 3.6), minutes for --corner all.
        first_axis = None
        for n, panel in enumerate(row):
            ax = row_fig.add_subplot(grid[0, n], sharex=first_axis)
            first_axis = first_axis or ax
            err_ax = row_fig.add_subplot(grid[1, n], sharex=first_axis) if show_errors else None
            ax.plot(t_ref, panel.reference, "-", color="black", linewidth=1.3, zorder=3)
            handles = []
            for estimate, values, colour in zip(estimates, panel.estimates, colours):
                t_est = estimate["time"].data[:, 0]
                ax.plot(t_est, values, "-", color=colour, linewidth=0.9, alpha=0.85, zorder=2)
                error = error_on_reference_grid(t_ref, panel.reference, t_est, values)
                if error is None:
                    handles.append(Line2D([], [], color=colour, label="no common time span"))
                    continue
                if error[0] is not t_ref:
                    interpolated = True
                handles.append(Line2D([], [], color=colour, linewidth=1.5,
                                      label=f"RMSE {rmse(error[1]):.2g}"))
                if err_ax is not None:
                    err_ax.plot(error[0], error[1], "-", color=colour, linewidth=0.8)
            heading = panel.title + (" (relative to steady state)" if relative else "")
            ax.set_title(heading, fontsize="small")
            ax.set_ylabel(f"{panel.symbol} [{panel.unit}]")
            ax.legend(handles=handles, loc="best", fontsize="x-small", framealpha=0.8,
                      handlelength=1.2)
            axes = [ax] + ([err_ax] if err_ax is not None else [])
            for a in axes:
                a.grid(True, linewidth=0.4, alpha=0.6)
                a.ticklabel_format(axis="y", style="sci", scilimits=(-3, 4), useMathText=True)
                for t in axle_times(reference, panel.corner):
                    a.axvline(t, color="0.5", linestyle=":", linewidth=0.9, zorder=1)
            if err_ax is not None:
                err_ax.axhline(0.0, color="black", linewidth=0.6)
                err_ax.set_ylabel(f"error [{panel.unit}]")
                plt.setp(ax.get_xticklabels(), visible=False)
            axes[-1].set_xlabel(f"time [{time_unit}]")
        first_axis.set_xlim(t_lo, t_hi)

    handles = [Line2D([], [], color="black", linewidth=1.3, label="reference (14 dof)")]
    handles += [Line2D([], [], color=c, linewidth=1.5, label=l) for c, l in zip(colours, labels)]
    legend_fig.legend(handles=handles, loc="center", ncol=min(len(handles), 4), fontsize="small",
                      frameon=False)
    which = "all corners" if corner == "all" else f"corner {corner}"
    note = "; RMSE over the whole run"
    if interpolated:
        note += ", estimates interpolated onto the reference samples"
    if relative:
        note += "; signals minus their mean before the obstacle"
    legend_fig.suptitle(f"EKF estimates vs reference (cf. paper Figs. 8-15, 19-21): "
                        f"{reference['id']}, {which}{note}", fontsize="medium")

    tmp = output.with_name(output.name + ".tmp")
    try:
        fig.savefig(tmp, format="png", dpi=100)
        os.replace(tmp, output)
    finally:
        plt.close(fig)
        if tmp.exists():
            tmp.unlink()


def parse_span(value):
    try:
        lo, hi = (float(v) for v in value.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected T0,T1 in seconds, got '{value}'") from None
    if not (np.isfinite(lo) and np.isfinite(hi) and lo < hi):
        raise argparse.ArgumentTypeError(f"expected T0 < T1, got '{value}'")
    return lo, hi


def main():
    parser = cli.ArgumentParser(
        tool=TOOL,
        description="Plot EKF estimate files of one run against its reference: pitch, roll, "
                    "suspension deflection, contact-point height and loaded radius "
                    "(the paper's Figs. 8-15 and 19-21).",
        epilog="Example: plot_estimates.py data/reference/bump_v10.0_h0.10_l1.00_left.h5 "
               "results/baseline/imu/bump_v10.0_h0.10_l1.00_left.h5 "
               "results/baseline/imu+deflection/bump_v10.0_h0.10_l1.00_left.h5 --errors "
               "-o fig.png. Bad input: one line on stderr naming the file, exit 2 (a failed write: "
               "exit 1).")
    parser.add_argument("reference", help="reference file (HDF5) written by mbsim generate")
    parser.add_argument("estimates", nargs="+", metavar="estimate",
                        help="estimate file(s) (HDF5) written by ekf-run for the same scenario")
    parser.add_argument("-o", "--output", required=True, help="PNG to write")
    parser.add_argument("--labels", help="comma-separated legend labels, one per estimate "
                        '(default "<estimator> (<noise scales / tuning overrides>)")')
    parser.add_argument("--corner", default="FL", choices=CORNERS + ("obstacle", "all"),
                        help="corner of the deflection, contact-height and loaded-radius panels "
                             "(default FL; obstacle: the front corner on the obstacle's side; "
                             "all: the four corners)")
    parser.add_argument("--errors", action="store_true",
                        help="add a row of error panels (estimate minus reference)")
    parser.add_argument("--relative", action="store_true",
                        help="subtract each signal's mean before the obstacle (steady state), as "
                             "for the perturbed models (paper Figs. 13-15, Tables 12-13)")
    parser.add_argument("--time", type=parse_span, metavar="T0,T1",
                        help="time span to show [s] (default: the whole run)")
    args = parser.parse_args()

    reference_path = Path(args.reference)
    estimate_paths = [Path(p) for p in args.estimates]
    output = Path(args.output)
    labels = None
    if args.labels is not None:
        labels = [label.strip() for label in args.labels.split(",")]
        if len(labels) != len(estimate_paths):
            parser.error(f"--labels has {len(labels)} labels for {len(estimate_paths)} "
                         "estimate files")
    for source in [reference_path] + estimate_paths:
        if output.resolve() == source.resolve():
            parser.error(f"-o/--output: '{output}' would overwrite the input {source}")

    def fail(path, message):
        return cli.fail(TOOL, path, message)

    runs = []
    for path, reader in [(reference_path, read_reference)] + \
                        [(p, read_estimate) for p in estimate_paths]:
        if not path.exists():
            return fail(path, "no such file")
        try:
            runs.append(reader(path))
        except BadFile as error:
            return fail(error.path, error)
        except OSError as error:  # unreadable, not HDF5
            return fail(path, f"cannot read as HDF5: {error}")
        except (KeyError, TypeError, ValueError) as error:  # e.g. an attribute of an odd type
            return fail(path, f"malformed file: {error}")
    reference, estimates = runs[0], runs[1:]
    for estimate in estimates:
        if estimate["id"] != reference["id"]:
            return fail(estimate["path"], f'scenario_id is "{estimate["id"]}", the reference '
                                          f'{reference_path} is "{reference["id"]}"')
        if estimate["state"].nonfinite:
            print(f'{TOOL}: warning: {estimate["path"]}: /estimate/state has '
                  f'{estimate["state"].nonfinite} non-finite values (drawn as gaps, left out '
                  "of the RMSE)", file=sys.stderr)
    if args.relative and reference["attrs"]["obstacle_time"] is None:
        return fail(reference_path, '--relative needs the root attribute "obstacle_time_s"')
    if labels is None:
        labels = [e["label"] for e in estimates]
        for i, label in enumerate(labels):  # two files with the same label: say which is which
            if labels.count(label) > 1:
                labels[i] = f'{label} [{estimates[i]["path"].parent}]'
    corner = obstacle_corner(reference) if args.corner == "obstacle" else args.corner
    try:
        plot(reference, estimates, labels, corner, args.errors, args.relative, args.time, output)
    except BadFile as error:
        return fail(error.path, error)
    except OSError as error:
        return cli.fail(TOOL, output, f"cannot write: {error}", cli.EXIT_WRITE_FAILED)
    print(f"{TOOL}: wrote {output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

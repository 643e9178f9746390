#!/usr/bin/python3
"""Plot one ridesense reference run (the HDF5 file `mbsim generate` writes for a scenario).

    plot_run.py <reference.h5> [-o out.png]

Four rows against time: contact heights z_r, strut lengths dl, pitch and roll, loaded radii.
Axis labels come from the datasets' `units` attributes; the title is the scenario id.
The file must be a complete reference file (format "ridesense-reference", version 1,
status "complete"); otherwise this prints one line naming the file and what is wrong, exits 2
(1 if the PNG cannot be written; 2 with one line for a usage error).

Run with Debian's /usr/bin/python3 (python3-h5py, python3-matplotlib, python3-numpy).
"""

import os
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent / "lib"))
import cli  # noqa: E402  (scripts/lib/cli.py)

try:
    import h5py
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # after the backend is chosen
    import numpy as np
except ImportError as missing:
    sys.exit(f"plot_run: {missing}: run with Debian's /usr/bin/python3 "
             "(scripts/install_deps.sh installs python3-h5py, python3-matplotlib, python3-numpy)")

TOOL = "plot_run"
FORMAT = "ridesense-reference"
FORMAT_VERSION = 1


class BadFile(Exception):
    """The input is not a complete, well-formed reference file; the message says why."""


def text(value):
    """An HDF5 string attribute (vlen str, fixed-length bytes, numpy scalar) as str."""
    if isinstance(value, np.ndarray) and value.shape == ():
        value = value[()]
    if isinstance(value, (bytes, np.bytes_)):
        return value.decode("utf-8")
    return str(value)


def text_list(value):
    return [text(v) for v in np.atleast_1d(value)]


def root_checks(f):
    attrs = f.attrs
    if "format" not in attrs:
        raise BadFile(f'no root attribute "format": not a {FORMAT} file')
    fmt = text(attrs["format"])
    if fmt != FORMAT:
        raise BadFile(f'format is "{fmt}", expected "{FORMAT}"')
    if "format_version" not in attrs:
        raise BadFile('no root attribute "format_version"')
    version = attrs["format_version"]
    if np.ndim(version) != 0 or int(version) != FORMAT_VERSION:
        raise BadFile(f"format_version is {version}, this script reads version {FORMAT_VERSION}")
    if "status" not in attrs:
        raise BadFile('no root attribute "status": the writer did not finish (incomplete file)')
    status = text(attrs["status"])
    if status != "complete":
        raise BadFile(f'status is "{status}", expected "complete"')
    if "scenario_id" not in attrs:
        raise BadFile('no root attribute "scenario_id"')
    return text(attrs["scenario_id"])


class Table:
    """One [N, k] dataset with its column names and per-column units."""

    def __init__(self, f, path, width, rows=None):
        if path not in f or not isinstance(f[path], h5py.Dataset):
            raise BadFile(f"no dataset /{path}")
        dataset = f[path]
        if dataset.ndim != 2 or dataset.shape[1] != width:
            raise BadFile(f"/{path} has shape {dataset.shape}, expected [N, {width}]")
        if rows is not None and dataset.shape[0] != rows:
            raise BadFile(f"/{path} has {dataset.shape[0]} rows, /truth/time has {rows}")
        if not np.issubdtype(dataset.dtype, np.floating):
            raise BadFile(f"/{path} has type {dataset.dtype}, expected float64")
        for name in ("columns", "units"):
            if name not in dataset.attrs:
                raise BadFile(f'/{path} has no "{name}" attribute')
        self.columns = text_list(dataset.attrs["columns"])
        self.units = text_list(dataset.attrs["units"])
        for name, values in (("columns", self.columns), ("units", self.units)):
            if len(values) != width:
                raise BadFile(f"/{path} attribute {name} has {len(values)} entries, expected {width}")
        self.path = path
        self.data = dataset[...]

    def column(self, name):
        if name not in self.columns:
            raise BadFile(f'/{self.path} has no column "{name}" (columns: {", ".join(self.columns)})')
        return self.columns.index(name)


def read_reference(path):
    """Scenario id and the tables the figure needs; raises BadFile or OSError."""
    with h5py.File(path, "r") as f:
        scenario_id = root_checks(f)
        time = Table(f, "truth/time", 1)
        rows = time.data.shape[0]
        if rows < 2:
            raise BadFile(f"/truth/time has {rows} rows, need at least 2 to plot")
        tables = {
            "time": time,
            "contact_height": Table(f, "truth/contact_height", 4, rows),
            "strut_length": Table(f, "truth/strut_length", 4, rows),
            "z": Table(f, "truth/z", 7, rows),
            "loaded_radius": Table(f, "truth/loaded_radius", 4, rows),
        }
    z = tables["z"]
    pitch_roll = [z.column("theta"), z.column("phi")]
    return scenario_id, tables, pitch_roll


def draw_row(ax, time, table, indices, quantity, labels=None):
    """Plot the chosen columns; y label "<quantity> [unit]" from the columns' units."""
    units = [table.units[i] for i in indices]
    shared_unit = len(set(units)) == 1
    for n, i in enumerate(indices):
        label = labels[n] if labels else table.columns[i]
        if not shared_unit:
            label += f" [{units[n]}]"
        ax.plot(time, table.data[:, i], linewidth=0.9, label=label)
    unit_text = units[0] if shared_unit else ", ".join(dict.fromkeys(units))
    ax.set_ylabel(f"{quantity} [{unit_text}]")
    ax.grid(True, linewidth=0.4, alpha=0.6)
    ax.legend(loc="upper right", fontsize="small", ncol=len(indices), framealpha=0.8)


def plot(scenario_id, tables, pitch_roll, output):
    time = tables["time"].data[:, 0]
    z = tables["z"]
    fig, axes = plt.subplots(4, 1, sharex=True, figsize=(10, 11), layout="constrained")
    draw_row(axes[0], time, tables["contact_height"], range(4), "contact height $z_r$")
    draw_row(axes[1], time, tables["strut_length"], range(4), r"strut length $\delta l$")
    draw_row(axes[2], time, z, pitch_roll, r"pitch $\theta$, roll $\varphi$",
             labels=["theta (pitch)", "phi (roll)"])
    draw_row(axes[3], time, tables["loaded_radius"], range(4), "loaded radius $r_l$")
    axes[3].set_xlabel(f"time [{tables['time'].units[0]}]")
    axes[3].set_xlim(time[0], time[-1])
    fig.suptitle(scenario_id)

    # Write beside the target and rename, so a failed run never leaves half a PNG.
    tmp = output.with_name(output.name + ".tmp")
    try:
        fig.savefig(tmp, format="png", dpi=120)
        os.replace(tmp, output)
    finally:
        plt.close(fig)
        if tmp.exists():
            tmp.unlink()


def main():
    parser = cli.ArgumentParser(
        tool=TOOL,
        description="Plot a ridesense reference run: z_r, strut length, pitch/roll, loaded radius.")
    parser.add_argument("reference", help="reference file (HDF5) written by mbsim generate")
    parser.add_argument("-o", "--output", help="PNG to write (default: the reference with .png)")
    args = parser.parse_args()

    reference = Path(args.reference)
    output = Path(args.output) if args.output else reference.with_suffix(".png")
    if output.resolve() == reference.resolve():
        parser.error(f"-o/--output: '{output}' would overwrite the input {reference}")
    try:
        scenario_id, tables, pitch_roll = read_reference(reference)
    except BadFile as error:
        return cli.fail(TOOL, reference, error)
    except OSError as error:  # missing, unreadable, not HDF5
        return cli.fail(TOOL, reference, f"cannot read as HDF5: {error}")
    except (KeyError, TypeError, ValueError) as error:  # e.g. an attribute of an odd type
        return cli.fail(TOOL, reference, f"malformed reference file: {error}")
    try:
        plot(scenario_id, tables, pitch_roll, output)
    except OSError as error:
        return cli.fail(TOOL, output, f"cannot write: {error}", cli.EXIT_WRITE_FAILED)
    print(f"{TOOL}: wrote {output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/python3
"""Plot the reduced (7-dof) model in open loop against the 14-dof reference (paper Fig. 7).

    plot_openloop.py reference.h5 openloop.h5 [-o out.png]

reference.h5: a complete file of `mbsim generate` (format "ridesense-reference", version 1):
/truth/time [N,1], /truth/z [N,7] (z_CG, phi, theta, z_FL..z_RR), /truth/strut_length [N,4],
/truth/loaded_radius [N,4].
openloop.h5: a complete file of `fitmodel openloop` (format "ridesense-openloop", version 1) for
the same scenario, the same tables under /openloop/ (time, z, strut_length, loaded_radius).

Eleven panels against time: z_CG, roll phi, pitch theta; strut length dl of FL, FR, RL, RR;
loaded radius r_l of FL, FR, RL, RR. Reference solid, reduced model dashed. Each panel's title
gives the RMSE and max |error| of the reduced model, with the reduced signal linearly
interpolated onto the reference samples inside the time span both cover (for the paper's
Table 6 numbers use `fitmodel openloop`, which compares sample by sample). Axis labels come from
the datasets' `units` attributes; a column whose unit differs between the two files is an error.
Columns are found by name (theta, phi, z_CG; corners in file order, FL, FR, RL, RR).

On bad input it prints one line, `plot_openloop: <file>: <what is wrong>`, and exits 2; a usage
error is one line `plot_openloop: <message> (see --help)`, exit 2; a failed write exits 1. The
PNG is written as <out>.tmp and renamed. Run with Debian's /usr/bin/python3 (python3-h5py,
python3-matplotlib, python3-numpy).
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
    sys.exit(f"plot_openloop: {missing}: run with Debian's /usr/bin/python3 "
             "(scripts/install_deps.sh installs python3-h5py, python3-matplotlib, python3-numpy)")

TOOL = "plot_openloop"
CORNERS = ("FL", "FR", "RL", "RR")
REFERENCE = {"format": "ridesense-reference", "version": 1, "group": "truth"}
OPENLOOP = {"format": "ridesense-openloop", "version": 1, "group": "openloop"}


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


def root_checks(f, path, kind):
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
    return text(attrs["scenario_id"]) if "scenario_id" in attrs else None


class Table:
    """One [N, k] float dataset with its column names and per-column units."""

    def __init__(self, f, path, name, width, rows=None):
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
        if not np.all(np.isfinite(self.data)):
            row = int(np.argwhere(~np.isfinite(self.data))[0][0])
            raise BadFile(path, f"/{name} has a non-finite value in row {row}")

    def column(self, name):
        if name not in self.columns:
            raise BadFile(self.file, f'/{self.name} has no column "{name}" '
                                     f'(columns: {", ".join(self.columns)})')
        return self.columns.index(name)


def read_run(path, kind):
    """Scenario id and {time, z, strut_length, loaded_radius} tables; raises BadFile or OSError."""
    group = kind["group"]
    with h5py.File(path, "r") as f:
        scenario_id = root_checks(f, path, kind)
        time = Table(f, path, f"{group}/time", 1)
        rows = time.data.shape[0]
        if rows < 2:
            raise BadFile(path, f"/{group}/time has {rows} rows, need at least 2 to plot")
        if np.any(np.diff(time.data[:, 0]) <= 0):
            raise BadFile(path, f"/{group}/time is not strictly increasing")
        tables = {
            "time": time,
            "z": Table(f, path, f"{group}/z", 7, rows),
            "strut_length": Table(f, path, f"{group}/strut_length", 4, rows),
            "loaded_radius": Table(f, path, f"{group}/loaded_radius", 4, rows),
        }
    return scenario_id, tables


def panels(reference):
    """[(panel key, table, column, title, axis symbol)]; corner columns by position (FL..RR)."""
    z = reference["z"]
    out = [("z_CG", "z", z.column("z_CG"), "centre of gravity height", r"$z_{CG}$"),
           ("phi", "z", z.column("phi"), "roll angle", r"$\varphi$"),
           ("theta", "z", z.column("theta"), "pitch angle", r"$\theta$")]
    for i, corner in enumerate(CORNERS):
        out.append((f"dl_{corner}", "strut_length", i, f"strut length {corner}",
                    rf"$\delta l_{{{corner}}}$"))
    for i, corner in enumerate(CORNERS):
        out.append((f"rl_{corner}", "loaded_radius", i, f"loaded radius {corner}",
                    rf"$r_{{l,{corner}}}$"))
    return out


def errors_on_reference_grid(t_ref, y_ref, t_red, y_red):
    """RMSE and max |error| of the reduced signal interpolated onto the reference samples in the
    common time span; None if the spans do not overlap."""
    inside = (t_ref >= t_red[0]) & (t_ref <= t_red[-1])
    if not np.any(inside):
        return None
    error = np.interp(t_ref[inside], t_red, y_red) - y_ref[inside]
    return float(np.sqrt(np.mean(error ** 2))), float(np.max(np.abs(error)))


def matched_panels(reference, openloop, openloop_path):
    """[(key, title, symbol, unit, reference signal, reduced signal)], units checked equal."""
    time_unit = reference["time"].units[0]
    if openloop["time"].units[0] != time_unit:
        raise BadFile(openloop_path, f'/openloop/time unit is "{openloop["time"].units[0]}", '
                                     f'the reference\'s is "{time_unit}"')
    out = []
    for key, table_name, ref_col, title, symbol in panels(reference):
        ref_table, red_table = reference[table_name], openloop[table_name]
        # Same column in the open-loop file: by name for z, by position for the corner tables.
        red_col = red_table.column(ref_table.columns[ref_col]) if table_name == "z" else ref_col
        unit = ref_table.units[ref_col]
        if red_table.units[red_col] != unit:
            raise BadFile(openloop_path,
                          f"/openloop/{table_name} column {red_table.columns[red_col]} has unit "
                          f'"{red_table.units[red_col]}", the reference\'s is "{unit}"')
        out.append((key, title, symbol, unit, ref_table.data[:, ref_col],
                    red_table.data[:, red_col]))
    return out


def plot(reference, openloop, scenario_id, output, openloop_path):
    matched = matched_panels(reference, openloop, openloop_path)  # checks before drawing
    t_ref = reference["time"].data[:, 0]
    t_red = openloop["time"].data[:, 0]
    time_unit = reference["time"].units[0]
    # One subfigure per row: constrained layout cannot align 3 panels over 4 in one grid.
    fig = plt.figure(figsize=(15, 10.5), layout="constrained")
    rows = fig.subfigures(3, 1)
    axes = {}
    for row, keys in zip(rows, (["z_CG", "phi", "theta"], [f"dl_{c}" for c in CORNERS],
                                [f"rl_{c}" for c in CORNERS])):
        for key, ax in zip(keys, row.subplots(1, len(keys))):
            axes[key] = ax
    overlap = False
    for key, title, symbol, unit, y_ref, y_red in matched:
        ax = axes[key]
        ax.plot(t_ref, y_ref, "-", color="black", linewidth=1.0, label="reference (14 dof)")
        ax.plot(t_red, y_red, "--", color="tab:red", linewidth=1.0, label="reduced (7 dof)")
        stats = errors_on_reference_grid(t_ref, y_ref, t_red, y_red)
        heading = title
        if stats is not None:
            overlap = True
            heading += f"\nRMSE {stats[0]:.2g} {unit}, max |error| {stats[1]:.2g} {unit}"
        ax.set_title(heading, fontsize="small")
        ax.set_ylabel(f"{symbol} [{unit}]")
        ax.grid(True, linewidth=0.4, alpha=0.6)
        ax.ticklabel_format(axis="y", style="sci", scilimits=(-3, 4), useMathText=True)
        ax.set_xlim(min(t_ref[0], t_red[0]), max(t_ref[-1], t_red[-1]))
    for key in (f"rl_{c}" for c in CORNERS):
        axes[key].set_xlabel(f"time [{time_unit}]")
    axes["z_CG"].legend(loc="best", fontsize="x-small", framealpha=0.85)
    fig.suptitle(f"Reduced model in open loop vs reference (cf. paper Fig. 7): {scenario_id}",
                 fontsize="medium")

    tmp = output.with_name(output.name + ".tmp")
    try:
        fig.savefig(tmp, format="png", dpi=110)
        os.replace(tmp, output)
    finally:
        plt.close(fig)
        if tmp.exists():
            tmp.unlink()
    return overlap


def main():
    parser = cli.ArgumentParser(
        tool=TOOL,
        description="Plot the reduced model in open loop against the reference run (paper Fig. 7).")
    parser.add_argument("reference", help="reference file (HDF5) written by mbsim generate")
    parser.add_argument("openloop", help="open-loop file (HDF5) written by fitmodel openloop")
    parser.add_argument("-o", "--output",
                        help="PNG to write (default: the open-loop file with .png)")
    args = parser.parse_args()

    reference_path, openloop_path = Path(args.reference), Path(args.openloop)
    output = Path(args.output) if args.output else openloop_path.with_suffix(".png")
    for source in (reference_path, openloop_path):
        if output.resolve() == source.resolve():
            parser.error(f"-o/--output: '{output}' would overwrite the input {source}")
    runs = {}
    for name, path, kind in (("reference", reference_path, REFERENCE),
                             ("openloop", openloop_path, OPENLOOP)):
        try:
            runs[name] = read_run(path, kind)
        except BadFile as error:
            return cli.fail(TOOL, error.path, error)
        except OSError as error:  # missing, unreadable, not HDF5
            return cli.fail(TOOL, path, f"cannot read as HDF5: {error}")
        except (KeyError, TypeError, ValueError) as error:  # e.g. an attribute of an odd type
            return cli.fail(TOOL, path, f"malformed file: {error}")
    (ref_id, reference), (red_id, openloop) = runs["reference"], runs["openloop"]
    if ref_id is None:
        return cli.fail(TOOL, reference_path, 'no root attribute "scenario_id"')
    if red_id is not None and red_id != ref_id:
        return cli.fail(TOOL, openloop_path,
                        f'scenario_id is "{red_id}", the reference is "{ref_id}"')
    try:
        overlap = plot(reference, openloop, ref_id, output, openloop_path)
    except BadFile as error:
        return cli.fail(TOOL, error.path, error)
    except OSError as error:
        return cli.fail(TOOL, output, f"cannot write: {error}", cli.EXIT_WRITE_FAILED)
    if not overlap:
        print(f"{TOOL}: warning: the two runs share no time span; no errors computed",
              file=sys.stderr)
    print(f"{TOOL}: wrote {output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/python3
"""Plot the reduced-model polynomial fits against the multibody samples (paper Figs. 4 and 5).

    plot_fit.py samples.csv [-o outdir]

Input: the CSV `fitmodel` writes, one row per multibody sample of the isolated suspension sweeps
(chassis held at static equilibrium), with the header

    corner,travel_m,strut_length_m,quantity,multibody,polynomial

corner: FL, FR, RL, RR (or 0-3 in that order); travel_m: wheel travel from static equilibrium [m];
strut_length_m: suspension length dl [m]; quantity: one of
    motion_ratio  MR_i = d(dl_i)/d(z_CG)        [-]          (eqs. 29-35, Fig. 4)
    minv_zcg      M^-1(1, j), z_CG row           [1/kg]       (eq. 37, Fig. 5)
    minv_phi      M^-1(2, j), roll row           [1/(kg m)]   (eq. 37)
    minv_theta    M^-1(3, j), pitch row          [1/(kg m)]   (eq. 37)
    minv_wheel    M^-1(j, j), wheel diagonal     [1/kg]       (eq. 38)
with j = 4..7 the wheel coordinate of the corner; multibody: the value of the 14-dof model;
polynomial: the fitted second-order polynomial of dl at the same point.

Output (in outdir, default: the CSV's folder):
    motion_ratios.png  2 x 2 panels, one per corner: samples (markers), fit (line) vs dl
    inverse_mass.png   rows = the four M^-1 quantities, columns = corners
Each panel's title gives the largest |multibody - polynomial|; a dotted line marks static
equilibrium (the sample with travel 0, if any, to 1e-9 m). A missing (quantity, corner) shows
"no samples"; a figure none of whose quantities is in the CSV is not written. PNGs are written
as <name>.tmp and renamed.

On bad input it prints one line, `plot_fit: <file>: <what is wrong>`, and exits 2; a usage error
is one line `plot_fit: <message> (see --help)`, exit 2; a failed write exits 1. Run with Debian's /usr/bin/python3 (python3-matplotlib, python3-numpy).
"""

import csv
import math
import os
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent / "lib"))
import cli  # noqa: E402  (scripts/lib/cli.py)

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # after the backend is chosen
    import numpy as np
except ImportError as missing:
    sys.exit(f"plot_fit: {missing}: run with Debian's /usr/bin/python3 "
             "(scripts/install_deps.sh installs python3-matplotlib, python3-numpy)")

TOOL = "plot_fit"
CORNERS = ("FL", "FR", "RL", "RR")
COLUMNS = ("corner", "travel_m", "strut_length_m", "quantity", "multibody", "polynomial")
NUMERIC = ("travel_m", "strut_length_m", "multibody", "polynomial")

# quantity -> (axis label, unit); the unit follows from the coordinates the entry couples:
# translation-translation 1/kg, rotation-translation 1/(kg m).
QUANTITIES = {
    "motion_ratio": (r"motion ratio $MR$", "-"),
    "minv_zcg": (r"$M^{-1}(z_{CG}, z_j)$", "1/kg"),
    "minv_phi": (r"$M^{-1}(\varphi, z_j)$", "1/(kg m)"),
    "minv_theta": (r"$M^{-1}(\theta, z_j)$", "1/(kg m)"),
    "minv_wheel": (r"$M^{-1}(z_j, z_j)$", "1/kg"),
}
INVERSE_MASS = ("minv_zcg", "minv_phi", "minv_theta", "minv_wheel")
REST_TRAVEL_M = 1e-9  # |travel| up to this counts as the static-equilibrium sample (grid rounding)


class BadInput(Exception):
    """The CSV is not what fitmodel writes; the message says where and why."""


def corner_name(text, line):
    value = text.strip()
    if value.upper() in CORNERS:
        return value.upper()
    if value.isdigit() and int(value) < len(CORNERS):
        return CORNERS[int(value)]
    raise BadInput(f'line {line}: corner "{text}" (expected FL, FR, RL, RR or 0-3)')


def read_samples(path):
    """{(quantity, corner): arrays travel, strut_length, multibody, polynomial}; raises BadInput."""
    with open(path, newline="", encoding="utf-8") as stream:
        reader = csv.reader(stream)
        try:
            header = [name.strip() for name in next(reader)]
        except StopIteration:
            raise BadInput("empty file (expected the header " + ",".join(COLUMNS) + ")") from None
        missing = [name for name in COLUMNS if name not in header]
        if missing:
            raise BadInput(f"header lacks {', '.join(missing)} (header: {','.join(header)})")
        index = {name: header.index(name) for name in COLUMNS}
        groups = {}
        for row in reader:
            line = reader.line_num
            if not row or all(not cell.strip() for cell in row):
                continue
            if len(row) != len(header):
                raise BadInput(f"line {line}: {len(row)} fields, the header has {len(header)}")
            quantity = row[index["quantity"]].strip()
            if quantity not in QUANTITIES:
                raise BadInput(f'line {line}: quantity "{quantity}" '
                               f"(expected one of {', '.join(QUANTITIES)})")
            corner = corner_name(row[index["corner"]], line)
            values = []
            for name in NUMERIC:
                text = row[index[name]].strip()
                try:
                    value = float(text)
                except ValueError:
                    raise BadInput(f'line {line}: {name} "{text}" is not a number') from None
                if not math.isfinite(value):
                    raise BadInput(f"line {line}: {name} is {text} (expected a finite number)")
                values.append(value)
            groups.setdefault((quantity, corner), []).append(values)
    if not groups:
        raise BadInput("no samples after the header")
    samples = {}
    for key, rows in groups.items():
        table = np.array(rows)
        order = np.argsort(table[:, 1], kind="stable")  # by strut length, for the fit line
        table = table[order]
        samples[key] = {name: table[:, i] for i, name in enumerate(NUMERIC)}
    return samples


def draw_panel(ax, data, unit, ylabel=None, corner=None):
    """Samples and fit of one quantity at one corner; the title carries the corner (if given)
    and the largest |multibody - polynomial|."""
    heading = [corner] if corner else []
    if data is None:
        ax.text(0.5, 0.5, "no samples", ha="center", va="center", transform=ax.transAxes)
        ax.tick_params(left=False, bottom=False, labelleft=False, labelbottom=False)
    else:
        dl = data["strut_length_m"]
        ax.plot(dl, data["multibody"], "o", markersize=3.5, markerfacecolor="none",
                color="tab:blue", label="multibody samples")
        ax.plot(dl, data["polynomial"], "-", linewidth=1.2, color="tab:red",
                label="2nd-order polynomial fit")
        rest = int(np.argmin(np.abs(data["travel_m"])))
        if abs(data["travel_m"][rest]) <= REST_TRAVEL_M:
            ax.axvline(dl[rest], color="0.5", linestyle=":", linewidth=0.9,
                       label="static equilibrium")
        worst = np.max(np.abs(data["multibody"] - data["polynomial"]))
        heading.append(f"max |error| {worst:.2g}" + ("" if unit == "-" else f" {unit}"))
        ax.ticklabel_format(axis="y", style="sci", scilimits=(-3, 4), useMathText=True)
        ax.grid(True, linewidth=0.4, alpha=0.6)
    if ylabel:
        ax.set_ylabel(ylabel)
    # pad: clear the "x10^-4" offset text of the y axis
    ax.set_title("   ".join(heading), fontsize="small", pad=12)


def add_legend(axes):
    """One legend, in the first panel that has data, where it hides the fewest samples
    (constrained layout in matplotlib 3.6 does not make room for a figure-level legend)."""
    for ax in axes.flat:
        if ax.get_legend_handles_labels()[0]:
            ax.legend(loc="best", fontsize="x-small", framealpha=0.85)
            return


def save(fig, output):
    """Write beside the target and rename, so a failed run never leaves half a PNG."""
    tmp = output.with_name(output.name + ".tmp")
    try:
        fig.savefig(tmp, format="png", dpi=120)
        os.replace(tmp, output)
    finally:
        plt.close(fig)
        if tmp.exists():
            tmp.unlink()


def plot_motion_ratios(samples, output, source):
    fig, axes = plt.subplots(2, 2, figsize=(9, 7.5), layout="constrained")
    label, unit = QUANTITIES["motion_ratio"]
    for n, (ax, corner) in enumerate(zip(axes.flat, CORNERS)):
        draw_panel(ax, samples.get(("motion_ratio", corner)), unit,
                   f"{label} [{unit}]" if n % 2 == 0 else None, corner)
    for ax in axes[-1]:
        ax.set_xlabel(r"strut length $\delta l$ [m]")
    add_legend(axes)
    fig.suptitle(f"Motion ratios vs strut length (cf. paper Fig. 4): {source}",
                 fontsize="medium")
    save(fig, output)


def plot_inverse_mass(samples, output, source):
    fig, axes = plt.subplots(len(INVERSE_MASS), len(CORNERS), figsize=(14, 12),
                             layout="constrained", sharex="col")
    for row, quantity in enumerate(INVERSE_MASS):
        label, unit = QUANTITIES[quantity]
        for col, corner in enumerate(CORNERS):
            draw_panel(axes[row, col], samples.get((quantity, corner)), unit,
                       f"{label} [{unit}]" if col == 0 else None, corner)
    for ax in axes[-1]:
        ax.set_xlabel(r"strut length $\delta l$ [m]")
    add_legend(axes)
    fig.suptitle(r"Inverse mass matrix entries vs strut length, $j$ = wheel coordinate of the "
                 f"corner (cf. paper Fig. 5): {source}", fontsize="medium")
    save(fig, output)


def main():
    parser = cli.ArgumentParser(
        tool=TOOL,
        description="Plot fitmodel's motion-ratio and inverse-mass fits against the multibody "
                    "samples (paper Figs. 4-5).")
    parser.add_argument("samples", help="CSV written by fitmodel fit --samples (" +
                                        ",".join(COLUMNS) + ")")
    parser.add_argument("-o", "--output-dir",
                        help="folder for the PNGs (default: the CSV's folder)")
    args = parser.parse_args()

    source = Path(args.samples)
    outdir = Path(args.output_dir) if args.output_dir else source.resolve().parent
    try:
        samples = read_samples(source)
    except BadInput as error:
        return cli.fail(TOOL, source, error)
    except (OSError, UnicodeDecodeError, csv.Error) as error:
        return cli.fail(TOOL, source, f"cannot read: {error}")

    written = []
    try:
        outdir.mkdir(parents=True, exist_ok=True)
        quantities = {quantity for quantity, _ in samples}
        if "motion_ratio" in quantities:
            written.append(outdir / "motion_ratios.png")
            plot_motion_ratios(samples, written[-1], source.name)
        if quantities & set(INVERSE_MASS):
            written.append(outdir / "inverse_mass.png")
            plot_inverse_mass(samples, written[-1], source.name)
    except OSError as error:
        return cli.fail(TOOL, outdir, f"cannot write: {error}", cli.EXIT_WRITE_FAILED)
    for path in written:
        print(f"{TOOL}: wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/python3
"""Plot the sensitivity tables of an `evaluate report` folder beside the paper's numbers.

    plot_sensitivity.py REPORT_DIR -o OUTDIR [--paper configs/paper_tables.yaml]

REPORT_DIR is what `build/apps/evaluate report --out REPORT_DIR` writes: report.json and
tables/*.csv. Three figures, each skipped (with a note on stderr) when its inputs are absent:

  OUTDIR/noise_sensitivity.png   Tables 14-16 (paper Figs. 19-21, as numbers): mean RMSE per
      variable against the sensor-noise scale (baseline = 1, 0.5, 0.25); one row per table
      (estimator 1 / IMU noise, estimator 2 / IMU noise, estimator 2 / deflection noise), one
      column per variable; symmetric runs blue, asymmetric red; ours solid, the paper dashed.
  OUTDIR/tuning_sensitivity.png  tables/tuning_sensitivity.csv (paper section 5.3, Figs. 16-18):
      mean RMSE against the value of each swept tuning entry ("<entry>-<value>" settings), log x
      axis, one row per entry; the dotted horizontal lines are the baseline tuning's mean RMSE
      (Tables 10-11, ours). The paper gives no numbers for these sweeps.
  OUTDIR/perturbation.png        Tables 12-13 (perturbed models, RMSE relative to the steady
      state): bars of the mean RMSE, ours beside the paper's, whiskers one standard deviation.

Ours come from report.json (falling back to the tables/*.csv if it lacks a table; a value that
differs between the two is reported as a warning: a stale folder); the paper's from
configs/paper_tables.yaml (--paper), falling back to the paper_* columns of the CSV files.
report.json itself carries no paper numbers. RMSE in rad (pitch, roll) and m (the rest;
deflection, contact height and loaded radius are the mean of the four corners' RMSE).

On bad input (a missing REPORT_DIR, a report.json or CSV that cannot be parsed or lacks a
column, an unreadable --paper file) it prints one line, `plot_sensitivity: <file>: <what is
wrong>`, and exits 2; it exits 2 as well when no figure at all could be drawn. A usage error is
one line `plot_sensitivity: <message> (see --help)`, exit 2; a failed write exits 1. PNGs are
written as <name>.tmp and renamed. Run with Debian's /usr/bin/python3 (python3-matplotlib,
python3-numpy, python3-yaml).
"""

import csv
import json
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
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch
    import numpy as np
except ImportError as missing:
    sys.exit(f"plot_sensitivity: {missing}: run with Debian's /usr/bin/python3 "
             "(scripts/install_deps.sh installs python3-matplotlib, python3-numpy)")
try:
    import yaml
except ImportError:  # only the paper's numbers need it; the CSV files carry them too
    yaml = None

TOOL = "plot_sensitivity"
DEFAULT_PAPER = Path(__file__).resolve().parent.parent / "configs" / "paper_tables.yaml"

VARIABLES = ("pitch", "roll", "suspension_deflection", "contact_point_height", "loaded_radius")
LABELS = {"pitch": r"pitch $\theta$", "roll": r"roll $\varphi$",
          "suspension_deflection": r"suspension deflection $\delta l$",
          "contact_point_height": r"contact-point height $z_r$",
          "loaded_radius": r"loaded radius $r_l$"}
UNITS = {"pitch": "rad", "roll": "rad", "suspension_deflection": "m",
         "contact_point_height": "m", "loaded_radius": "m"}
GROUPS = ("symmetric", "asymmetric")
GROUP_COLOURS = {"symmetric": "tab:blue", "asymmetric": "tab:red"}
ESTIMATORS = {"imu": "estimator1", "imu+deflection": "estimator2"}
ESTIMATOR_NAMES = {"estimator1": "estimator 1 (IMU)", "estimator2": "estimator 2 (IMU + deflection)"}

NOISE_TABLES = (
    ("table14_estimator1_imu_noise", "Table 14: estimator 1 (IMU), IMU noise scaled",
     "IMU noise scale"),
    ("table15_estimator2_imu_noise", "Table 15: estimator 2 (IMU + deflection), IMU noise scaled",
     "IMU noise scale"),
    ("table16_estimator2_deflection_noise",
     "Table 16: estimator 2 (IMU + deflection), deflection-sensor noise scaled",
     "deflection noise scale"),
)
NOISE_LEVELS = (("baseline", 1.0), ("0.5", 0.5), ("0.25", 0.25))
PERTURBATION_TABLES = (
    ("table12_rmse_perturbed_symmetric", "Table 12: perturbed models, symmetric runs"),
    ("table13_rmse_perturbed_asymmetric", "Table 13: perturbed models, asymmetric runs"),
)
BASELINE_TABLES = {"symmetric": "table10_rmse_symmetric", "asymmetric": "table11_rmse_asymmetric"}


class BadInput(Exception):
    """An input cannot be used; the message says why."""

    def __init__(self, path, message):
        super().__init__(message)
        self.path = path


# Notes and warnings are held until every input has been read, so that a bad input gives one
# line on stderr and nothing else.
MESSAGES = []


def note(message):
    MESSAGES.append(f"{TOOL}: note: {message}")


def warn(message):
    MESSAGES.append(f"{TOOL}: warning: {message}")


def flush_messages():
    for message in MESSAGES:
        print(message, file=sys.stderr)
    MESSAGES.clear()


def as_float(value):
    """A number of report.json or a CSV cell as float; null, '', '-', 'nan' give NaN."""
    if value is None:
        return math.nan
    if isinstance(value, (int, float)):
        return float(value)
    value = str(value).strip()
    if value.lower() in ("", "-", "null", "nan", "none"):
        return math.nan
    return float(value)


class Report:
    """report.json, tables/*.csv and the paper's tables of one report folder."""

    def __init__(self, folder, paper_path, paper_explicit):
        self.folder = folder
        self.json_path = folder / "report.json"
        self.tables_dir = folder / "tables"
        self.json = None
        if self.json_path.exists():
            try:
                with open(self.json_path, encoding="utf-8") as f:
                    self.json = json.load(f)
            except (OSError, UnicodeDecodeError) as error:
                raise BadInput(self.json_path, f"cannot read: {error}") from None
            except json.JSONDecodeError as error:
                raise BadInput(self.json_path, f"not valid JSON: {error}") from None
            if not isinstance(self.json, dict):
                raise BadInput(self.json_path, "expected a JSON object at the top")
        elif not self.tables_dir.is_dir():
            raise BadInput(folder, "neither report.json nor tables/ in it: not a folder of "
                                   "`evaluate report`")
        self.not_run = {}
        if self.json is not None and isinstance(self.json.get("not_run"), dict):
            self.not_run = {k: str(v) for k, v in self.json["not_run"].items()}
        self.paper = None
        self.paper_path = paper_path
        if yaml is None:
            note("no python3-yaml: the paper's numbers are taken from the CSV files")
        elif paper_path.exists():
            try:
                with open(paper_path, encoding="utf-8") as f:
                    self.paper = yaml.safe_load(f)
            except (OSError, UnicodeDecodeError) as error:
                raise BadInput(paper_path, f"cannot read: {error}") from None
            except yaml.YAMLError as error:
                raise BadInput(paper_path, "not valid YAML: " +
                               " ".join(str(error).split())) from None
            if not isinstance(self.paper, dict):
                raise BadInput(paper_path, "expected a YAML mapping at the top")
        elif paper_explicit:
            raise BadInput(paper_path, "no such file")
        else:
            note(f"{paper_path} not found: the paper's numbers are taken from the CSV files")

    def csv_rows(self, key, required):
        """The rows of tables/<key>.csv as dicts, or None if the file is absent."""
        path = self.tables_dir / f"{key}.csv"
        if not path.exists():
            return None
        try:
            with open(path, newline="", encoding="utf-8") as f:
                reader = csv.DictReader(f)
                header = reader.fieldnames or []
                missing = [c for c in required if c not in header]
                if missing:
                    raise BadInput(path, f'no column "{missing[0]}" in its header '
                                         f'({",".join(header)})')
                rows = list(reader)
        except (OSError, UnicodeDecodeError, csv.Error) as error:
            raise BadInput(path, f"cannot read: {error}") from None
        for n, row in enumerate(rows, start=2):
            if None in row or any(row[c] is None for c in required):
                raise BadInput(path, f"line {n}: {len(header)} columns expected")
            row["_line"] = n
        return rows

    def cell(self, path, row, column):
        try:
            return as_float(row[column])
        except ValueError:
            raise BadInput(path, f'line {row["_line"]}: column {column}: not a number: '
                                 f'"{row[column]}"') from None

    def json_block(self, key):
        if self.json is None:
            return None
        block = self.json.get(key)
        return block if isinstance(block, (dict, list)) else None

    def paper_block(self, key):
        if self.paper is None:
            return None
        block = self.paper.get(key)
        return block if isinstance(block, dict) else None

    def why_missing(self, key):
        if key in self.not_run:
            return self.not_run[key]
        return f"neither {self.json_path.name} nor tables/{key}.csv has it"


def numbers(value, count, where):
    """A list of `count` numbers from report.json or the paper YAML (None if absent)."""
    if value is None:
        return None
    if not isinstance(value, list) or len(value) != count:
        raise BadInput(where, f"expected a list of {count} numbers, got {value!r}")
    try:
        return [as_float(v) for v in value]
    except (TypeError, ValueError):
        raise BadInput(where, f"expected a list of {count} numbers, got {value!r}") from None


def compare(ours_json, ours_csv, where):
    """Warn if report.json and the CSV disagree (one of them is stale)."""
    for a, b in zip(ours_json, ours_csv):
        if math.isnan(a) and math.isnan(b):
            continue
        if math.isnan(a) != math.isnan(b) or abs(a - b) > 1e-9 * max(abs(a), abs(b), 1e-300):
            warn(f"{where}: report.json has {a:.6g}, the CSV {b:.6g}; using report.json "
                 "(is one of them stale?)")
            return


# ---- data ----------------------------------------------------------------------------------


def noise_table(report, key):
    """{group: {variable: (ours[3], paper[3] or None)}} or None if the table is absent."""
    levels = [name for name, _ in NOISE_LEVELS]
    required = ["group", "variable"] + [f"ours_{c}" for c in levels]
    csv_path = report.tables_dir / f"{key}.csv"
    rows = report.csv_rows(key, required)
    from_csv = {}
    for row in rows or []:
        ours = [report.cell(csv_path, row, f"ours_{c}") for c in levels]
        paper = None
        if all(f"paper_{c}" in row for c in levels):
            paper = [report.cell(csv_path, row, f"paper_{c}") for c in levels]
        from_csv[(row["group"], row["variable"])] = (ours, paper)
    block = report.json_block(key)
    if block is None and rows is None:
        return None
    paper_block = report.paper_block(key)
    out = {}
    for group in GROUPS:
        json_group = block.get(group, {}) if isinstance(block, dict) else {}
        variables = [v for v in VARIABLES
                     if v in json_group or (group, v) in from_csv]
        for var in variables:
            where = f"{report.json_path}: {key}.{group}.{var}"
            ours_json = numbers(json_group.get(var), 3, where) if var in json_group else None
            ours_csv, paper_csv = from_csv.get((group, var), (None, None))
            if ours_json is not None and ours_csv is not None:
                compare(ours_json, ours_csv, f"{key} {group} {var}")
            ours = ours_json if ours_json is not None else ours_csv
            paper = None
            if paper_block is not None and isinstance(paper_block.get(group), dict):
                paper = numbers(paper_block[group].get(var), 3,
                                f"{report.paper_path}: {key}.{group}.{var}")
            if paper is None:
                paper = paper_csv
            out.setdefault(group, {})[var] = (ours, paper)
    return out


def split_setting(setting):
    """'zr_variance-1e-5' -> ('zr_variance', 1e-5): the first '-' after which a number follows
    (as evaluate sorts them)."""
    cut = setting.find("-")
    while cut >= 0:
        try:
            return setting[:cut], float(setting[cut + 1:])
        except ValueError:
            cut = setting.find("-", cut + 1)
    return None


def tuning_rows(report):
    """[(entry, value, estimator, group, {variable: mean RMSE})] or None if absent."""
    key = "tuning_sensitivity"
    required = ["setting", "estimator", "group"] + list(VARIABLES)
    rows = report.csv_rows(key, required)
    csv_path = report.tables_dir / f"{key}.csv"
    source = csv_path
    if rows is None:
        block = report.json_block(key)
        if not isinstance(block, list):
            return None
        rows, source = [], report.json_path
        for n, item in enumerate(block):
            if not isinstance(item, dict) or any(c not in item for c in required):
                raise BadInput(report.json_path, f"{key}[{n}]: expected an object with "
                                                 f"{', '.join(required)}")
            rows.append(dict(item, _line=f"entry {n}"))
    out = []
    for row in rows:
        parsed = split_setting(str(row["setting"]))
        if parsed is None:
            raise BadInput(source, f'{row["_line"]}: setting "{row["setting"]}" is not '
                                   '"<entry>-<value>"')
        if not parsed[1] > 0:
            raise BadInput(source, f'{row["_line"]}: setting "{row["setting"]}": the value '
                                   "must be > 0 for the log axis")
        try:
            values = {v: as_float(row[v]) for v in VARIABLES}
        except ValueError:
            raise BadInput(source, f'{row["_line"]}: a variable column is not a number') from None
        out.append((parsed[0], parsed[1], str(row["estimator"]), str(row["group"]), values))
    return out


def baseline_means(report):
    """{(estimator key, group, variable): our baseline mean RMSE} from Tables 10-11."""
    out = {}
    for group, key in BASELINE_TABLES.items():
        block = report.json_block(key)
        if isinstance(block, dict):
            for ekey, variables in block.items():
                if isinstance(variables, dict):
                    for var, triple in variables.items():
                        if isinstance(triple, list) and triple:
                            out[(ekey, group, var)] = as_float(triple[0])
            continue
        rows = report.csv_rows(key, ["estimator", "variable", "mean"])
        for row in rows or []:
            ekey = ESTIMATORS.get(row["estimator"], row["estimator"])
            out[(ekey, group, row["variable"])] = report.cell(
                report.tables_dir / f"{key}.csv", row, "mean")
    return out


def perturbation_table(report, key):
    """{estimator key: {variable: (ours[3], paper[3] or None)}} or None if absent."""
    required = ["estimator", "variable", "mean", "std", "max"]
    csv_path = report.tables_dir / f"{key}.csv"
    rows = report.csv_rows(key, required)
    from_csv = {}
    for row in rows or []:
        ekey = ESTIMATORS.get(row["estimator"], row["estimator"])
        ours = [report.cell(csv_path, row, c) for c in ("mean", "std", "max")]
        paper = None
        if all(f"paper_{c}" in row for c in ("mean", "std", "max")):
            paper = [report.cell(csv_path, row, f"paper_{c}") for c in ("mean", "std", "max")]
        from_csv[(ekey, row["variable"])] = (ours, paper)
    block = report.json_block(key)
    if block is None and rows is None:
        return None
    paper_block = report.paper_block(key)
    out = {}
    for ekey in ESTIMATOR_NAMES:
        json_est = block.get(ekey, {}) if isinstance(block, dict) else {}
        for var in VARIABLES:
            if var not in json_est and (ekey, var) not in from_csv:
                continue
            where = f"{report.json_path}: {key}.{ekey}.{var}"
            ours_json = numbers(json_est.get(var), 3, where) if var in json_est else None
            ours_csv, paper_csv = from_csv.get((ekey, var), (None, None))
            if ours_json is not None and ours_csv is not None:
                compare(ours_json, ours_csv, f"{key} {ekey} {var}")
            ours = ours_json if ours_json is not None else ours_csv
            paper = None
            if paper_block is not None and isinstance(paper_block.get(ekey), dict):
                paper = numbers(paper_block[ekey].get(var), 3,
                                f"{report.paper_path}: {key}.{ekey}.{var}")
            if paper is None:
                paper = paper_csv
            out.setdefault(ekey, {})[var] = (ours, paper)
    return out


# ---- figures -------------------------------------------------------------------------------


def save(fig, output):
    tmp = output.with_name(output.name + ".tmp")
    try:
        fig.savefig(tmp, format="png", dpi=100)
        os.replace(tmp, output)
    finally:
        plt.close(fig)
        if tmp.exists():
            tmp.unlink()


def style(ax, var):
    ax.set_ylabel(f"mean RMSE [{UNITS[var]}]")
    ax.grid(True, which="major", linewidth=0.4, alpha=0.6)
    ax.ticklabel_format(axis="y", style="sci", scilimits=(-3, 4), useMathText=True)


def figure_with_legend(row_titles, ncols, handles, title, panel_size=(3.6, 3.1)):
    """A figure with a legend strip on top and one titled row of ncols panels per row title;
    returns the figure and the [rows, ncols] array of axes."""
    nrows = len(row_titles)
    fig = plt.figure(figsize=(panel_size[0] * ncols, 0.8 + panel_size[1] * nrows),
                     layout="constrained")
    top, *rows = fig.subfigures(nrows + 1, 1, height_ratios=[0.8] + [panel_size[1]] * nrows)
    top.legend(handles=handles, loc="center", ncol=min(len(handles), 4), fontsize="small",
               frameon=False)
    top.suptitle(title, fontsize="medium")
    axes = np.empty((nrows, ncols), dtype=object)
    for r, (row, row_title) in enumerate(zip(rows, row_titles)):
        row.suptitle(row_title, fontsize="medium", fontweight="bold", x=0.01,
                     horizontalalignment="left")
        axes[r, :] = row.subplots(1, ncols, squeeze=False)[0]
    return fig, axes


def plot_noise(tables, output):
    """tables: [(key, title, xlabel, data)]."""
    ncols = len(VARIABLES)
    handles = [Line2D([], [], color=GROUP_COLOURS[g], marker="o", label=f"ours, {g}")
               for g in GROUPS]
    handles += [Line2D([], [], color=GROUP_COLOURS[g], marker="s", linestyle="--",
                       markerfacecolor="none", label=f"paper, {g}") for g in GROUPS]
    fig, axes = figure_with_legend(
        [title for _, title, _, _ in tables], ncols, handles,
        "Sensor-noise sensitivity (paper Tables 14-16, Figs. 19-21): mean RMSE over the runs "
        "of each group")
    scales = [s for _, s in NOISE_LEVELS]
    for r, (key, title, xlabel, data) in enumerate(tables):
        for c, var in enumerate(VARIABLES):
            ax = axes[r, c]
            drawn = False
            for group in GROUPS:
                ours, paper = data.get(group, {}).get(var, (None, None))
                colour = GROUP_COLOURS[group]
                if ours is not None:
                    ax.plot(scales, ours, "-o", color=colour, linewidth=1.4, markersize=4)
                    drawn = True
                if paper is not None:
                    ax.plot(scales, paper, "--s", color=colour, linewidth=1.1, markersize=4,
                            markerfacecolor="none")
                    drawn = True
            ax.set_xscale("log", base=2)
            ax.set_xticks(scales, ["1\n(baseline)", "0.5", "0.25"])
            ax.minorticks_off()
            ax.set_xlim(1.25, 0.2)  # decreasing noise to the right, as the paper's columns
            if not drawn:
                ax.text(0.5, 0.5, "not in this table", transform=ax.transAxes, ha="center",
                        va="center", fontsize="small", color="0.4")
                ax.set_yticks([])
            else:
                ax.set_ylim(bottom=0.0)
                style(ax, var)
            ax.set_title(LABELS[var], fontsize="small", pad=12)
            ax.set_xlabel(f"{xlabel} (x Table 5 sigma)")
    save(fig, output)


def plot_tuning(rows, baselines, output):
    entries = sorted({r[0] for r in rows})
    estimators = sorted({r[2] for r in rows}, key=lambda e: (e not in ESTIMATORS, e))
    markers = ["o", "^", "s", "D"]
    linestyles = ["-", "-.", ":", (0, (5, 1))]
    handles = []
    for i, est in enumerate(estimators):
        for g in GROUPS:
            handles.append(Line2D([], [], color=GROUP_COLOURS[g], marker=markers[i % 4],
                                  linestyle=linestyles[i % 4], label=f"{est}, {g}"))
    handles.append(Line2D([], [], color="0.3", linestyle=":", label="baseline tuning (Tables 10-11)"))
    fig, axes = figure_with_legend(
        [f"{entry} (sweep of scripts/sweep_tuning.sh)" for entry in entries], len(VARIABLES),
        handles,
        "Filter-tuning sensitivity (paper section 5.3, Figs. 16-18): mean RMSE against one "
        "tuning entry, the others as tuned")
    for r, entry in enumerate(entries):
        for c, var in enumerate(VARIABLES):
            ax = axes[r, c]
            for i, est in enumerate(estimators):
                for group in GROUPS:
                    points = sorted((value, values[var]) for e, value, es, g, values in rows
                                    if e == entry and es == est and g == group)
                    if not points:
                        continue
                    x, y = zip(*points)
                    colour = GROUP_COLOURS[group]
                    ax.plot(x, y, marker=markers[i % 4], linestyle=linestyles[i % 4],
                            color=colour, linewidth=1.3, markersize=4)
                    base = baselines.get((ESTIMATORS.get(est, est), group, var))
                    if base is not None and math.isfinite(base):
                        ax.axhline(base, color=colour, linestyle=":", linewidth=0.9, alpha=0.8)
            ax.set_xscale("log")
            ax.minorticks_off()  # decades only (and minor ticks cost seconds of layout)
            ax.set_ylim(bottom=0.0)
            style(ax, var)
            ax.set_title(LABELS[var], fontsize="small", pad=12)
            ax.set_xlabel(f"{entry} value")
    save(fig, output)


def plot_perturbation(tables, output):
    """tables: [(key, title, data)]."""
    ncols = len(VARIABLES)
    colours = {"estimator1": "tab:blue", "estimator2": "tab:orange"}
    handles = [Patch(facecolor=colours[e], label=f"ours, {ESTIMATOR_NAMES[e]}")
               for e in ESTIMATOR_NAMES]
    handles += [Patch(facecolor="white", edgecolor=colours[e], hatch="///",
                      label=f"paper, {ESTIMATOR_NAMES[e]}") for e in ESTIMATOR_NAMES]
    fig, axes = figure_with_legend(
        [f"{title} (x: ours / paper)" for _, title, _ in tables], ncols, handles,
        "Perturbed models (paper Tables 12-13): RMSE relative to the steady state, mean over "
        "runs and parameter sets, whiskers 1 std", panel_size=(3.4, 2.9))
    for r, (key, title, data) in enumerate(tables):
        for c, var in enumerate(VARIABLES):
            ax = axes[r, c]
            x, drawn = 0, False
            ticks, ticklabels = [], []
            for ekey in ESTIMATOR_NAMES:
                ours, paper = data.get(ekey, {}).get(var, (None, None))
                if ours is None and paper is None:
                    continue
                for offset, triple, hatch, face in ((-0.2, ours, None, colours[ekey]),
                                                    (0.2, paper, "///", "white")):
                    if triple is None:
                        continue
                    ax.bar(x + offset, triple[0], width=0.38, yerr=triple[1], capsize=3,
                           color=face, edgecolor=colours[ekey], hatch=hatch, linewidth=1.0,
                           error_kw={"linewidth": 0.8})
                ratio = ""
                if ours is not None and paper is not None and paper[0]:
                    ratio = f"\nx{ours[0] / paper[0]:.2g}"
                ticks.append(x)
                ticklabels.append(f"est. {ekey[-1]}{ratio}")
                x += 1
                drawn = True
            ax.set_xticks(ticks, ticklabels, fontsize="small")
            ax.set_title(LABELS[var], fontsize="small", pad=12)
            if drawn:
                ax.set_ylim(bottom=0.0)
                style(ax, var)
            else:
                ax.text(0.5, 0.5, "not in this table", transform=ax.transAxes, ha="center",
                        va="center", fontsize="small", color="0.4")
                ax.set_yticks([])
    save(fig, output)


# ---- main ----------------------------------------------------------------------------------


def read_all(report, outdir):
    """Every input of the three figures, read and checked before anything is drawn:
    [(output, plot function, arguments)] of the figures that have their inputs."""
    figures = []
    noise = []
    for key, title, xlabel in NOISE_TABLES:
        data = noise_table(report, key)
        if data is None:
            note(f"{title.split(':')[0]} skipped: {report.why_missing(key)}")
        else:
            noise.append((key, title, xlabel, data))
    output = outdir / "noise_sensitivity.png"
    if noise:
        figures.append((output, plot_noise, (noise,)))
    else:
        note(f"noise sensitivity skipped (Tables 14-16 absent): {output} not written")

    rows = tuning_rows(report)
    output = outdir / "tuning_sensitivity.png"
    if rows:
        figures.append((output, plot_tuning, (rows, baseline_means(report))))
    else:
        note(f"tuning sensitivity skipped ({report.why_missing('tuning_sensitivity')}): "
             f"{output} not written")

    perturbation = []
    for key, title in PERTURBATION_TABLES:
        data = perturbation_table(report, key)
        if data is None:
            note(f"{title.split(':')[0]} skipped: {report.why_missing(key)}")
        else:
            perturbation.append((key, title, data))
    output = outdir / "perturbation.png"
    if perturbation:
        figures.append((output, plot_perturbation, (perturbation,)))
    else:
        note(f"perturbation skipped (Tables 12-13 absent): {output} not written")
    return figures


def main():
    parser = cli.ArgumentParser(
        tool=TOOL,
        description="Plot the noise sensitivity (Tables 14-16, Figs. 19-21), the tuning "
                    "sensitivity (Figs. 16-18) and the perturbed-model RMSE (Tables 12-13) of "
                    "an `evaluate report` folder, ours beside the paper's numbers.",
        epilog="Writes OUTDIR/noise_sensitivity.png, OUTDIR/tuning_sensitivity.png and "
               "OUTDIR/perturbation.png; a figure whose tables are absent is skipped with a "
               "note on stderr. Example: plot_sensitivity.py /tmp/rep1 -o docs/figures. "
               "Bad input: one line on stderr naming the file, exit 2 (a failed write: exit 1).")
    parser.add_argument("report", metavar="REPORT_DIR",
                        help="folder written by `evaluate report --out` (report.json, tables/)")
    parser.add_argument("-o", "--outdir", required=True, metavar="OUTDIR",
                        help="folder for the PNGs (created if missing)")
    parser.add_argument("--paper", type=Path, default=None,
                        help=f"the paper's tables (default {DEFAULT_PAPER}; if it is missing, "
                             "the paper_* columns of the CSV files)")
    args = parser.parse_args()

    folder = Path(args.report)
    outdir = Path(args.outdir)
    if not folder.is_dir():
        return cli.fail(TOOL, folder, "not a folder" if folder.exists() else "no such folder")
    try:
        report = Report(folder, args.paper or DEFAULT_PAPER, args.paper is not None)
        figures = read_all(report, outdir)
    except BadInput as error:
        return cli.fail(TOOL, error.path, error)
    flush_messages()
    if not figures:
        return cli.fail(TOOL, folder,
                        "none of Tables 12-16 or the tuning table is in it: nothing to plot")
    for output, draw, arguments in figures:
        try:
            outdir.mkdir(parents=True, exist_ok=True)
            draw(*arguments, output)
        except OSError as error:
            return cli.fail(TOOL, output, f"cannot write: {error}", cli.EXIT_WRITE_FAILED)
        print(f"{TOOL}: wrote {output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/python3
"""The report of a staircase results folder: `staircase report DIR` runs this with Debian's python3.

Reads the results under DIR: ensemble folders (ensemble.json, statistics/) and single-run folders
(curve.csv + summary.json), and, when `staircase reproduce` made DIR, DIR/reproduce.json (its plan:
which runs each figure compares). Writes DIR/figures/*.png, DIR/report.md and DIR/report.html
(tables and figures, no external CSS or JS: readable offline), every file written to a temporary
and renamed, so a reader never sees half a page. Formats: docs/formats.md, "Report".
Exit codes: 0 written, 2 nothing to report in DIR.
"""
import csv
import html
import json
import math
import os
import sys
import tomllib

import matplotlib

matplotlib.use("Agg")  # no display: files only
import matplotlib.pyplot as plt  # noqa: E402

# Scalars of summary.json shown in the tables (the full list stays in each statistics/scalars.csv).
TABLE_KEYS = [
    "q1_over_p", "last_equilibrium_q_over_p", "qu_over_p", "qu_over_p_upper", "phi", "z", "z_star",
    "rattler_fraction", "sliding_fraction", "young_modulus", "poisson_ratio", "bulk_modulus",
    "shear_modulus", "events", "wall_seconds",
]
LABELS = {"q_over_p": "q / P", "eps_v": "eps_v", "eps_1": "eps_1", "sliding_fraction": "sliding fraction",
          "phi": "solid fraction", "z_star": "z*"}


def atomic_write(path, data, mode="w"):
    tmp = f"{path}.staircase-tmp-{os.getpid()}"
    with open(tmp, mode) as f:
        f.write(data)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def read_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def read_toml(path):
    try:
        with open(path, "rb") as f:
            return tomllib.load(f)
    except (OSError, tomllib.TOMLDecodeError):
        return {}


def read_csv(path):
    """Columns of a CSV file as lists (numbers as floats, other cells as text)."""
    try:
        with open(path, newline="") as f:
            rows = list(csv.reader(f))
    except OSError:
        return None
    if not rows:
        return None
    header, data = rows[0], rows[1:]
    columns = {h: [] for h in header}
    for row in data:
        for h, cell in zip(header, row):
            try:
                columns[h].append(float(cell) if cell != "" else math.nan)
            except ValueError:
                columns[h].append(cell)
    return columns


def clip_at_q1(curve, summary):
    """An SEM path drawn to q1 only: the rows after the first with q/P above q1_over_p (the responses
    tried past q1) are left out."""
    q1 = summary.get("q1_over_p") if summary.get("q1_reached") else None
    if not isinstance(q1, (int, float)) or "q_over_p" not in curve:
        return curve
    q = curve["q_over_p"]
    end = next((i for i, v in enumerate(q) if isinstance(v, float) and v > q1 + 1e-9), len(q))
    return {k: v[:end] for k, v in curve.items()} if end < len(q) else curve


class Result:
    """One ensemble folder or one single-run folder."""

    def __init__(self, path, name):
        self.path, self.name = path, name
        self.ensemble = os.path.exists(os.path.join(path, "ensemble.json"))
        self.config = read_toml(os.path.join(path, "config.resolved.toml"))
        self.sample_curves = []  # (sample name, columns): single run, or each complete sample
        if self.ensemble:
            manifest = read_json(os.path.join(path, "ensemble.json")) or {}
            self.counts = manifest.get("counts", {})
            stats = os.path.join(path, "statistics")
            self.statistics = read_csv(os.path.join(stats, "curve_statistics.csv"))
            scalars = read_json(os.path.join(stats, "scalars.json")) or {}
            self.samples = scalars.get("samples", 0)
            self.scalars = scalars.get("keys", {})
            self.per_sample = read_csv(os.path.join(stats, "samples.csv")) or {}
            self.fluctuations = read_json(os.path.join(stats, "fluctuations.json"))
            folder = os.path.join(path, "samples")
            partial = []  # samples that ended before their goal (a SIC test at its peak)
            for s in sorted(os.listdir(folder)) if os.path.isdir(folder) else []:
                summary = read_json(os.path.join(folder, s, "summary.json"))
                if summary:
                    curve = read_csv(os.path.join(folder, s, "curve.csv"))
                    if curve:
                        curve = clip_at_q1(curve, summary)
                        (self.sample_curves if summary.get("complete", False) else partial).append((s, curve))
            # A one-sample run whose test ended early (study 1: the SIC test at its peak) is still drawn,
            # to where it stopped; ensembles keep their complete samples only.
            self.partial = not self.sample_curves and len(partial) == 1 and self.counts.get("complete", 0) == 0
            if self.partial:
                self.sample_curves = partial
        else:
            summary = read_json(os.path.join(path, "summary.json")) or {}
            self.counts, self.statistics, self.fluctuations = {}, None, None
            self.partial = not summary.get("complete", True)
            self.samples = 1
            self.scalars = {k: {"count": 1, "mean": v, "std": None} for k, v in summary.items()
                            if isinstance(v, (int, float)) and not isinstance(v, bool)}
            self.per_sample = {k: [v["mean"]] for k, v in self.scalars.items()}
            self.per_sample["sample"] = ["-"]
            curve = read_csv(os.path.join(path, "curve.csv"))
            if curve:
                self.sample_curves.append(("-", clip_at_q1(curve, summary)))

    def value(self, section, key, default=None):
        return self.config.get(section, {}).get(key, default)

    def parameters(self):
        """The parameters a caption names, from config.resolved.toml."""
        t, s, c = self.config.get("test", {}), self.config.get("sample", {}), self.config.get("contact", {})
        parts = [f"{s.get('dim', '?')}D", f"N = {s.get('n', '?')}", f"test {t.get('kind', '?')}"]
        if s.get("dim") == 3:
            parts.append(f"state {s.get('state', '?')}, P = {fmt(s.get('pressure'))} Pa")
        if c.get("law") == "linear":
            parts.append(f"kappa = {fmt(c.get('kappa'))}")
        if "friction" in c:
            parts.append(f"mu = {fmt(c.get('friction'))}")
        if t.get("kind") == "sem":
            parts.append(f"{t.get('sliding_rule', '')} sliding")
        if t.get("kind") == "triaxial_src":
            parts.append(f"I = {fmt(t.get('inertial_number'))}, zeta = {fmt(c.get('damping'))}")
            if t.get("ncc"):
                parts.append("no contact creation")
        return ", ".join(parts)

    def count_text(self):
        # The complete samples that the statistics counted (ensembles without curves, such as
        # yield or moduli, have scalars only).
        n = max(self.samples, len(self.sample_curves)) if self.ensemble else 1
        early = ", ended early" if self.partial else ""
        if self.ensemble:
            return f"{n} sample{'s' if n != 1 else ''}{early}"
        return "1 run" + early


def fmt(x, digits=4):
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "-"
    if isinstance(x, (int, float)):
        if x != 0 and (abs(x) >= 1e5 or abs(x) < 1e-3):
            return f"{x:.{digits - 1}e}"
        return f"{x:.{digits}g}"
    return str(x)


def discover(root):
    """Every result folder under root (the samples of an ensemble are not results of their own)."""
    found = {}
    for path, dirs, files in os.walk(root):
        rel = os.path.relpath(path, root)
        if "ensemble.json" in files:
            found[rel] = Result(path, rel)
            dirs[:] = []  # its samples belong to it
        elif "summary.json" in files and "curve.csv" in files:
            found[rel] = Result(path, rel)
        dirs[:] = [d for d in dirs if d not in ("figures", "statistics")]
    return dict(sorted(found.items()))


def x_factor(result, rescale):
    if rescale == "kappa":
        return result.value("contact", "kappa", 1.0) or 1.0
    if rescale == "pressure^-2/3":
        return (result.value("sample", "pressure", 1e5) / 1e5) ** (-2.0 / 3.0)
    return 1.0


def y_factor(result, rescale, y):
    """y_rescale = "kappa": the strains (eps_*) times kappa, as the abscissa (type I strains ~ 1/kappa)."""
    return x_factor(result, rescale) if rescale and y.startswith("eps_") else 1.0


def y_label(y, rescale):
    """The label of a column, rescaled as y_factor does (strains only)."""
    label = LABELS.get(y, y)
    if not y.startswith("eps_"):
        return label
    return {"kappa": f"kappa * {label}", "pressure^-2/3": f"{label} / (P / 100 kPa)^(2/3)"}.get(rescale, label)


def stress_steps(result):
    """A stress-increment test (biaxial_sic): each row an equilibrium state at its load."""
    return result.value("test", "kind") == "biaxial_sic"


def draw_curves(ax, result, x, y, label, factor, color, yfactor=1.0, x_max=math.inf):
    """Mean and one-sigma band of an ensemble; the curve itself for one sample (so unloading shows).
    One SIC sample: its equilibrium states as points, the load as stairs (q held at each state's
    value while the strain moved from the state before), the other columns joined by lines.
    x_max (in the plotted, rescaled units) clips the curves."""
    top_raw = x_max / factor if factor else math.inf
    if len(result.sample_curves) == 1 or not result.statistics:
        for _, curve in result.sample_curves[:1]:
            if x in curve and y in curve:
                cx, cy = clip_to(curve[x], curve[y], top_raw, stress_steps(result) and y in ("q_over_p", "p_over_P"))
                xs, ys = [v * factor for v in cx], [v * yfactor for v in cy]
                if stress_steps(result):
                    ax.plot(xs, ys, ".", color=color, ms=3, label=label)
                    ax.plot(xs, ys, color=color, lw=0.8, drawstyle="steps-pre" if y in ("q_over_p", "p_over_P") else "default")
                else:
                    ax.plot(xs, ys, color=color, label=label, lw=1.2)
        return
    st = result.statistics
    if x not in st or f"{y}_mean" not in st:
        return
    top = min(top_raw, max((v for v in st[x] if math.isfinite(v)), default=math.inf))  # the grid's end (--grid-to)
    held = stress_steps(result) and y in ("q_over_p", "p_over_P")
    for _, curve in result.sample_curves:  # each sample, faint, over the grid's range
        if x in curve and y in curve:
            cx, cy = clip_to(curve[x], curve[y], top, held)
            ax.plot([v * factor for v in cx], [v * yfactor for v in cy], color=color, alpha=0.15, lw=0.6,
                    drawstyle="steps-pre" if held else "default")
    shown = [i for i, v in enumerate(st[x]) if v <= top]
    xs = [st[x][i] * factor for i in shown]
    mean = [st[f"{y}_mean"][i] * yfactor for i in shown]
    std = [st[f"{y}_std"][i] * yfactor for i in shown]
    ax.plot(xs, mean, color=color, lw=1.6, label=label)
    lo = [m - s if math.isfinite(s) else m for m, s in zip(mean, std)]
    hi = [m + s if math.isfinite(s) else m for m, s in zip(mean, std)]
    ax.fill_between(xs, lo, hi, color=color, alpha=0.25, lw=0)


def clip_to(xs, ys, top, held=False):
    """The rows with x <= top, and the curve at top (a SIC test's last stair may go far past the grid):
    held, the later row's value (a load column), else linear."""
    for i, v in enumerate(xs):
        if isinstance(v, float) and v > top:
            if i == 0:
                return [], []
            a, b = xs[i - 1], v
            t = (top - a) / (b - a) if b != a else 1.0
            end = ys[i] if held else ys[i - 1] + t * (ys[i] - ys[i - 1])
            return list(xs[:i]) + [top], list(ys[:i]) + [end]
    return xs, ys


def save(fig, out_dir, name):
    path = os.path.join(out_dir, f"{name}.png")
    tmp = f"{path}.staircase-tmp-{os.getpid()}"
    fig.savefig(tmp, format="png", dpi=110, bbox_inches="tight")
    plt.close(fig)
    os.replace(tmp, path)
    return f"figures/{name}.png"


COLORS = ["tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown", "tab:gray"]


def curve_figure(spec, results, out_dir):
    runs = [results[r] for r in spec.get("runs", []) if r in results and results[r].sample_curves]
    if not runs:
        return None
    ys = spec.get("y", ["q_over_p", "eps_v"])
    x = spec.get("x", "eps_1")
    rescale = spec.get("x_rescale", "")
    yrescale = spec.get("y_rescale", "")
    x_max = float(spec.get("x_max", math.inf))  # the small strains only (in the plotted units)
    fig, axes = plt.subplots(1, len(ys), figsize=(5.2 * len(ys), 3.8), squeeze=False, constrained_layout=True)
    inset_text = ""
    for ax, y in zip(axes[0], ys):
        for i, r in enumerate(runs):
            draw_curves(ax, r, x, y, f"{r.name} ({r.count_text()})", x_factor(r, rescale), COLORS[i % len(COLORS)],
                        y_factor(r, yrescale, y), x_max)
        # Ensembles only: the axis spans their statistics grid (--grid-to), so that a sample whose last
        # stair goes far past the range (a SIC test ends at its first state beyond it) does not set it.
        grids = [max(v for v in r.statistics[x] if math.isfinite(v)) * x_factor(r, rescale) for r in runs
                 if len(r.sample_curves) > 1 and r.statistics and r.statistics.get(x)]
        if math.isfinite(x_max):
            ax.set_xlim(0.0, x_max)
        elif grids and len(grids) == len(runs):
            ax.set_xlim(min(min(v for v in r.statistics[x] if math.isfinite(v)) * x_factor(r, rescale) for r in runs),
                        max(grids))
        inset_run = results.get(spec.get("inset_run", ""))
        if inset_run and inset_run.sample_curves and y == ys[0]:
            inset_text = draw_inset(ax, spec, runs, inset_run, x, y, rescale, yrescale)
        if spec.get("slope_run") in results and y == "q_over_p":
            s = results[spec["slope_run"]]
            e = s.scalars.get(spec.get("slope_key", "young_modulus"), {}).get("mean")
            p = s.value("sample", "pressure", 1.0)
            if e:
                f = x_factor(runs[0], rescale)
                top = max(max(q for e1, q in zip(c[x], c["q_over_p"]) if e1 * f <= x_max)
                          for _, c in runs[0].sample_curves if "q_over_p" in c and c.get(x))
                eps = 0.5 * top / (e / p)
                ax.plot([0, eps], [0, 0.5 * top], "k--", lw=1, label=f"slope E/P = {fmt(e / p)}")
        xl = {"kappa": f"kappa * {x}", "pressure^-2/3": f"{x} / (P / 100 kPa)^(2/3)"}.get(rescale, x)
        ax.set_xlabel(xl)
        ax.set_ylabel(y_label(y, yrescale))
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="upper left" if inset_text and y == ys[0] else "best")
    fig.suptitle(spec.get("title", spec["name"]), fontsize=10)
    src = save(fig, out_dir, spec["name"])
    what = ", ".join(y_label(y, yrescale) for y in ys)
    how = "mean over samples with a one-standard-deviation band (faint lines: the samples); a single sample as its curve"
    if any(stress_steps(r) for r in runs):
        how += ("; stress-increment (SIC) tests: each equilibrium state a point, q/P as stairs (the load held while "
                "the strain moved from the state before)")
    caption = (f"{spec.get('title', '')}. {what} against {xl}; {how}. "
               + "; ".join(f"{r.name}: {r.parameters()}, {r.count_text()}{end_text(r, x, ys, rescale, yrescale)}"
                           for r in runs) + "." + inset_text
               + (f" The small strains only: {xl} <= {fmt(x_max)}." if math.isfinite(x_max) else ""))
    return src, caption


def end_text(result, x, ys, rescale, yrescale):
    """The last state of a single curve (the end of an SEM path, q1; the last SIC equilibrium)."""
    if len(result.sample_curves) != 1:
        return ""
    curve = result.sample_curves[0][1]
    if x not in curve or not curve[x]:
        return ""
    xl = "kappa * " + x if rescale == "kappa" else x
    parts = [f"{xl} = {fmt(curve[x][-1] * x_factor(result, rescale))}"]
    for y in ys:
        if y in curve and curve[y]:
            yl = y_label(y, yrescale)
            parts.append(f"{yl} = {fmt(curve[y][-1] * y_factor(result, yrescale, y))}")
    return ", ends at " + ", ".join(parts)


def draw_inset(ax, spec, runs, inset_run, x, y, rescale, yrescale):
    """An inset of the small strains: eps_1 up to inset_margin (1.5) times the largest eps_1 of
    inset_run (the SEM path: regime I, where SEM and DEM coincide)."""
    curve = inset_run.sample_curves[0][1]
    if x not in curve or not curve[x]:
        return ""
    top = max(curve[x]) * x_factor(inset_run, rescale) * float(spec.get("inset_margin", 1.5))
    reach = max((max(c[x]) * x_factor(r, rescale) for r in runs for _, c in r.sample_curves if c.get(x)), default=0.0)
    if not top > 0 or top >= 0.7 * reach:  # no zoom to show: the path of inset_run spans the figure
        return ""
    sub = ax.inset_axes([0.50, 0.08, 0.46, 0.46])
    ymax = 0.0
    for i, r in enumerate(runs):
        draw_curves(sub, r, x, y, None, x_factor(r, rescale), COLORS[i % len(COLORS)], y_factor(r, yrescale, y))
        for _, c in r.sample_curves:
            if x in c and y in c:
                f = x_factor(r, rescale)
                ymax = max([ymax] + [v for u, v in zip(c[x], c[y]) if u * f <= top and math.isfinite(v)])
    sub.set_xlim(0.0, top)
    sub.set_ylim(0.0, 1.1 * ymax if ymax > 0 else 1.0)
    sub.tick_params(labelsize=6)
    sub.xaxis.get_offset_text().set_fontsize(6)
    sub.grid(alpha=0.3)
    sub.set_title(f"{x} <= {fmt(top)}", fontsize=7)
    ax.indicate_inset_zoom(sub, edgecolor="0.5")
    return f" Inset: the same curves for {x} <= {fmt(top)} (regime I and the end of the path of {inset_run.name})."


def per_sample_values(result, key):
    col = result.per_sample.get(key, [])
    names = result.per_sample.get("sample", [])
    return {str(n): v for n, v in zip(names, col) if isinstance(v, float) and math.isfinite(v)}


def histogram_figure(spec, results, out_dir):
    key = spec.get("key", "q1_over_p")
    runs = [results[r] for r in spec.get("runs", []) if r in results and per_sample_values(results[r], key)]
    if not runs:
        return None
    fig, ax = plt.subplots(figsize=(5.5, 3.8))
    for i, r in enumerate(runs):
        vals = list(per_sample_values(r, key).values())
        ax.hist(vals, bins=max(3, min(12, len(vals))), alpha=0.5, color=COLORS[i % len(COLORS)],
                label=f"N = {r.value('sample', 'n', '?')} ({len(vals)} samples)")
    ax.set_xlabel(key)
    ax.set_ylabel("samples")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    fig.suptitle(spec.get("title", spec["name"]), fontsize=10)
    src = save(fig, out_dir, spec["name"])
    stats = "; ".join(f"{r.name} ({r.parameters()}): mean {fmt(r.scalars.get(key, {}).get('mean'))}, "
                      f"std {fmt(r.scalars.get(key, {}).get('std'))} over {len(per_sample_values(r, key))} samples"
                      for r in runs)
    return src, f"{spec.get('title', '')}: histogram of {key} over the samples. {stats}."


def scatter_figure(spec, results, out_dir):
    xr = results.get(spec.get("x_run", ""))
    if not xr:
        return None
    xs = per_sample_values(xr, spec.get("x_key", "qu_over_p"))
    runs = [results[r] for r in spec.get("runs", []) if r in results]
    key = spec.get("key", "q1_over_p")
    pairs = [(r, [(xs[s], v) for s, v in per_sample_values(r, key).items() if s in xs]) for r in runs]
    pairs = [(r, p) for r, p in pairs if p]
    if not pairs:
        return None
    fig, ax = plt.subplots(figsize=(4.8, 4.2))
    lo = min(min(a, b) for _, p in pairs for a, b in p)
    hi = max(max(a, b) for _, p in pairs for a, b in p)
    ax.plot([lo, hi], [lo, hi], "k--", lw=0.8, label="y = x")
    for i, (r, p) in enumerate(pairs):
        ax.plot([a for a, _ in p], [b for _, b in p], "o", color=COLORS[i % len(COLORS)],
                label=f"{r.name} ({len(p)} samples)")
    ax.set_xlabel(f"{spec.get('x_key')} ({xr.name})")
    ax.set_ylabel(key)
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    fig.suptitle(spec.get("title", spec["name"]), fontsize=10)
    src = save(fig, out_dir, spec["name"])
    ratios = "; ".join(f"{r.name}: mean {key} / {spec.get('x_key')} = {fmt(sum(b / a for a, b in p) / len(p))} "
                       f"over {len(p)} samples" for r, p in pairs)
    return src, (f"{spec.get('title', '')}: {key} of each sample against its {spec.get('x_key')} "
                 f"({xr.parameters()}). {ratios}.")


def scaling_figure(spec, scalings, out_dir):
    data = scalings.get(spec.get("scaling", ""))
    if not data or not data.get("points"):
        return None
    pts = data["points"]
    fig, ax = plt.subplots(figsize=(5.2, 3.8))
    for i, (key, col) in enumerate((("q_over_p", "std_q_over_p"), ("eps_v", "std_eps_v"))):
        n = [p["n"] for p in pts]
        y = [p[col] for p in pts]
        ax.loglog(n, y, "o", color=COLORS[i], label=f"std {LABELS.get(key, key)}")
        fit = data.get(key, {})
        if fit.get("exponent") is not None and fit.get("prefactor") is not None:
            nn = [min(n), max(n)]
            ax.loglog(nn, [fit["prefactor"] * v ** fit["exponent"] for v in nn], "-", color=COLORS[i],
                      label=f"N^{fmt(fit['exponent'], 3)}"
                      + (f" +- {fmt(fit['exponent_error'], 2)}" if fit.get("exponent_error") is not None else ""))
    ax.set_xlabel("N (grains)")
    ax.set_ylabel("standard deviation over samples")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3, which="both")
    fig.suptitle(spec.get("title", spec["name"]), fontsize=10)
    src = save(fig, out_dir, spec["name"])
    fits = "; ".join(f"{k}: exponent {fmt(data.get(k, {}).get('exponent'), 3)} +- "
                     f"{fmt(data.get(k, {}).get('exponent_error'), 2)}" for k in ("q_over_p", "eps_v"))
    counts = ", ".join(f"N = {fmt(p['n'])}: {p['samples']} samples, eps_1 covered to {fmt(p.get('covered_eps_1'))}"
                       for p in pts)
    top = max((p.get("eps_1_max") or 0.02) for p in pts)
    steps = any(p.get("interpolation") == "stress steps" for p in pts)
    how = " (SIC curves: q read as stairs on the eps_1 grid)" if steps else ""
    return src, (f"{spec.get('title', '')}: standard deviations of q/P and eps_v averaged over the grid "
                 f"0 <= eps_1 <= {fmt(top)}{how}, fitted by a power law of N ({fits}; -1/2 for independent regions). "
                 f"{counts}.")


def scalar_rows(results):
    rows = []
    for r in results.values():
        for k in TABLE_KEYS:
            if k in r.scalars:
                v = r.scalars[k]
                rows.append([r.name, k, str(v.get("count", "")), fmt(v.get("mean")), fmt(v.get("std"))])
    return rows


def shown_fluctuations(results):
    # Only tests that cover a tenth of their interval or more (not the SEM paths on 0 <= eps_1 <= 0.02).
    return [r for r in results.values() if r.fluctuations and r.fluctuations.get("std_q_over_p") is not None
            and (r.fluctuations.get("covered_eps_1") or 0) >= 0.1 * (r.fluctuations.get("eps_1_max") or 0.02)]


def fluctuation_rows(results):
    rows = []
    for r in shown_fluctuations(results):
        f = r.fluctuations
        rows.append([r.name, fmt(f.get("n")), str(f.get("samples")), fmt(f.get("eps_1_max")),
                     fmt(f.get("covered_eps_1")), f.get("interpolation", "linear"),
                     fmt(f.get("std_q_over_p")), fmt(f.get("std_eps_v"))])
    return rows


def md_table(header, rows):
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return "\n".join(lines)


def html_table(header, rows):
    head = "".join(f"<th>{html.escape(h)}</th>" for h in header)
    body = "".join("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in row) + "</tr>" for row in rows)
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


STYLE = ("body{font-family:sans-serif;max-width:70em;margin:2em auto;padding:0 1em;color:#222}"
         "table{border-collapse:collapse;margin:1em 0;font-size:90%}td,th{border:1px solid #bbb;padding:2px 8px;"
         "text-align:right}th{background:#eee}td:first-child,td:nth-child(2){text-align:left}"
         "figure{margin:1.5em 0}img{max-width:100%}figcaption{font-size:90%;color:#444}")


def main(argv):
    if len(argv) != 2:
        print("usage: report.py DIR", file=sys.stderr)
        return 2
    root = argv[1]
    results = discover(root)
    scalings = {}
    for f in sorted(os.listdir(root)):
        data = read_json(os.path.join(root, f)) if f.endswith(".json") else None
        if isinstance(data, dict) and "points" in data and "q_over_p" in data:
            scalings[f[:-5]] = data
    if not results and not scalings:
        print(f"staircase report: error: no results in {root} (ensemble folders with ensemble.json, or run "
              f"folders with curve.csv and summary.json)", file=sys.stderr)
        return 2
    out_dir = os.path.join(root, "figures")
    os.makedirs(out_dir, exist_ok=True)
    plan = (read_json(os.path.join(root, "reproduce.json")) or {})
    specs = list(plan.get("plan_content", {}).get("figure", []))
    shown = {r for s in specs for r in s.get("runs", []) + [s.get("x_run", ""), s.get("slope_run", "")]}
    for name in sorted(results):  # results no figure of the plan shows: one figure each
        if name not in shown and results[name].sample_curves:
            specs.append({"name": "run-" + name.replace("/", "-").replace(".", "_"), "title": name, "runs": [name]})
    figures = []
    for spec in specs:
        kind = spec.get("kind", "curves")
        made = {"curves": curve_figure, "histogram": histogram_figure, "scatter": scatter_figure}.get(kind)
        fig = scaling_figure(spec, scalings, out_dir) if kind == "scaling" else (made(spec, results, out_dir) if made else None)
        if fig:
            figures.append((spec.get("study", ""), spec.get("title", spec["name"]), *fig))

    title = f"staircase report: {os.path.basename(os.path.abspath(root))}"
    intro = (f"{len(results)} result folders ({sum(r.ensemble for r in results.values())} ensembles)"
             + (f", scale `{plan['scale']}` of `staircase reproduce`, {fmt(plan.get('seconds'))} s of runs" if plan.get("scale") else ""))
    sc_header = ["result", "key", "count", "mean", "std"]
    fl_header = ["ensemble", "N", "samples", "eps_1 range", "eps_1 covered", "interpolation", "std q/P", "std eps_v"]
    fit_header = ["fit", "quantity", "exponent", "error", "prefactor", "points"]
    fit_rows = [[name, k, fmt(d[k].get("exponent"), 3), fmt(d[k].get("exponent_error"), 2), fmt(d[k].get("prefactor")),
                 str(d[k].get("points"))] for name, d in scalings.items() for k in ("q_over_p", "eps_v") if k in d]
    runs_header = ["result", "parameters", "samples"]
    runs_rows = [[r.name, r.parameters(), r.count_text()] for r in results.values()]

    md = [f"# {title}", "", intro + ".", "", "## Results", "", md_table(runs_header, runs_rows), ""]
    hp = [f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{html.escape(title)}</title>"
          f"<style>{STYLE}</style></head><body><h1>{html.escape(title)}</h1><p>{html.escape(intro)}.</p>",
          "<h2>Results</h2>", html_table(runs_header, runs_rows)]
    md += ["## Figures", ""]
    hp.append("<h2>Figures</h2>")
    for study, ftitle, src, caption in figures:
        head = f"Study {study}: {ftitle}" if study else ftitle
        md += [f"### {head}", "", f"![{ftitle}]({src})", "", caption, ""]
        hp.append(f"<figure><h3>{html.escape(head)}</h3><img src='{html.escape(src)}' alt='{html.escape(ftitle)}'>"
                  f"<figcaption>{html.escape(caption)}</figcaption></figure>")
    md += ["## Scalars (mean and standard deviation over samples)", "", md_table(sc_header, scalar_rows(results)), ""]
    hp += ["<h2>Scalars (mean and standard deviation over samples)</h2>", html_table(sc_header, scalar_rows(results))]
    if fluctuation_rows(results):
        tops = sorted({fmt(r.fluctuations.get("eps_1_max") or 0.02) for r in shown_fluctuations(results)})
        head = f"Fluctuations over 0 <= eps_1 <= {' or '.join(tops)}"
        md += [f"## {head}", "", md_table(fl_header, fluctuation_rows(results)), ""]
        hp += [f"<h2>{html.escape(head)}</h2>", html_table(fl_header, fluctuation_rows(results))]
    if fit_rows:
        md += ["## Fluctuation exponent (std = prefactor * N^exponent)", "", md_table(fit_header, fit_rows), ""]
        hp += ["<h2>Fluctuation exponent (std = prefactor * N^exponent)</h2>", html_table(fit_header, fit_rows)]
    hp.append("</body></html>")
    atomic_write(os.path.join(root, "report.md"), "\n".join(md) + "\n")
    atomic_write(os.path.join(root, "report.html"), "\n".join(hp) + "\n")
    print(f"staircase report: {len(figures)} figures, {os.path.join(root, 'report.md')} and "
          f"{os.path.join(root, 'report.html')}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))

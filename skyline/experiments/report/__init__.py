"""Assembly of the final report: every thesis table and figure, ours beside the thesis's.

The report opens with a summary (a table of contents and the headline results, ours
beside the thesis's, read from the tables by :func:`headline_table`), then has a section
per thesis chapter. Each table is read from
``results/tables/*.parquet`` (its title and thesis section from the Parquet metadata);
a column ``X_thesis`` is shown right after ``X``. Figures (PNG) are embedded in the HTML
as data URIs so ``index.html`` is a single self-contained file. Whatever the thesis has
but the run did not produce is listed as missing, by name.

The tables and figures themselves are built by the chapter modules, which the rules'
scripts call: :mod:`skyline.experiments.report.edges` (Tables 4.1-4.3, Figures 3.1-3.7, 4.1, 4.3,
4.5), :mod:`skyline.experiments.report.dcsi` (Figures 3.9, 4.2, 4.11),
:mod:`skyline.experiments.report.accuracy` (Tables 4.4-4.6, Figure 4.12),
:mod:`skyline.experiments.report.confidence` (Table 4.7, Table 5.1, Figures 5.1 / 5.2),
:mod:`skyline.experiments.report.partial` (Table 5.2, Figures 5.3 / 5.4),
:mod:`skyline.experiments.report.segment` (Tables 6.1-6.3) and
:mod:`skyline.experiments.report.geoloc` (Figures 7.2, 7.5). A table builder returns a
:class:`Table`; its thesis values come from :mod:`skyline.experiments.thesis`.
"""

from __future__ import annotations

import base64
import html
import os
import re
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from skyline.data.io import read_table, read_table_meta, write_table
from skyline.data.tables import cell_text, column_header, ordered_columns, table_markdown

CHAPTERS = {
    "3": "Chapter 3 - Proposed approaches: edge-based and edge-less skyline detection",
    "4": "Chapter 4 - Experimental analysis and fusion",
    "5": "Chapter 5 - Non-horizon and partial horizon detection",
    "6": "Chapter 6 - Sky segmentation: DCSI against semantic segmentation networks",
    "7": "Chapter 7 - Visual geo-localization by PSO against a DEM",
    "data": "Data sets",
}


@dataclass(frozen=True)
class Table:
    """A result table with the metadata :func:`skyline.data.io.write_table` stores beside it
    (what the table builders of ``skyline.experiments.report.*`` return)."""

    df: pd.DataFrame
    title: str
    thesis_section: str
    notes: str = ""

    def write(self, path):
        """Write the table with its metadata (:func:`skyline.data.io.write_table`).

        Parameters
        ----------
        path : str or Path
            The ``.parquet`` file.
        """
        write_table(
            self.df, path, title=self.title, thesis_section=self.thesis_section, notes=self.notes
        )


@dataclass(frozen=True)
class Item:
    """A thesis table or figure the report expects."""

    name: str  # e.g. "table_4_1" or "fig_3_1"
    chapter: str
    title: str


THESIS_TABLES = [
    Item("table_4_1", "4", "Importance of MSEE: average % edge reduction"),
    Item("table_4_2", "4", "% FP and % FN errors for various features"),
    Item("table_4_3", "4", "Edge-based approach: average absolute errors"),
    Item("table_4_4", "4", "Edge-less approach: average absolute errors"),
    Item("table_4_5", "4", "Edge-based (with classification) and edge-less approaches"),
    Item("table_4_6", "4", "Fusion of edge-based (no classification) and edge-less information"),
    Item("table_4_7", "4", "Verification accuracies of 1-D / 2-D Gaussian classifiers"),
    Item("table_6_1", "6", "Segmentation formulations on the test set"),
    Item("table_6_2", "6", "Segmentation improvement due to post-processing I"),
    Item("table_6_3", "6", "Segmentation improvement due to post-processing II"),
    Item("table_7_1", "7", "Vertical distance between true and projected skylines"),
    Item("table_7_2", "7", "Alignment error of the orientation angles (degrees)"),
]

THESIS_FIGURES = [
    Item("fig_3_1", "3", "Canny edges against MSEE edges"),
    Item("fig_3_3", "3", "Horizon (red) and non-horizon (blue) training key points"),
    Item("fig_3_6", "3", "Classified edges"),
    Item("fig_3_7", "3", "Nodal costs"),
    Item("fig_3_9", "3", "Edge-less detection: images, DCSI, mDCSI, detected skylines"),
    Item("fig_4_1", "4", "Mean % FP and % FN per feature"),
    Item("fig_4_2", "4", "SVM and CNN DCSIs"),
    Item("fig_4_11", "4", "Fusion results"),
    Item("fig_4_12", "4", "Error distribution on the Alpine data"),
    Item("fig_5_1", "5", "Path cost statistics of horizon and no-horizon images"),
    Item("fig_5_2", "5", "No-horizon detection examples"),
    Item("fig_5_3", "5", "Partial horizons: column means of the mDCSI"),
    Item("fig_5_4", "5", "Partial horizon detection examples"),
    Item("fig_6_3", "6", "Visual comparison of segmentation methods"),
    Item("fig_7_2", "7", "Rendered skyline over the DCSI after PSO"),
]

# Figures of our own (no thesis number, named ``fig_<chapter>_<what>``) and thesis-numbered
# figures the thesis does not list as such: their titles.
EXTRA_TITLES = {
    "fig_4_3": "Failure examples of Lie et al. (4.4)",
    "fig_4_5": "Failure examples of the edge-based nodal costs (4.4)",
    "fig_7_5": "Geo-localization failures (7.5)",
    "fig_4_verification": "Verification: good and faulty paths in the (mean, std) plane with the "
    "decision boundaries",
    "fig_4_real_failures": "Real photos: the worst failures of the context-aware detector (grouped "
    "cross-validation)",
    "fig_4_real_errors": "Real photos: error distributions of the context-aware detector and the "
    "shipped thesis method",
    "fig_7_pso_convergence": "PSO convergence: best fitness per iteration",
    "fig_6_fcn8s_training": "FCN-8s training curve (from scratch)",
    "fig_6_fcn32s_training": "FCN-32s training curve (from scratch)",
    "fig_6_fcn16s_training": "FCN-16s training curve (from scratch)",
    "fig_6_segnet_training": "SegNet training curve (from scratch)",
    "fig_data_synth_gallery": "Synthetic presets beside the real photos",
}

# Tables of our own: chapter by name prefix.
PREFIX_CHAPTERS = {
    "segment_": "6",
    "synth_": "data",
    "geoloc_": "7",
    "verify_": "5",
    "detect_": "4",
}
# A figure's chapter is in its name: fig_<chapter>_<number>_<what> or fig_<chapter>_<what>.
_FIG_CHAPTER = re.compile(r"^fig_(\d+|data)_")

_NUM = re.compile(r"(\d+)_(\d+)")


def _chapter_of(name, meta_section=""):
    m = _FIG_CHAPTER.match(name)
    if m and m.group(1) in CHAPTERS:
        return m.group(1)
    for prefix, chapter in PREFIX_CHAPTERS.items():
        if name.startswith(prefix):
            return chapter
    if meta_section:
        head = str(meta_section).split(".")[0].strip()
        if head in CHAPTERS:
            return head
    m = _NUM.search(name)
    if m and m.group(1) in CHAPTERS:
        return m.group(1)
    return "data"


def _figure_key(path):
    """``fig_4_11`` for ``fig_4_11_fusion.png`` (also ``figure_4_11.png``, ``fig4_11.png``); None
    for a figure of our own (``fig_7_pso_convergence.png``)."""
    m = re.match(r"^(?:fig|figure)_?(\d+)_(\d+)(?!\d)", Path(path).stem)
    return f"fig_{m.group(1)}_{m.group(2)}" if m else None


def table_html(df):
    """A table as an HTML ``<table>``, the thesis's columns shaded (class ``thesis``).

    Parameters
    ----------
    df : pandas.DataFrame

    Returns
    -------
    str
    """
    cols = ordered_columns(df)
    shade = {c: "thesis" if c.endswith("_thesis") else "" for c in cols}
    head = "".join(f'<th class="{shade[c]}">{html.escape(column_header(c, df))}</th>' for c in cols)
    body = []
    for rec in df[cols].itertuples(index=False):
        cells = "".join(
            f'<td class="{shade[c]}">{html.escape(cell_text(v))}</td>' for c, v in zip(cols, rec)
        )
        body.append(f"<tr>{cells}</tr>")
    return f"<table><thead><tr>{head}</tr></thead><tbody>{''.join(body)}</tbody></table>"


def collect(tables_dir, figures_dir, extra_tables=(), extra_figures=()):
    """Find the produced tables and figures, grouped by chapter, and what is missing.

    The tables and figures are those of ``extra_tables`` / ``extra_figures`` and every
    ``*.parquet`` / ``*.png`` of ``tables_dir`` / ``figures_dir``; a folder of ``None``
    adds nothing (the workflow passes exactly the rules' outputs, so that a stale file
    left in ``results/`` never enters the report).

    Returns ``(sections, missing)`` where ``sections`` maps chapter -> list of
    ``("table", name, title, notes, df)`` / ``("figure", name, title, path)`` and
    ``missing`` lists ``(chapter, name, title)`` of expected items not produced.

    Parameters
    ----------
    tables_dir, figures_dir : str or Path or None
    extra_tables, extra_figures : sequence of str or Path
        The rules' own outputs.

    Returns
    -------
    sections : dict
    missing : list of tuple
    """
    found_tables = set(Path(tables_dir).glob("*.parquet")) if tables_dir is not None else set()
    found_figures = set(Path(figures_dir).glob("*.png")) if figures_dir is not None else set()
    table_paths = sorted(set(Path(p) for p in extra_tables) | found_tables)
    figure_paths = sorted(set(Path(p) for p in extra_figures) | found_figures)
    sections = {k: [] for k in CHAPTERS}
    have_tables, have_figures = set(), set()
    expected_titles = {i.name: i.title for i in THESIS_TABLES + THESIS_FIGURES}
    for p in table_paths:
        if not p.exists():
            continue
        meta = read_table_meta(p)
        name = p.stem
        have_tables.add(name)
        chapter = _chapter_of(name, meta.get("thesis_section", ""))
        title = meta.get("title") or expected_titles.get(name, name)
        sections[chapter].append(("table", name, title, meta.get("notes", ""), read_table(p)))
    for p in figure_paths:
        if not p.exists():
            continue
        key = _figure_key(p)
        if key:
            have_figures.add(key)
        chapter = _chapter_of(p.stem)
        title = (
            expected_titles.get(key)
            or EXTRA_TITLES.get(key)
            or EXTRA_TITLES.get(p.stem)
            or p.stem.replace("_", " ")
        )
        sections[chapter].append(("figure", p.stem, title, p))
    missing = [(i.chapter, i.name, i.title) for i in THESIS_TABLES if i.name not in have_tables]
    missing += [(i.chapter, i.name, i.title) for i in THESIS_FIGURES if i.name not in have_figures]
    for items in sections.values():
        items.sort(key=lambda it: (it[0] != "table", _sort_key(it[1])))
    return sections, missing


# --------------------------------------------------------------------------- summary
#: Columns of :func:`headline_table`.
HEADLINE_COLUMNS = ["result", "table", "approach", "approach_thesis", "value", "value_thesis"]


def _num(v):
    """A cell as a float (NaN for what is not a number)."""
    try:
        return float(v)
    except (TypeError, ValueError):
        return float("nan")


def _text(v):
    """A label cell as text ("" for a missing one)."""
    return "" if v is None or (isinstance(v, float) and v != v) else str(v)


def _headline(result, table, approach, value, approach_thesis="", value_thesis=float("nan")):
    return {
        "result": result,
        "table": table,
        "approach": _text(approach),
        "approach_thesis": _text(approach_thesis),
        "value": _num(value),
        "value_thesis": _num(value_thesis),
    }


def _best(df, table, result, col, label, rows=None, lower=True):
    """One headline: our best of ``col`` over ``rows`` (a mask of ``df``) beside the thesis's
    best of ``col_thesis``, each with the ``label`` of its row ("" where a side has no value)."""
    sub = df if rows is None else df[rows]
    if col not in sub.columns or label not in sub.columns or not len(sub):
        return []

    def pick(c):
        v = pd.to_numeric(sub[c], errors="coerce") if c in sub.columns else pd.Series(dtype=float)
        if not v.notna().any():
            return "", float("nan")
        i = v.idxmin() if lower else v.idxmax()
        return sub.loc[i, label], v[i]

    (approach, value), (approach_t, value_t) = pick(col), pick(f"{col}_thesis")
    return [_headline(result, table, approach, value, approach_t, value_t)]


def _each(
    df, table, result, col, label=None, rows=None, thesis_label=None, scale=1.0, same_approach=True
):
    """A headline per row of ``df`` (``rows``: a mask): ours ``col``, the thesis's
    ``col_thesis``; ``result`` makes the row's text from the row. The thesis's approach is
    its ``thesis_label``, else ours where the thesis has a value (``same_approach``)."""
    sub = df if rows is None else df[rows]
    if col not in sub.columns:
        return []
    out = []
    for _, r in sub.iterrows():
        approach = r[label] if label in sub.columns else ""
        value_t = _num(r.get(f"{col}_thesis")) * scale
        if thesis_label in sub.columns:
            approach_t = r[thesis_label]
        else:
            approach_t = approach if same_approach and value_t == value_t else ""
        out.append(_headline(result(r), table, approach, _num(r[col]) * scale, approach_t, value_t))
    return out


def _has(df, *cols):
    return all(c in df.columns for c in cols)


def _datasets(df, suffix):
    """The data sets of the column groups ``{ds}_{suffix}`` of ``df``, in order: those with
    a thesis column if any has one, else all."""
    found = [
        c[: -len(suffix) - 1] for c in df.columns if c.endswith(f"_{suffix}") and c != f"_{suffix}"
    ]
    paired = [ds for ds in found if f"{ds}_{suffix}_thesis" in df.columns]
    return paired or found


def _contains(df, col, text):
    return (
        df[col].astype(str).str.contains(text, regex=False)
        if col in df.columns
        else pd.Series(False, df.index)
    )


def _h_4_1(df):
    return _each(
        df,
        "table_4_1",
        lambda r: f"MSEE, {r.get('dataset', '')}: edges removed against Canny (%)",
        "reduction_pct",
    )


def _h_4_3(df):
    return [
        h
        for ds in _datasets(df, "mean")
        for h in _best(
            df,
            "table_4_3",
            f"Edge-based (nodal costs), {ds}: best mean error (px)",
            f"{ds}_mean",
            "nodal_cost",
        )
    ]


def _h_4_4(df):
    rows = _contains(df, "method", "dcsi")
    return [
        h
        for ds in _datasets(df, "mu")
        for h in _best(
            df,
            "table_4_4",
            f"Edge-less (DCSI / mDCSI), {ds}: best mean error (px)",
            f"{ds}_mu",
            "approach",
            rows,
        )
    ]


def _h_4_6(df):
    rows = _contains(df, "method", "+")
    return [
        h
        for ds in _datasets(df, "mu")
        for h in _best(
            df,
            "table_4_6",
            f"Fusion (DCSI + edges), {ds}: best mean error (px)",
            f"{ds}_mu",
            "approach",
            rows,
        )
    ]


_FIGURE_4_12_MEASURES = {
    "share_subpixel_pct": "images with a sub-pixel error (%)",
    "share_below_5px_pct": "images with an error under 5 px (%)",
}


def _h_4_12(df):
    if not _has(df, "measure"):
        return []
    rows = df["measure"].isin(list(_FIGURE_4_12_MEASURES))
    return _each(
        df,
        "figure_4_12",
        lambda r: f"Fusion, error distribution: {_FIGURE_4_12_MEASURES[r['measure']]}",
        "value",
        rows=rows,
        same_approach=False,
    )


def _h_4_7(df):
    if not _has(df, "TP", "TN"):
        return []
    df = df.assign(
        tp_tn=(pd.to_numeric(df["TP"], errors="coerce") + pd.to_numeric(df["TN"], errors="coerce"))
        / 2
    )
    if _has(df, "TP_thesis", "TN_thesis"):
        df = df.assign(
            tp_tn_thesis=(
                pd.to_numeric(df["TP_thesis"], errors="coerce")
                + pd.to_numeric(df["TN_thesis"], errors="coerce")
            )
            / 2
        )
    return _best(
        df,
        "table_4_7",
        "Verification of the paths: best mean of the TP and TN rates (%)",
        "tp_tn",
        "classifier",
        lower=False,
    )


def _h_5_1(df):
    return _best(
        df,
        "table_5_1",
        "Images without a horizon rejected: best verifier (%)",
        "no_horizon_rejected_pct",
        "classifier",
        lower=False,
    )


def _h_5_2(df):
    rows = df["found_pct_thesis"].notna() if _has(df, "found_pct_thesis") else None
    return _each(
        df, "table_5_2", lambda r: "Partial horizons found (%)", "found_pct", "approach", rows
    )


def _segmentation(table, where):
    def headlines(df):
        if not _has(df, "method"):
            return []
        rows = df["method"] == "dcsi"
        if _has(df, "postprocessing"):
            rows &= df["postprocessing"] == "raw"
        return _each(
            df,
            table,
            lambda r: f"Sky segmentation{where}, {r.get('dataset', '')}: accuracy of the DCSI",
            "accuracy",
            "method",
            rows,
            thesis_label="thesis_approach",
        )

    return headlines


def _geoloc_rows(df, real):
    if not _has(df, "mean_thesis"):
        return None
    rows = df["mean_thesis"].notna()
    if real:
        rows &= (df["search"] == "window") if _has(df, "search") else False
        if _has(df, "photos"):
            rows &= df["photos"] == "all photos"
    return rows


def _h_7_1(table, real=False):
    where = " on real photos (thesis window)" if real else ""

    def headlines(df):
        rows = _geoloc_rows(df, real)
        if rows is None:
            return []
        return _each(
            df,
            table,
            lambda r: (
                f"Geo-localization{where}, {r.get('dataset', '')}: vertical distance "
                "between the skylines, mean (px)"
            ),
            "mean",
            "search" if real else "method",
            rows,
            same_approach=not real,
        )

    return headlines


def _h_7_2(table, real=False):
    where = " on real photos (thesis window)" if real else ""

    def headlines(df):
        rows = _geoloc_rows(df, real)
        if rows is None or not _has(df, "angle"):
            return []

        def result(r):
            angle = r["angle"] + (f" ({r['thesis_angle']})" if _text(r.get("thesis_angle")) else "")
            return f"Geo-localization{where}, {r.get('dataset', '')}: {angle} error, mean (deg)"

        return _each(
            df, table, result, "mean", "search" if real else "method", rows, same_approach=not real
        )

    return headlines


def _h_context(df):
    if not _has(df, "method", "dataset"):
        return []
    rows = _contains(df, "method", "ctx+") & ~_contains(df, "method", "(")
    out = []
    for _, g in df[rows].groupby("dataset", sort=False):
        for col, what, scale in (
            ("mean_px", "mean error (px)", 1.0),
            ("share_5px", "images within 5 px (%)", 100.0),
        ):
            out += _each(
                g,
                "table_context_cv",
                lambda r, what=what: (
                    f"Context-aware detector on real photos (grouped CV), {r['dataset']}: {what}"
                ),
                col,
                "method",
                scale=scale,
            )
    return out


#: Table -> the builder of its headlines (a frame -> a list of rows), in report order.
HEADLINES = {
    "table_4_1": _h_4_1,
    "table_4_3": _h_4_3,
    "table_4_4": _h_4_4,
    "table_4_6": _h_4_6,
    "figure_4_12": _h_4_12,
    "table_4_7": _h_4_7,
    "table_context_cv": _h_context,
    "table_5_1": _h_5_1,
    "table_5_2": _h_5_2,
    "table_6_1": _segmentation("table_6_1", ""),
    "table_6_1_real": _segmentation("table_6_1_real", " on real photos"),
    "table_7_1": _h_7_1("table_7_1"),
    "table_7_2": _h_7_2("table_7_2"),
    "table_7_1_real": _h_7_1("table_7_1_real", real=True),
    "table_7_2_real": _h_7_2("table_7_2_real", real=True),
}

#: How the rows of the headline table are chosen (shown above it in the report).
HEADLINE_NOTE = (
    "One row per headline figure, computed from the table it names (a table this run did not "
    "produce has no row). A *best* row sets our best approach of that table beside the "
    "thesis's best, each named; the other rows compare the same approach. Verification: the "
    "mean of the TP and TN rates of Table 4.7. A blank thesis cell: the thesis gives no value."
)


def headline_table(tables):
    """The headline results of a run, ours beside the thesis's: one row per figure, read
    from the result tables (never typed in).

    The rows, in report order (each only when its table and columns exist): the MSEE's
    edge reduction (Table 4.1); the best mean error of the edge-based nodal costs (Table
    4.3), of the edge-less DCSI / mDCSI approaches (Table 4.4) and of the fusions (Table
    4.6), per data set with thesis values; the fusion's shares of sub-pixel and under-5-px
    errors (Figure 4.12); the best verifier by the mean of its TP and TN rates (Table 4.7);
    the context-aware detector's mean error and share within 5 px per real data set
    (``table_context_cv``, no thesis value); the best rejection of horizon-less images
    (Table 5.1) and the partial horizons found (Table 5.2); the DCSI's segmentation
    accuracy (Table 6.1, ``table_6_1_real`` raw); the geo-localization's vertical distance
    and orientation errors of the rows with thesis values (Tables 7.1 / 7.2; on real
    photos the thesis-window search over all photos of ``table_7_1_real`` /
    ``table_7_2_real``).

    Parameters
    ----------
    tables : str or Path or mapping or sequence
        A folder of ``*.parquet`` tables, a sequence of table files (a missing file is
        left out), or a mapping table name (``"table_4_4"``) -> pandas.DataFrame.

    Returns
    -------
    pandas.DataFrame
        Columns :data:`HEADLINE_COLUMNS`: ``result`` (what the figure is, with its unit),
        ``table`` (where it comes from), ``approach`` / ``approach_thesis`` (the row it was
        read from: for a *best* row each side's best; "" where a side has none), ``value``
        / ``value_thesis`` (ours, the thesis's; NaN where the thesis gives none).
    """
    if isinstance(tables, (str, os.PathLike)):
        tables = sorted(Path(tables).glob("*.parquet"))
    if not hasattr(tables, "items"):
        tables = {Path(p).stem: read_table(p) for p in tables if Path(p).exists()}
    rows = []
    for name, build in HEADLINES.items():
        df = tables.get(name)
        if df is not None and len(df):
            rows += build(df.reset_index(drop=True))
    return pd.DataFrame(rows, columns=HEADLINE_COLUMNS)


def _anchor(chapter):
    """The id of a chapter's section (links of the table of contents)."""
    return f"section-{chapter}"


def _sort_key(name):
    m = _NUM.search(name)
    return (int(m.group(1)), int(m.group(2)), name) if m else (99, 99, name)


def _data_uri(path):
    return "data:image/png;base64," + base64.b64encode(Path(path).read_bytes()).decode()


_CSS = """
body{font-family:system-ui,sans-serif;max-width:1200px;margin:2em auto;padding:0 1em;color:#222}
table{border-collapse:collapse;margin:0.5em 0 1.5em;font-size:0.9em}
th,td{border:1px solid #ccc;padding:3px 8px;text-align:right}
th{background:#f0f0f0} td:first-child,th:first-child{text-align:left}
.thesis{background:#fff6e0;color:#555} img{max-width:100%;border:1px solid #ddd}
.missing{color:#a00} .notes{color:#555;font-size:0.9em}
"""


#: Where the report sends its reader for run times (kept out of the report, see speed_markdown).
SPEED_NOTE = (
    "Run times are in results/benchmarks/report/speed.md: wall-clock seconds differ "
    "from run to run, and this report is byte-identical for the same config and seed."
)


def speed_markdown(paths, title):
    """The run-time page of the report (``results/benchmarks/report/speed.md``): every
    timing table of ``paths`` (:func:`skyline.data.io.write_timings`, with its stored title),
    in the given order. Wall-clock figures differ from run to run, which is why they are
    not in the report itself.

    Parameters
    ----------
    paths : sequence of str or Path
        Timing tables.
    title : str
        The report's title.

    Returns
    -------
    str
        The Markdown page.
    """
    md = [
        f"# {title}: run times",
        "",
        "Wall-clock seconds measured by this run (they differ from run to run). Snakemake's "
        "benchmark file of every job is in results/benchmarks/RULE/.",
        "",
    ]
    for path in paths:
        meta = read_table_meta(path)
        md += [f"## {Path(path).stem}: {meta.get('title') or ''}".rstrip(": "), ""]
        if meta.get("notes"):
            md += [f"_{meta['notes']}_", ""]
        md += [table_markdown(read_table(path)), ""]
    return "\n".join(md)


def render(sections, missing, title, skipped=None, md_dir=None, headline=None):
    """The self-contained HTML report and its Markdown twin, as ``(markdown, html)``.

    The report opens with a summary: a table of contents linking to every section
    present and the headline results (:func:`headline_table`), then a section per
    chapter. ``md_dir`` is the folder the Markdown file will live in (figure links are
    made relative to it).

    Parameters
    ----------
    sections, missing
        Of :func:`collect`.
    title : str
    skipped : pandas.DataFrame, optional
        Inputs skipped by ``on_bad_input: skip`` (``dataset``, ``path``, ``reason``).
    md_dir : str or Path, optional
    headline : pandas.DataFrame, optional
        The headline table; by default :func:`headline_table` of the sections' tables.

    Returns
    -------
    markdown, html : str
    """
    skipped = (
        skipped if skipped is not None else pd.DataFrame(columns=["dataset", "path", "reason"])
    )
    if headline is None:
        headline = headline_table(
            {it[1]: it[4] for items in sections.values() for it in items if it[0] == "table"}
        )
    order = ["data"] + [k for k in CHAPTERS if k != "data"]
    present = [k for k in order if sections.get(k) or any(m[0] == k for m in missing)]
    md = [
        f"# {title}",
        "",
        "Every table is recomputed by the pipeline; where the thesis gives a value it is "
        "shown beside ours as `(thesis)`. " + SPEED_NOTE,
        "",
    ]
    h = [
        f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{html.escape(title)}</title>"
        f"<style>{_CSS}</style></head><body><h1>{html.escape(title)}</h1>",
        "<p>Every table is recomputed by the pipeline; where the thesis gives a value it is "
        f"shown beside ours, shaded, as <i>(thesis)</i>. {html.escape(SPEED_NOTE)}</p>",
    ]
    # ------------------------------------------------------------ summary
    toc = [("headline-results", "Headline results")] + [(_anchor(k), CHAPTERS[k]) for k in present]
    if len(skipped):
        toc.append(("skipped-inputs", "Skipped inputs"))
    md += ['<a id="summary"></a>', "", "## Summary", "", "### Contents", ""]
    md += [f"- [{text}](#{ref})" for ref, text in toc] + [""]
    md += [
        '<a id="headline-results"></a>',
        "",
        "### Headline results",
        "",
        f"_{HEADLINE_NOTE}_",
        "",
    ]
    h.append(
        "<h2 id='summary'>Summary</h2><h3>Contents</h3><ul class='toc'>"
        + "".join(f"<li><a href='#{ref}'>{html.escape(text)}</a></li>" for ref, text in toc)
        + "</ul>"
    )
    h.append(
        "<h3 id='headline-results'>Headline results</h3><p "
        f"class='notes'>{html.escape(HEADLINE_NOTE)}</p>"
    )
    if len(headline):
        md += [table_markdown(headline), ""]
        h.append(table_html(headline))
    else:
        md += ["No headline result: this run produced none of their tables.", ""]
        h.append("<p>No headline result: this run produced none of their tables.</p>")
    # ------------------------------------------------------------ chapters
    for chapter in present:
        items = sections.get(chapter, [])
        miss = [m for m in missing if m[0] == chapter]
        md += [f'<a id="{_anchor(chapter)}"></a>', "", f"## {CHAPTERS[chapter]}", ""]
        h.append(f"<h2 id='{_anchor(chapter)}'>{html.escape(CHAPTERS[chapter])}</h2>")
        for it in items:
            if it[0] == "table":
                _, name, ttl, notes, df = it
                md += [f"### {name}: {ttl}", ""]
                if notes:
                    md += [f"_{notes}_", ""]
                md += [table_markdown(df), ""]
                h.append(f"<h3>{html.escape(name)}: {html.escape(ttl)}</h3>")
                if notes:
                    h.append(f"<p class='notes'>{html.escape(notes)}</p>")
                h.append(table_html(df))
            else:
                _, name, ttl, path = it
                rel = (
                    Path(os.path.relpath(Path(path).resolve(), Path(md_dir).resolve()))
                    if md_dir
                    else Path(path)
                )
                md += [f"### {name}: {ttl}", "", f"![{name}]({rel.as_posix()})", ""]
                h.append(
                    f"<h3>{html.escape(name)}: {html.escape(ttl)}</h3>"
                    f"<img alt='{html.escape(name)}' src='{_data_uri(path)}'>"
                )
        if miss:
            md += (
                ["**Not produced by this run:**", ""] + [f"- `{n}`: {t}" for _, n, t in miss] + [""]
            )
            h.append(
                "<p class='missing'><b>Not produced by this run:</b></p><ul class='missing'>"
                + "".join(
                    f"<li><code>{html.escape(n)}</code>: {html.escape(t)}</li>" for _, n, t in miss
                )
                + "</ul>"
            )
    if len(skipped):
        md += [
            '<a id="skipped-inputs"></a>',
            "",
            "## Skipped inputs",
            "",
            table_markdown(skipped),
            "",
        ]
        h.append("<h2 id='skipped-inputs'>Skipped inputs</h2>" + table_html(skipped))
    h.append("</body></html>")
    return "\n".join(md), "\n".join(h)

import numpy as np
import pandas as pd

from skyline.data.io import write_table
from skyline.experiments.report import (
    CHAPTERS,
    HEADLINE_COLUMNS,
    THESIS_TABLES,
    collect,
    headline_table,
    ordered_columns,
    render,
)


def _png(path):
    import cv2

    path.parent.mkdir(parents=True, exist_ok=True)
    cv2.imwrite(str(path), np.zeros((4, 4, 3), np.uint8))


def test_report_places_thesis_values_and_lists_missing(tmp_path):
    tables, figures = tmp_path / "tables", tmp_path / "figures"
    write_table(
        pd.DataFrame({"dataset": ["basalt"], "reduction": [61.0], "reduction_thesis": [66.37]}),
        tables / "table_4_1.parquet",
        title="Importance of MSEE",
        thesis_section="4.2.1",
    )
    _png(figures / "fig_3_1_msee_edges.png")
    _png(figures / "fig_6_fcn8s_training.png")  # figures of our own: fig_<chapter>_<what>
    _png(figures / "fig_data_synth_gallery.png")
    sections, missing = collect(tables, figures)
    names = {m[1] for m in missing}
    assert "table_4_1" not in names and "fig_3_1" not in names
    assert "table_4_2" in names and "table_7_2" in names
    assert len(names) == len(THESIS_TABLES) + 15 - 2
    md, html = render(sections, missing, "T", md_dir=tmp_path / "report")
    assert "| dataset | reduction (ours) | reduction (thesis) |" in md
    assert "| basalt | 61 | 66.37 |" in md
    assert "`table_4_2`" in md
    assert "data:image/png;base64," in html and "table_4_2" in html
    assert "](../figures/fig_3_1_msee_edges.png)" in md
    # a figure's chapter is in its name; ours get their titles, and are not thesis figures
    assert [it[1] for it in sections["3"]] == ["fig_3_1_msee_edges"]
    assert [it[2] for it in sections["6"]] == ["FCN-8s training curve (from scratch)"]
    assert [it[1] for it in sections["data"]] == ["fig_data_synth_gallery"]


def test_ordered_columns_pairs_thesis():
    df = pd.DataFrame(columns=["m", "a_thesis", "b", "a", "b_thesis"])
    assert ordered_columns(df) == ["m", "b", "b_thesis", "a", "a_thesis"]


def test_report_of_listed_files_only(tmp_path):
    tables, figures = tmp_path / "tables", tmp_path / "figures"
    write_table(
        pd.DataFrame({"a": [1.0]}), tables / "table_4_1.parquet", title="t", thesis_section="4.2.1"
    )
    write_table(
        pd.DataFrame({"a": [1.0]}),
        tables / "table_4_2.parquet",
        title="stale",
        thesis_section="4.2.2",
    )
    _png(figures / "fig_3_1_msee_edges.png")
    _png(figures / "figure_3_1.png")  # left from a run before the renaming
    sections, missing = collect(
        None, None, [tables / "table_4_1.parquet"], [figures / "fig_3_1_msee_edges.png"]
    )
    names = [it[1] for items in sections.values() for it in items]
    assert sorted(names) == ["fig_3_1_msee_edges", "table_4_1"]
    assert "table_4_2" in {m[1] for m in missing}


# --------------------------------------------------------------------------- summary
def _headline_tables(tables):
    """Small result tables in the shape of the workflow's, written to ``tables``."""
    frames = {
        "table_4_3": pd.DataFrame(
            {
                "nodal_cost": ["Lie", "Edges", "Scores"],
                "basalt_mean": [3.0, 0.7, 0.9],
                "basalt_mean_thesis": [5.55, 0.58, 0.41],
                "web_mean": [2.0, 0.6, 0.5],
                "web_mean_thesis": [9.15, 0.87, 0.97],
                "alps5_mean": [9.0, 8.0, 7.0],
            }
        ),
        "table_4_4": pd.DataFrame(
            {
                "approach": ["Lie et al. [3]", "SVM-mDCSI", "CNN-mDCSI"],
                "method": ["lie", "svm-mdcsi", "cnn-mdcsi"],
                "web_mu": [0.1, 1.5, 1.2],
                "web_mu_thesis": [9.15, 1.28, 1.41],
            }
        ),
        "table_4_6": pd.DataFrame(
            {
                "approach": ["SIFT+HOG Edges", "SVM-DCSI+G_r", "SVM-DCSI+Canny Edges"],
                "method": ["cls_edges", "svm-dcsi+gr", "svm-dcsi+canny"],
                "web_mu": [0.2, 0.9, 0.6],
                "web_mu_thesis": [0.87, 4.86, 0.78],
            }
        ),
        "table_4_7": pd.DataFrame(
            {
                "classifier": ["1D", "2D"],
                "TP": [90.0, 80.0],
                "TP_thesis": [92.42, 89.39],
                "TN": [50.0, 70.0],
                "TN_thesis": [50.75, 82.09],
            }
        ),
        "table_6_1": pd.DataFrame(
            {
                "dataset": ["alps", "alps", "(thesis only)"],
                "method": ["dcsi", "fcn8s", "-"],
                "thesis_approach": ["Horizon-DCSI-CH1", "FCN8s-Pascal-CH1", "FCN8s-Pascal"],
                "accuracy": [0.91, 0.70, float("nan")],
                "accuracy_thesis": [0.8756, 0.9285, 0.9083],
            }
        ),
        "table_7_1": pd.DataFrame(
            {
                "dataset": ["geoloc", "geoloc"],
                "method": ["svm-dcsi", "oracle"],
                "mean": [7.5, 5.2],
                "mean_thesis": [10.27, float("nan")],
            }
        ),
        "table_7_2": pd.DataFrame(
            {
                "dataset": ["geoloc"] * 3,
                "method": ["svm-dcsi"] * 3,
                "angle": ["yaw", "pitch", "roll"],
                "thesis_angle": ["X-angle", "Y-angle", "Z-angle"],
                "mean": [10.4, 0.83, 2.8],
                "mean_thesis": [1.43, 3.32, 0.86],
            }
        ),
        "table_context_cv": pd.DataFrame(
            {
                "dataset": ["ch1", "ch1"],
                "method": ["cnn-dcsi+msee", "ctx+cnn-dcsi+msee"],
                "mean_px": [30.0, 8.2],
                "share_5px": [0.6, 0.82],
            }
        ),
    }
    for name, df in frames.items():
        write_table(
            df, tables / f"{name}.parquet", title=name, thesis_section=name[6:].replace("_", ".")
        )
    return frames


def _row(head, table, text):
    rows = head[(head["table"] == table) & head["result"].str.contains(text, regex=False)]
    assert len(rows) == 1, (table, text, head)
    return rows.iloc[0]


def test_headline_values_are_the_source_tables_values(tmp_path):
    frames = _headline_tables(tmp_path / "tables")
    head = headline_table(tmp_path / "tables")
    assert list(head.columns) == HEADLINE_COLUMNS
    # best rows: our best beside the thesis's best, each with its row's label
    t = frames["table_4_3"]
    for ds in ("basalt", "web"):
        r = _row(head, "table_4_3", f", {ds}:")
        assert (
            r["value"] == t[f"{ds}_mean"].min()
            and r["value_thesis"] == t[f"{ds}_mean_thesis"].min()
        )
        assert r["approach"] == t.loc[t[f"{ds}_mean"].idxmin(), "nodal_cost"]
        assert r["approach_thesis"] == t.loc[t[f"{ds}_mean_thesis"].idxmin(), "nodal_cost"]
    assert not head["result"].str.contains("alps5").any()  # no thesis column: not a headline
    r = _row(head, "table_4_4", "web")  # edge-less rows only (not Lie et al.)
    assert (r["approach"], r["value"], r["approach_thesis"], r["value_thesis"]) == (
        "CNN-mDCSI",
        1.2,
        "SVM-mDCSI",
        1.28,
    )
    r = _row(head, "table_4_6", "web")  # fusion rows only
    assert (r["approach"], r["value"], r["approach_thesis"], r["value_thesis"]) == (
        "SVM-DCSI+Canny Edges",
        0.6,
        "SVM-DCSI+Canny Edges",
        0.78,
    )
    r = _row(head, "table_4_7", "TP and TN")
    assert (r["approach"], r["value"]) == ("2D", 75.0)
    assert r["approach_thesis"] == "2D" and abs(r["value_thesis"] - (89.39 + 82.09) / 2) < 1e-12
    # fixed rows: the same approach on both sides
    r = _row(head, "table_6_1", "DCSI")
    assert (r["approach"], r["approach_thesis"], r["value"], r["value_thesis"]) == (
        "dcsi",
        "Horizon-DCSI-CH1",
        0.91,
        0.8756,
    )
    r = _row(head, "table_7_1", "vertical distance")  # the row with thesis values
    assert (r["approach"], r["value"], r["value_thesis"]) == ("svm-dcsi", 7.5, 10.27)
    t = frames["table_7_2"]
    for angle, ours, theirs in zip(t["angle"], t["mean"], t["mean_thesis"]):
        r = _row(head, "table_7_2", f"{angle} (")
        assert (r["value"], r["value_thesis"]) == (ours, theirs)
    r = _row(head, "table_context_cv", "mean error")  # ours only: no thesis value
    assert (r["approach"], r["value"], r["approach_thesis"]) == ("ctx+cnn-dcsi+msee", 8.2, "")
    assert np.isnan(r["value_thesis"])
    assert _row(head, "table_context_cv", "within 5 px")["value"] == 82.0
    # report order, whatever the order the tables come in
    tables = dict(reversed(list(frames.items())))
    pd.testing.assert_frame_equal(headline_table(tables), head)
    assert list(dict.fromkeys(head["table"])) == [
        "table_4_3",
        "table_4_4",
        "table_4_6",
        "table_4_7",
        "table_context_cv",
        "table_6_1",
        "table_7_1",
        "table_7_2",
    ]


def test_headline_leaves_out_missing_tables_and_columns(tmp_path):
    frames = _headline_tables(tmp_path / "tables")
    (tmp_path / "tables" / "table_4_4.parquet").unlink()
    write_table(
        frames["table_6_1"].drop(columns=["accuracy", "accuracy_thesis"]),
        tmp_path / "tables" / "table_6_1.parquet",
        title="t",
        thesis_section="6.3.3",
    )  # a column missing
    write_table(
        pd.DataFrame({"x": [1.0]}),
        tmp_path / "tables" / "table_7_2.parquet",
        title="t",
        thesis_section="7.2.2",
    )  # none of its columns
    head = headline_table(tmp_path / "tables")
    assert not {"table_4_4", "table_6_1", "table_7_2"} & set(head["table"])
    assert {"table_4_3", "table_4_6", "table_7_1"} <= set(head["table"])
    # listed files, one of them missing; and no table at all
    listed = headline_table(
        [tmp_path / "tables" / "table_7_1.parquet", tmp_path / "tables" / "table_9_9.parquet"]
    )
    assert list(listed["table"]) == ["table_7_1"]
    empty = headline_table(tmp_path / "nothing")
    assert list(empty.columns) == HEADLINE_COLUMNS and len(empty) == 0
    sections, missing = collect(None, None)
    md, html = render(sections, missing, "T")
    assert "### Headline results" in md and "No headline result" in md


def test_summary_opens_the_report(tmp_path):
    tables, figures = tmp_path / "tables", tmp_path / "figures"
    _headline_tables(tables)
    _png(figures / "fig_3_1_msee_edges.png")
    sections, missing = collect(tables, figures)
    md, html = render(sections, missing, "T", md_dir=tmp_path / "report")
    lines = md.splitlines()
    chapters = [ln[3:] for ln in lines if ln.startswith("## ") and ln != "## Summary"]
    assert chapters and all(c in CHAPTERS.values() for c in chapters)
    first = lines.index(f"## {chapters[0]}")
    assert (
        lines.index("## Summary")
        < lines.index("### Contents")
        < lines.index("### Headline results")
        < first
    )
    # the contents: every chapter present, linked to its anchor, in report order
    toc = [ln for ln in lines[:first] if ln.startswith("- [")]
    keys = {v: k for k, v in CHAPTERS.items()}
    assert toc == ["- [Headline results](#headline-results)"] + [
        f"- [{c}](#section-{keys[c]})" for c in chapters
    ]
    for c in chapters:
        assert f'<a id="section-{keys[c]}"></a>' in lines[: lines.index(f"## {c}")]
        assert f"<a href='#section-{keys[c]}'>" in html and f"<h2 id='section-{keys[c]}'>" in html
    assert (
        html.index("<h2 id='summary'>")
        < html.index("<h3 id='headline-results'>")
        < html.index("<h2 id='section-")
    )
    # the headline table, rendered like the others (the thesis's columns shaded)
    head = md[md.index("### Headline results") : md.index(f"## {chapters[0]}")]
    assert (
        "| result | table | approach (ours) | approach (thesis) | value (ours) | value (thesis) |"
        in head
    )
    assert (
        "| Sky segmentation, alps: accuracy of the DCSI | table_6_1 | dcsi | Horizon-DCSI-CH1 | "
        "0.91 | 0.8756 |" in head
    )
    summary_html = html[html.index("<h3 id='headline-results'>") : html.index("<h2 id='section-")]
    assert (
        '<th class="thesis">value (thesis)</th>' in summary_html
        and '<td class="thesis">0.8756</td>' in summary_html
    )
    # byte-identical from the same inputs
    assert render(*collect(tables, figures), "T", md_dir=tmp_path / "report") == (md, html)

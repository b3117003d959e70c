import numpy as np
import pandas as pd

from skyline.data.io import write_table
from skyline.experiments.report import THESIS_TABLES, collect, ordered_columns, render


def _png(path):
    import cv2
    path.parent.mkdir(parents=True, exist_ok=True)
    cv2.imwrite(str(path), np.zeros((4, 4, 3), np.uint8))


def test_report_places_thesis_values_and_lists_missing(tmp_path):
    tables, figures = tmp_path / "tables", tmp_path / "figures"
    write_table(pd.DataFrame({"dataset": ["basalt"], "reduction": [61.0], "reduction_thesis": [66.37]}),
                tables / "table_4_1.parquet", title="Importance of MSEE", thesis_section="4.2.1")
    _png(figures / "fig_3_1_msee_edges.png")
    _png(figures / "fig_6_fcn8s_training.png")      # figures of our own: fig_<chapter>_<what>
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
    write_table(pd.DataFrame({"a": [1.0]}), tables / "table_4_1.parquet", title="t", thesis_section="4.2.1")
    write_table(pd.DataFrame({"a": [1.0]}), tables / "table_4_2.parquet", title="stale", thesis_section="4.2.2")
    _png(figures / "fig_3_1_msee_edges.png")
    _png(figures / "figure_3_1.png")                  # left from a run before the renaming
    sections, missing = collect(None, None, [tables / "table_4_1.parquet"], [figures / "fig_3_1_msee_edges.png"])
    names = [it[1] for items in sections.values() for it in items]
    assert sorted(names) == ["fig_3_1_msee_edges", "table_4_1"]
    assert "table_4_2" in {m[1] for m in missing}

"""Result tables as text: the thesis's value beside ours (``X_thesis`` right after ``X``).

Used by the ``skyline datasets`` command and by the report (:mod:`skyline.experiments.report`).
"""

import math


def cell_text(v):
    """A table cell as text: NaN empty, floats to 4 significant digits (1 decimal from 100,
    3 significant digits beyond 1e5 or below 1e-3), lists joined by commas.

    Parameters
    ----------
    v : object

    Returns
    -------
    str

    Examples
    --------
    >>> cell_text(3.14159), cell_text(123.456), cell_text(float("nan")), cell_text([1.5, 2])
    ('3.142', '123.5', '', '1.5, 2')
    """
    if isinstance(v, float):
        if math.isnan(v):
            return ""
        if v != 0 and (abs(v) >= 1e5 or abs(v) < 1e-3):
            return f"{v:.3g}"
        return f"{v:.4g}" if abs(v) < 100 else f"{v:.1f}"
    if isinstance(v, (list, tuple)):
        return ", ".join(cell_text(x) for x in v)
    return str(v)


def ordered_columns(df):
    """The columns of a table with each ``X_thesis`` moved right after ``X`` (ours beside the
    thesis's).

    Parameters
    ----------
    df : pandas.DataFrame

    Returns
    -------
    list of str
    """
    cols = [c for c in df.columns if not c.endswith("_thesis")]
    out = []
    for c in cols:
        out.append(c)
        if f"{c}_thesis" in df.columns:
            out.append(f"{c}_thesis")
    out += [c for c in df.columns if c not in out]
    return out


def column_header(c, df):
    """The header of column ``c``: ``X (thesis)`` for ``X_thesis``, ``X (ours)`` for an ``X``
    that has a thesis column beside it, else ``c``.

    Parameters
    ----------
    c : str
        A column of ``df``.
    df : pandas.DataFrame

    Returns
    -------
    str
    """
    if c.endswith("_thesis"):
        return f"{c[: -len('_thesis')]} (thesis)"
    if f"{c}_thesis" in df.columns:
        return f"{c} (ours)"
    return c


def table_markdown(df):
    """A table as Markdown, each ``X_thesis`` column right after ``X``.

    Parameters
    ----------
    df : pandas.DataFrame

    Returns
    -------
    str
    """
    cols = ordered_columns(df)
    lines = [
        "| " + " | ".join(column_header(c, df) for c in cols) + " |",
        "|" + "|".join("---" for _ in cols) + "|",
    ]
    for rec in df[cols].itertuples(index=False):
        lines.append("| " + " | ".join(cell_text(v).replace("|", "/") for v in rec) + " |")
    return "\n".join(lines)
